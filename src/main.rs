//! The `fjm` command-line tool. Every subcommand lives in `src/cli/<name>.rs`.
//!
//! Exit codes: 0 success, 1 a run failed (e.g. diverged; results so far are kept),
//! 2 bad input (a one-line error on stderr naming the culprit).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// Flexible-joint manipulators: dynamics, the FJM plant, RAFSMC and baselines.
#[derive(Parser, Debug)]
#[command(name = "fjm", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Validate a URDF (and optionally its drive file) and print a summary.
    Check(cli::check::CheckArgs),
    /// Rigid-body dynamics quantities at one state, as JSON.
    Dynamics(cli::dynamics::DynamicsArgs),
    /// The flexible-joint right-hand side ẋ = f(x, U, t) at one state, as JSON.
    Plant(cli::plant::PlantArgs),
    /// Linearize at a static equilibrium: natural frequencies, damping ratios, a recommended step.
    Analyze(cli::analyze::AnalyzeArgs),
    /// Median time per call of the rigid-body algorithms on seeded random states.
    Bench(cli::bench::BenchArgs),
    /// Run one scenario (default: the embedded scenarios/planar2_tracking.toml) and write
    /// trajectory.csv, summary.json and plots.
    Run(cli::run::RunArgs),
    /// Run one scenario with several controllers: one table, overlaid plots.
    Compare(cli::compare::CompareArgs),
    /// Grid or Monte Carlo sweep over scenario parameters, in parallel, one CSV row per run.
    Sweep(cli::sweep::SweepArgs),
    /// Join the shard CSVs of `fjm sweep --shard` into one.
    Merge(cli::merge::MergeArgs),
}

/// clap's error as one line: the message (without `error: `, its continuation lines joined,
/// long words abbreviated), clap's tip if it has one, and where to read the usage. Help and
/// version output stay as clap prints them.
fn parse_args() -> Result<Cli, ExitCode> {
    use clap::error::ErrorKind;
    use clap::CommandFactory;
    Cli::try_parse().map_err(|e| {
        match e.kind() {
            ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
                let _ = e.print();
                return ExitCode::from(2);
            }
            _ => {}
        }
        // The subcommand named on the command line, if it is one of ours.
        let command = std::env::args_os().nth(1).and_then(|a| a.into_string().ok()).filter(|a| Cli::command().find_subcommand(a).is_some());
        let help = match command {
            Some(c) => format!("fjm {c} --help"),
            None => "fjm --help".to_string(),
        };
        eprintln!("fjm: {} (usage: {help})", one_line(&e.render().to_string()));
        ExitCode::from(2)
    })
}

/// clap's rendered error as one line: the message and its continuation lines, then `; tip: …`;
/// the usage block and the "For more information" line are dropped (the caller names
/// `--help`).
fn one_line(rendered: &str) -> String {
    let mut message: Vec<String> = Vec::new();
    let mut tips: Vec<String> = Vec::new();
    for line in rendered.lines().map(str::trim) {
        if line.starts_with("Usage:") || line.starts_with("For more information") {
            break;
        }
        if line.is_empty() {
            continue;
        }
        let words = || line.split_whitespace().map(cli::abbreviate).collect::<Vec<_>>().join(" ");
        if line.starts_with("tip:") {
            tips.push(words());
        } else {
            message.push(words());
        }
    }
    let mut out = message.join(" ");
    let out_start = out.strip_prefix("error: ").map(str::to_string);
    if let Some(rest) = out_start {
        out = rest;
    }
    if out.is_empty() {
        out = "invalid arguments".to_string();
    }
    for t in tips {
        out.push_str("; ");
        out.push_str(&t);
    }
    out
}

fn main() -> ExitCode {
    let cli = match parse_args() {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    let result = match &cli.command {
        Some(Command::Check(a)) => cli::check::run(a),
        Some(Command::Dynamics(a)) => cli::dynamics::run(a),
        Some(Command::Plant(a)) => cli::plant::run(a),
        Some(Command::Analyze(a)) => cli::analyze::run(a),
        Some(Command::Bench(a)) => cli::bench::run(a),
        Some(Command::Run(a)) => cli::run::run(a),
        Some(Command::Compare(a)) => cli::compare::run(a),
        Some(Command::Sweep(a)) => cli::sweep::run(a),
        Some(Command::Merge(a)) => cli::merge::run(a),
        // No subcommand: run the embedded default scenario.
        None => cli::run::run(&cli::run::RunArgs::default()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fjm: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
