//! `sweep_summary.json`: counts, per-metric statistics over the `ok` runs, the best run.

use std::collections::BTreeMap;

use serde::Serialize;

use super::csv::{metric_columns, SweepRow};
use super::run::Status;

/// Statistics of one numeric column over the rows with status `ok`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ColumnStats {
    /// Rows with a value.
    pub count: usize,
    /// Minimum.
    pub min: f64,
    /// Median.
    pub median: f64,
    /// Mean.
    pub mean: f64,
    /// Maximum.
    pub max: f64,
}

/// The best run by one metric.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Best {
    /// The metric minimized.
    pub by: String,
    /// Its value.
    pub value: f64,
    /// Run index.
    pub index: usize,
    /// Parameter values of that run.
    pub params: BTreeMap<String, String>,
}

/// `sweep_summary.json`: counts, per-metric statistics over the `ok` runs, the best run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepSummary {
    /// Rows.
    pub runs: usize,
    /// Rows with status `ok`.
    pub ok: usize,
    /// Rows with status `diverged`.
    pub diverged: usize,
    /// Rows with status `invalid` (the run could not be built).
    pub invalid: usize,
    /// Rows with status `failed` (the run stopped on an internal error).
    pub failed: usize,
    /// Rows with status `interrupted` (running when the sweep was interrupted).
    pub interrupted: usize,
    /// `"ok"`, or `"interrupted"` when SIGINT/SIGTERM stopped the sweep (the rows are those
    /// finished or running by then; [`summarize`] writes `"ok"`, the caller that stopped
    /// says otherwise).
    pub status: String,
    /// The parameter columns.
    pub params: Vec<String>,
    /// Statistics per metric column.
    pub metrics: BTreeMap<String, ColumnStats>,
    /// The run with the smallest link RMS after the transient (or over the whole run).
    pub best: Option<Best>,
}

/// Summarizes sweep rows (from [`run_points`](super::run_points) or a merged CSV).
pub fn summarize(header: &[String], rows: &[SweepRow]) -> SweepSummary {
    let col = |name: &str| header.iter().position(|h| h == name);
    let status = col("status").unwrap_or(usize::MAX);
    let params: Vec<String> = header.iter().skip(1).take(status.saturating_sub(1)).cloned().collect();
    let count = |s: Status| rows.iter().filter(|r| r.fields.get(status).map(String::as_str) == Some(s.as_str())).count();
    let ok_rows: Vec<&SweepRow> = rows.iter().filter(|r| r.fields.get(status).map(String::as_str) == Some("ok")).collect();
    let mut metrics = BTreeMap::new();
    for name in metric_columns() {
        let Some(c) = col(name) else { continue };
        let mut v: Vec<f64> = ok_rows.iter().filter_map(|r| r.fields.get(c)?.parse::<f64>().ok()).filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            continue;
        }
        v.sort_by(f64::total_cmp);
        let len = v.len();
        let median = if len % 2 == 1 { v[len / 2] } else { 0.5 * (v[len / 2 - 1] + v[len / 2]) };
        metrics.insert(
            name.to_string(),
            ColumnStats { count: len, min: v[0], median, mean: v.iter().sum::<f64>() / len as f64, max: v[len - 1] },
        );
    }
    let by = if metrics.contains_key("link_rms_after_transient") { "link_rms_after_transient" } else { "link_rms" };
    let best = col(by).and_then(|c| {
        ok_rows
            .iter()
            .filter_map(|r| Some((r.fields.get(c)?.parse::<f64>().ok()?, *r)))
            .filter(|(v, _)| v.is_finite())
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.index.cmp(&b.1.index)))
            .map(|(value, r)| Best {
                by: by.to_string(),
                value,
                index: r.index,
                params: params.iter().enumerate().map(|(j, p)| (p.clone(), r.fields.get(j + 1).cloned().unwrap_or_default())).collect(),
            })
    });
    SweepSummary {
        runs: rows.len(),
        ok: count(Status::Ok),
        diverged: count(Status::Diverged),
        invalid: count(Status::Invalid),
        failed: count(Status::Failed),
        interrupted: count(Status::Interrupted),
        status: "ok".to_string(),
        params,
        metrics,
        best,
    }
}
