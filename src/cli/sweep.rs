//! `fjm sweep SCENARIO.toml --param PATH=v1,v2,… [--param …] [--samples N --seed S]
//! [--shard i/N] [--out DIR] [--quiet]`: a grid (or, with `--samples`, a Monte Carlo sample
//! over `PATH=lo..hi` ranges) over dotted paths into the scenario, run in parallel.
//!
//! Writes `DIR/sweep.csv` (one row per run: index, parameters, status, error, key metrics)
//! and `DIR/sweep_summary.json`; with `--shard i/N` only the runs with `index mod N = i`, into
//! `sweep.shard-i-of-N.csv` and `sweep_summary.shard-i-of-N.json`, for `fjm merge`.
//! Exit 0 when every row was produced (diverged runs are data), 2 for bad input (nothing
//! runs), 1 if some run could not be built.

use std::path::PathBuf;

use clap::Args;
use fjm_sim::output::{atomic_write, write_json};
use fjm_sim::sweep::{header, run_points, summarize, to_csv};
use fjm_sim::{Shard, SweepMode, SweepParam, SweepPlan};

use super::run::load;
use super::CliError;

/// Arguments of `fjm sweep`.
#[derive(Args, Debug, Clone)]
pub struct SweepArgs {
    /// The base scenario.
    pub scenario: PathBuf,
    /// `PATH=v1,v2,…` (grid) or `PATH=lo..hi` (with --samples); repeatable. PATH is a dotted
    /// path into the scenario TOML, e.g. plant.perturbation.stiffness_scale, controller.mu,
    /// initial.offset[1].
    #[arg(long = "param", required = true)]
    pub params: Vec<String>,
    /// Monte Carlo: this many random runs instead of the grid.
    #[arg(long)]
    pub samples: Option<usize>,
    /// Seed of the Monte Carlo draws.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run only the slice i/N (indices k with k mod N = i).
    #[arg(long)]
    pub shard: Option<String>,
    /// Output directory (default out/<scenario name>-sweep/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar and no summary on success.
    #[arg(long)]
    pub quiet: bool,
    /// Run even when the pre-run sampled-data check refuses a point's controller design.
    #[arg(long)]
    pub force: bool,
}

/// Runs `fjm sweep`.
pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let base = load(Some(&args.scenario))?;
    let params: Vec<SweepParam> = args.params.iter().map(|p| SweepParam::parse(p)).collect::<Result<_, _>>().map_err(CliError::input)?;
    let mode = match args.samples {
        Some(samples) => SweepMode::MonteCarlo { samples, seed: args.seed },
        None => SweepMode::Grid,
    };
    let shard = args.shard.as_deref().map(Shard::parse).transpose().map_err(CliError::input)?;
    let plan = SweepPlan { params, mode };
    let mut points = plan.points().map_err(CliError::input)?;
    if let Some(s) = shard {
        points.retain(|p| s.contains(p.index));
    }
    // Fail early on the robot files (once, not per run).
    base.nominal_model().map_err(|e| CliError::input(e.to_string()))?;
    let rows = run_points(&base, &plan.params, &points, args.quiet, args.force).map_err(|e| CliError::input(e.to_string()))?;
    let head = header(&plan.params);
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("{}-sweep", base.scenario.name)));
    std::fs::create_dir_all(&dir).map_err(|e| CliError::failed(format!("{}: {e}", dir.display())))?;
    let suffix = shard.map(|s| s.suffix()).unwrap_or_default();
    let csv_path = dir.join(format!("sweep{suffix}.csv"));
    let io = |e: std::io::Error| CliError::failed(format!("cannot write results: {e}"));
    atomic_write(&csv_path, to_csv(&head, &rows).as_bytes()).map_err(io)?;
    let summary = summarize(&head, &rows);
    write_json(&dir.join(format!("sweep_summary{suffix}.json")), &summary).map_err(io)?;
    if !args.quiet || summary.invalid > 0 {
        println!(
            "{}: {} runs ({} ok, {} diverged, {} invalid) → {}",
            base.scenario.name,
            summary.runs,
            summary.ok,
            summary.diverged,
            summary.invalid,
            csv_path.display()
        );
        if let Some(b) = &summary.best {
            let p: Vec<String> = b.params.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            println!("  best {} = {:.4e} at run {} ({})", b.by, b.value, b.index, p.join(", "));
        }
    }
    if summary.invalid > 0 {
        return Err(CliError::failed(format!(
            "{} runs could not be built (see the `error` column of {})",
            summary.invalid,
            csv_path.display()
        )));
    }
    Ok(())
}
