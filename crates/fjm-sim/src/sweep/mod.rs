//! Parameter sweeps: a grid or a Monte Carlo sample over dotted paths into the scenario TOML
//! (`plant.perturbation.stiffness_scale`, `controller.mu`, `initial.offset[1]`), run in
//! parallel (rayon), one CSV row per run.
//!
//! - Grid: `PATH=v1,v2,…` for each parameter; the runs are the Cartesian product, the first
//!   parameter varying slowest; run `index` is the position in that order.
//! - Monte Carlo (`samples = N`): `PATH=lo..hi` draws uniformly from [lo, hi), `PATH=v1,v2`
//!   picks one value uniformly; run k draws from a ChaCha8 generator seeded with `seed` on
//!   stream k, so every run's parameters depend on (seed, k) only.
//! - A shard `i/N` runs the indices k with `k mod N = i`: the union of the shards is the whole
//!   sweep, row for row, and [`merge()`] joins their CSVs back into the file one sweep writes.
//! - Every CSV has a [`Manifest`] beside it (scenario hash, parameter grid, shard, fjm
//!   version); [`merge()`] refuses shards that are missing, given twice, incomplete (e.g.
//!   header only), of another sweep, or with rows outside the shard.
//! - A run that fails to build, diverges or panics is a row (status `invalid`, `diverged` or
//!   `failed`, the message in `error`); it never stops the other runs.
//!
//! Every point is checked ([`Scenario::validate`](crate::Scenario::validate)) before the
//! first run, so a bad value stops the sweep up front, naming the key.
//!
//! | module | what |
//! |---|---|
//! | `plan` | parameters, grid and Monte Carlo points, shards |
//! | `path` | dotted-path edits of the scenario TOML |
//! | `run` | the parallel runs, each isolated (a panic becomes a row) |
//! | `csv` | header, rows, the CSV text and its reader |
//! | `summary` | per-metric statistics and the best run |
//! | `manifest` | what a shard is part of |
//! | `merge` | joining shards, with every refusal one line |

mod csv;
mod manifest;
mod merge;
mod path;
mod plan;
mod run;
mod summary;

use std::path::PathBuf;

pub use csv::{header, metric_columns, parse_csv, to_csv, value_text, SweepRow};
pub use manifest::{scenario_hash, Manifest, ManifestParam, ManifestShard, MANIFEST_FORMAT};
pub use merge::{merge, merge_inputs, Merged};
pub use path::{apply, set_path};
pub use plan::{ParamValues, Shard, SweepMode, SweepParam, SweepPlan, SweepPoint, MAX_POINTS};
pub use run::{run_points, run_points_until, Status};
pub use summary::{summarize, Best, ColumnStats, SweepSummary};

use crate::error::ScenarioError;

/// What can go wrong in a sweep or a merge. The messages name the argument or file, never a
/// command-line flag (the CLI adds those).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// A parameter argument that does not parse.
    #[error("`{arg}`: {message}")]
    BadParam {
        /// The argument as given (`PATH=v1,v2`).
        arg: String,
        /// What is wrong.
        message: String,
    },
    /// The same path swept twice.
    #[error("`{path}` is swept twice (give each path once, with all its values)")]
    DuplicateParam {
        /// The path.
        path: String,
    },
    /// A sweep without parameters.
    #[error("a sweep needs at least one parameter")]
    NoParams,
    /// A range `lo..hi` in a grid sweep.
    #[error("`{path}`: a range lo..hi needs a Monte Carlo sweep (a number of samples)")]
    RangeInGrid {
        /// The path.
        path: String,
    },
    /// A dotted path that does not fit the scenario.
    #[error("`{path}`: {message}")]
    BadPath {
        /// The path.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// More points than [`MAX_POINTS`].
    #[error("more than {MAX_POINTS} points")]
    TooManyPoints,
    /// A Monte Carlo sample count out of range.
    #[error("the number of samples must be in 1 ..= {MAX_POINTS}, got {samples}")]
    Samples {
        /// The count given.
        samples: usize,
    },
    /// A shard that does not parse or is out of range.
    #[error("`{text}`: expected i/N with 0 ≤ i < N")]
    BadShard {
        /// The text given.
        text: String,
    },
    /// A point's scenario is invalid, or the pre-run check refuses it (nothing ran).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The pre-run check refuses the design of a point (nothing ran).
    #[error("sweep point {index}: {}", .precheck.line())]
    Refused {
        /// The point.
        index: usize,
        /// The check's verdict.
        precheck: Box<crate::precheck::Precheck>,
    },
    /// A file that cannot be read or written.
    #[error("`{}`: {message}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        message: String,
    },
    /// A file that is not a sweep CSV or manifest, or a malformed row.
    #[error("`{}`{}: {message}", .path.display(), .line.map(|l| format!(" line {l}")).unwrap_or_default())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// Line (1-based), when it is about one.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A CSV without its manifest.
    #[error("`{}`: no manifest `{}` beside it (written by every sweep)", .csv.display(), .manifest.display())]
    NoManifest {
        /// The CSV.
        csv: PathBuf,
        /// Where the manifest was looked for.
        manifest: PathBuf,
    },
    /// A shard of another sweep (other scenario, grid, mode, shard count or fjm version).
    #[error("`{}` is from another sweep than `{}`: {what} differs ({found} vs {expected})", .path.display(), .first.display())]
    Foreign {
        /// The shard.
        path: PathBuf,
        /// The first shard, whose manifest the others must match.
        first: PathBuf,
        /// What differs.
        what: &'static str,
        /// Its value in `first`.
        expected: String,
        /// Its value in `path`.
        found: String,
    },
    /// Shards given twice.
    #[error("shard {index} of {count} is given twice: `{}` and `{}`", .first.display(), .second.display())]
    DuplicateShard {
        /// Shard index.
        index: usize,
        /// Shard count.
        count: usize,
        /// One file.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// Shards not given.
    #[error("shard{} {} of {count} missing", if .missing.len() > 1 { "s" } else { "" }, .missing.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", "))]
    MissingShards {
        /// Their indices.
        missing: Vec<usize>,
        /// Shard count.
        count: usize,
    },
    /// A shard whose sweep was interrupted (SIGINT/SIGTERM): its rows are incomplete.
    #[error("`{}` is from an interrupted sweep (its manifest says so): run that shard again", .path.display())]
    InterruptedShard {
        /// The shard.
        path: PathBuf,
    },
    /// A shard with fewer or more rows than its runs (e.g. header only).
    #[error("`{}` has {rows} rows, its shard has {expected} runs{}", .path.display(), if *.rows == 0 { " (header only)" } else { "" })]
    IncompleteShard {
        /// The shard.
        path: PathBuf,
        /// Rows found.
        rows: usize,
        /// Runs of the shard.
        expected: usize,
    },
    /// A row whose index is not one of its shard's runs.
    #[error("`{}` line {line}: run {index} is not in shard {shard} of {count} of a sweep of {total} runs", .path.display())]
    OutOfRange {
        /// The shard.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// The row's index.
        index: usize,
        /// Shard index.
        shard: usize,
        /// Shard count.
        count: usize,
        /// Runs of the sweep.
        total: usize,
    },
    /// A run index in two files.
    #[error("run {index} appears in both `{}` and `{}`", .first.display(), .second.display())]
    DuplicateRun {
        /// The index.
        index: usize,
        /// One file.
        first: PathBuf,
        /// The other.
        second: PathBuf,
    },
    /// No input.
    #[error("nothing to merge")]
    NothingToMerge,
}
