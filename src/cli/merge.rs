//! `fjm merge DIR_OR_CSV... [--out FILE]`: joins the shard CSVs of `fjm sweep --shard` into
//! one `sweep.csv` (rows sorted by index, the same file one unsharded sweep writes) and its
//! `sweep_summary.json`.
//!
//! A directory stands for its `sweep.shard-*-of-*.csv` files (or its `sweep.csv`). Each CSV
//! needs its manifest (`*.manifest.json`, written by `fjm sweep`); the merge refuses, with one
//! line and exit 2, a CSV without one, a shard of another sweep (scenario, grid, mode, run or
//! shard count, fjm version), a shard given twice or missing, a shard with fewer rows than
//! runs (e.g. header only) and a row outside its shard. Default output: `sweep.csv` in the
//! first directory given (or next to the first file), with its summary and manifest.

use std::path::PathBuf;

use clap::Args;
use fjm_sim::output::{atomic_write, write_json};
use fjm_sim::sweep::{merge, merge_inputs, summarize, to_csv, Manifest};

use super::error::CliError;

/// Arguments of `fjm merge`.
#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// Shard directories or CSV files.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The merged CSV (its summary and manifest are written beside it).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing on success.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `fjm merge`.
pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    let mut files = Vec::new();
    for a in &args.inputs {
        files.extend(merge_inputs(a).map_err(|e| CliError::input(e.to_string()))?);
    }
    let out = args.out.clone().unwrap_or_else(|| {
        let first = &args.inputs[0];
        if first.is_dir() {
            first.join("sweep.csv")
        } else {
            first.parent().map(|p| p.join("sweep.csv")).unwrap_or_else(|| PathBuf::from("sweep.csv"))
        }
    });
    if out.is_dir() {
        return Err(CliError::input(format!("--out {}: is a directory (give the merged CSV's file name)", out.display())));
    }
    if files.iter().any(|f| f.canonicalize().ok() == out.canonicalize().ok() && out.exists()) {
        return Err(CliError::input(format!("--out {}: would overwrite one of its inputs", out.display())));
    }
    let mut merged = merge(&files).map_err(|e| CliError::input(e.to_string()))?;
    if let Some(dir) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        fjm_sim::output::check_out_dir(dir).map_err(|e| CliError::input(format!("--out {e}")))?;
    }
    let io = |e: std::io::Error| CliError::failed(format!("cannot write results: {e}"));
    let manifest_path = Manifest::path_for(&out);
    match std::fs::remove_file(&manifest_path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(e)),
        _ => {}
    }
    atomic_write(&out, to_csv(&merged.header, &merged.rows).as_bytes()).map_err(io)?;
    let summary = summarize(&merged.header, &merged.rows);
    write_json(&out.with_file_name("sweep_summary.json"), &summary).map_err(io)?;
    merged.manifest.csv = out.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    write_json(&manifest_path, &merged.manifest).map_err(io)?;
    if !args.quiet {
        outln!(
            "merged {} files: {} runs ({} ok, {} diverged, {} invalid, {} failed) → {}",
            files.len(),
            summary.runs,
            summary.ok,
            summary.diverged,
            summary.invalid,
            summary.failed,
            out.display()
        );
    }
    Ok(())
}
