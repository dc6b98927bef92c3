//! `fjm sweep SCENARIO.toml --param PATH=v1,v2,… [--param …] [--samples N --seed S]
//! [--shard i/N] [--out DIR] [--quiet]`: a grid (or, with `--samples`, a Monte Carlo sample
//! over `PATH=lo..hi` ranges) over dotted paths into the scenario, run in parallel.
//!
//! Writes `DIR/sweep.csv` (one row per run: index, parameters, status, error, key metrics)
//! and `DIR/sweep_summary.json`; with `--shard i/N` only the runs with `index mod N = i`, into
//! `sweep.shard-i-of-N.csv` and `sweep_summary.shard-i-of-N.json`, for `fjm merge`.
//! Beside each CSV a manifest (`sweep.manifest.json`, `sweep.shard-i-of-N.manifest.json`)
//! says which sweep it belongs to. Exit 0 when every row was produced (diverged runs are
//! data), 2 for bad input (nothing runs: bad or repeated `--param`, a point the pre-run check
//! refuses, an `--out` that cannot be written), 1 if some run could not be built or failed
//! (its row says why; the other runs complete), 130 when SIGINT or SIGTERM stops it: no run
//! starts after the signal, the runs in progress stop at their next sample (status
//! `interrupted`), the rows so far are written, `sweep_summary.json` says `"status":
//! "interrupted"` and the manifest `"interrupted": true` (`fjm merge` refuses such a shard).

use std::path::PathBuf;

use clap::Args;
use fjm_sim::output::{atomic_write, check_out_dir, write_json};
use fjm_sim::sweep::{header, run_points_until, summarize, to_csv, Manifest};
use fjm_sim::{Shard, SweepError, SweepMode, SweepParam, SweepPlan};

use super::common::{load, stop_flag, INTERRUPTED};
use super::error::CliError;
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
    /// The work budget of each run: the most RK4 steps it may take (overrides
    /// `timing.max_steps`; default 1e9).
    #[arg(long, value_name = "STEPS", value_parser = super::numbers::max_steps)]
    pub max_steps: Option<f64>,
}

/// A sweep error as bad input, with the flag it is about.
pub fn sweep_error(e: SweepError) -> CliError {
    CliError::input(match e {
        SweepError::BadParam { arg, message } => format!("--param `{}`: {message}", super::abbreviate(&arg)),
        SweepError::DuplicateParam { path } => format!("--param {path}: given twice (give each path once, with all its values)"),
        SweepError::NoParams => "a sweep needs at least one --param".to_string(),
        SweepError::RangeInGrid { path } => format!("--param {path}: a range lo..hi needs --samples N (Monte Carlo)"),
        e @ SweepError::Samples { .. } => format!("--samples: {e}"),
        SweepError::BadShard { text } => format!("--shard `{}`: expected i/N with 0 ≤ i < N", super::abbreviate(&text)),
        e @ SweepError::Refused { .. } => format!("{e}; --force runs the sweep anyway"),
        other => other.to_string(),
    })
}

/// Runs `fjm sweep` with the kinds of `registry`.
#[allow(clippy::result_large_err)] // SweepError once per invocation
pub fn run(args: &SweepArgs, registry: &std::sync::Arc<fjm_sim::Registry>) -> Result<(), CliError> {
    let base = load(Some(&args.scenario), args.max_steps, registry)?;
    let params: Vec<SweepParam> = args.params.iter().map(|p| SweepParam::parse(p)).collect::<Result<_, _>>().map_err(sweep_error)?;
    let mode = match args.samples {
        Some(samples) => SweepMode::MonteCarlo { samples, seed: args.seed },
        None => SweepMode::Grid,
    };
    let shard = args.shard.as_deref().map(Shard::parse).transpose().map_err(sweep_error)?.unwrap_or(Shard::WHOLE);
    let plan = SweepPlan { params, mode };
    let mut points = plan.points().map_err(sweep_error)?;
    points.retain(|p| shard.contains(p.index));
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("{}-sweep", base.scenario.name)));
    check_out_dir(&dir).map_err(|e| CliError::input(format!("--out {e}")))?;
    // Fail early on the robot files (once, not per run).
    base.nominal_model().map_err(|e| CliError::input(e.to_string()))?;
    let stop = stop_flag();
    let rows = run_points_until(&base, &plan.params, &points, args.quiet, args.force, stop.as_deref()).map_err(sweep_error)?;
    let interrupted = stop.is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed));
    let head = header(&plan.params);
    let suffix = shard.suffix();
    let csv_name = format!("sweep{suffix}.csv");
    let csv_path = dir.join(&csv_name);
    let manifest_path = Manifest::path_for(&csv_path);
    let mut manifest = Manifest::new(&base.scenario, &plan, shard, rows.len(), &csv_name).map_err(sweep_error)?;
    manifest.interrupted = interrupted;
    let io = |e: std::io::Error| CliError::failed(format!("cannot write results: {e}"));
    // The manifest goes last: a CSV without its manifest (a write that did not finish) is
    // refused by `fjm merge`, never taken for another sweep's.
    match std::fs::remove_file(&manifest_path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(e)),
        _ => {}
    }
    atomic_write(&csv_path, to_csv(&head, &rows).as_bytes()).map_err(io)?;
    let mut summary = summarize(&head, &rows);
    if interrupted {
        summary.status = "interrupted".to_string();
    }
    write_json(&dir.join(format!("sweep_summary{suffix}.json")), &summary).map_err(io)?;
    write_json(&manifest_path, &manifest).map_err(io)?;
    let bad = summary.invalid + summary.failed;
    if interrupted {
        return Err(CliError {
            message: format!(
                "{}: interrupted after {} of {} runs ({} stopped while running); the rows so far in {}",
                base.scenario.name,
                summary.runs - summary.interrupted,
                points.len(),
                summary.interrupted,
                csv_path.display()
            ),
            code: INTERRUPTED,
        });
    }
    if !args.quiet || bad > 0 {
        outln!(
            "{}: {} runs ({} ok, {} diverged, {} invalid, {} failed) → {}",
            base.scenario.name,
            summary.runs,
            summary.ok,
            summary.diverged,
            summary.invalid,
            summary.failed,
            csv_path.display()
        );
        if let Some(b) = &summary.best {
            let p: Vec<String> = b.params.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            outln!("  best {} = {:.4e} at run {} ({})", b.by, b.value, b.index, p.join(", "));
        }
    }
    if bad > 0 {
        return Err(CliError::failed(format!(
            "{bad} runs could not be built or failed (see the `error` column of {})",
            csv_path.display()
        )));
    }
    Ok(())
}
