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
//!   sweep, row for row, and [`merge`] joins their CSVs back into the file one sweep writes.
//!
//! Every point is checked ([`Scenario::validate`](crate::Scenario::validate)) before the
//! first run, so a bad value stops the sweep up front, naming the key.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rand::Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use crate::metrics::Metrics;
use crate::output::{csv_field, fmt_f64};
use crate::report::evaluate;
use crate::scenario::{LoadedScenario, Scenario, ScenarioError};

/// The values of one swept parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValues {
    /// Explicit values (numbers, booleans or strings).
    List(Vec<toml::Value>),
    /// A uniform range [lo, hi) (Monte Carlo only).
    Range {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
}

/// One swept parameter: a dotted path and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepParam {
    /// Dotted path into the scenario (`a.b[2].c`).
    pub path: String,
    /// Values.
    pub values: ParamValues,
}

fn parse_scalar(s: &str) -> toml::Value {
    let s = s.trim();
    if let Ok(i) = s.parse::<i64>() {
        return toml::Value::Integer(i);
    }
    if let Ok(f) = s.parse::<f64>() {
        return toml::Value::Float(f);
    }
    match s {
        "true" => toml::Value::Boolean(true),
        "false" => toml::Value::Boolean(false),
        _ => toml::Value::String(s.trim_matches('"').to_string()),
    }
}

impl SweepParam {
    /// Parses `PATH=v1,v2,…` or `PATH=lo..hi`.
    ///
    /// # Errors
    /// A one-line message naming the argument.
    pub fn parse(arg: &str) -> Result<Self, String> {
        let (path, vals) = arg.split_once('=').ok_or_else(|| format!("--param `{arg}`: expected PATH=v1,v2,… or PATH=lo..hi"))?;
        let path = path.trim();
        if path.is_empty() || path.starts_with('.') || path.ends_with('.') || path.contains("..") {
            return Err(format!("--param `{arg}`: `{path}` is not a dotted path"));
        }
        if let Some((lo, hi)) = vals.split_once("..") {
            let num = |s: &str| s.trim().parse::<f64>().map_err(|_| format!("--param `{arg}`: `{}` is not a number", s.trim()));
            let (lo, hi) = (num(lo)?, num(hi)?);
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(format!("--param `{arg}`: a range needs finite lo ≤ hi"));
            }
            return Ok(Self { path: path.to_string(), values: ParamValues::Range { lo, hi } });
        }
        let list: Vec<toml::Value> = vals.split(',').map(str::trim).filter(|s| !s.is_empty()).map(parse_scalar).collect();
        if list.is_empty() {
            return Err(format!("--param `{arg}`: no values"));
        }
        Ok(Self { path: path.to_string(), values: ParamValues::List(list) })
    }
}

/// Grid or Monte Carlo.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepMode {
    /// The Cartesian product of the lists.
    Grid,
    /// `samples` random draws.
    MonteCarlo {
        /// Number of runs.
        samples: usize,
        /// Seed.
        seed: u64,
    },
}

/// A sweep: parameters and mode.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPlan {
    /// The parameters, in column order.
    pub params: Vec<SweepParam>,
    /// Grid or Monte Carlo.
    pub mode: SweepMode,
}

/// One run of a sweep: its index and the value of each parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// Position in the sweep.
    pub index: usize,
    /// One value per parameter.
    pub values: Vec<toml::Value>,
}

/// A deterministic slice `index/count` of a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Parses `i/N`.
    ///
    /// # Errors
    /// A one-line message.
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard `{s}`: expected i/N with 0 ≤ i < N");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (i.trim().parse::<usize>().map_err(|_| bad())?, n.trim().parse::<usize>().map_err(|_| bad())?);
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// Does run `k` belong to this shard?
    pub fn contains(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// File-name suffix, `.shard-<i>-of-<N>`.
    pub fn suffix(&self) -> String {
        format!(".shard-{}-of-{}", self.index, self.count)
    }
}

impl SweepPlan {
    /// Every point of the sweep, in index order.
    ///
    /// # Errors
    /// A range in a grid sweep, a sweep with no parameters, or more than 10⁷ points.
    pub fn points(&self) -> Result<Vec<SweepPoint>, String> {
        if self.params.is_empty() {
            return Err("a sweep needs at least one --param".into());
        }
        match self.mode {
            SweepMode::Grid => {
                let mut lists = Vec::new();
                for p in &self.params {
                    match &p.values {
                        ParamValues::List(v) => lists.push(v),
                        ParamValues::Range { .. } => {
                            return Err(format!("--param {}: a range lo..hi needs --samples N (Monte Carlo)", p.path))
                        }
                    }
                }
                let total = lists
                    .iter()
                    .try_fold(1usize, |acc, l| acc.checked_mul(l.len()))
                    .filter(|&t| t <= 10_000_000)
                    .ok_or("more than 10⁷ grid points")?;
                Ok((0..total)
                    .map(|index| {
                        let mut rem = index;
                        let mut values = vec![toml::Value::Integer(0); lists.len()];
                        for (j, l) in lists.iter().enumerate().rev() {
                            values[j] = l[rem % l.len()].clone();
                            rem /= l.len();
                        }
                        SweepPoint { index, values }
                    })
                    .collect())
            }
            SweepMode::MonteCarlo { samples, seed } => {
                if samples == 0 || samples > 10_000_000 {
                    return Err(format!("--samples must be in 1 ..= 10⁷, got {samples}"));
                }
                Ok((0..samples)
                    .map(|index| {
                        let mut rng = ChaCha8Rng::seed_from_u64(seed);
                        rng.set_stream(index as u64);
                        let values = self
                            .params
                            .iter()
                            .map(|p| match &p.values {
                                ParamValues::Range { lo, hi } => toml::Value::Float(lo + (hi - lo) * rng.random::<f64>()),
                                ParamValues::List(v) => v[rng.random_range(0..v.len())].clone(),
                            })
                            .collect();
                        SweepPoint { index, values }
                    })
                    .collect())
            }
        }
    }
}

/// One segment of a dotted path: a key and optional array indices.
fn segments(path: &str) -> Result<Vec<(String, Vec<usize>)>, String> {
    path.split('.')
        .map(|seg| {
            let (key, rest) = seg.split_once('[').map_or((seg, ""), |(k, r)| (k, r));
            if key.is_empty() {
                return Err(format!("`{path}`: empty key"));
            }
            let mut idx = Vec::new();
            if !rest.is_empty() {
                for part in format!("[{rest}").split('[').skip(1) {
                    let i = part
                        .strip_suffix(']')
                        .and_then(|p| p.parse::<usize>().ok())
                        .ok_or_else(|| format!("`{path}`: bad index in `{seg}`"))?;
                    idx.push(i);
                }
            }
            Ok((key.to_string(), idx))
        })
        .collect()
}

/// Sets `path` in a TOML table to `value`, creating missing tables on the way.
///
/// # Errors
/// A path that goes through a non-table or an array index out of range.
pub fn set_path(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), String> {
    let segs = segments(path)?;
    let mut cur = table;
    for (si, (key, idx)) in segs.iter().enumerate() {
        let last = si + 1 == segs.len();
        if last && idx.is_empty() {
            cur.insert(key.clone(), value);
            return Ok(());
        }
        let mut v = cur.entry(key.clone()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        for (ii, &i) in idx.iter().enumerate() {
            let arr = v.as_array_mut().ok_or_else(|| format!("`{path}`: `{key}` is not an array"))?;
            let len = arr.len();
            let el = arr.get_mut(i).ok_or_else(|| format!("`{path}`: index {i} out of range (`{key}` has {len})"))?;
            if last && ii + 1 == idx.len() {
                *el = value;
                return Ok(());
            }
            v = el;
        }
        cur = v.as_table_mut().ok_or_else(|| format!("`{path}`: `{key}` is not a table"))?;
    }
    Ok(())
}

/// The scenario of one sweep point.
///
/// # Errors
/// [`ScenarioError`] naming the key.
pub fn apply(base: &LoadedScenario, params: &[SweepParam], point: &SweepPoint) -> Result<LoadedScenario, ScenarioError> {
    let mut table = base.scenario.to_table();
    for (p, v) in params.iter().zip(&point.values) {
        set_path(&mut table, &p.path, v.clone()).map_err(|m| ScenarioError::Invalid {
            origin: format!("{} (--param)", base.origin),
            key: p.path.clone(),
            message: m,
            location: None,
        })?;
    }
    let sc = Scenario::from_table(table, &format!("{} (--param)", base.origin))?;
    Ok(base.with_scenario(sc))
}

/// Text of a parameter value in the CSV.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => fmt_f64(*f),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The metric columns of a sweep row, after `index`, the parameters, `status` and `error`.
pub const METRIC_COLUMNS: [&str; 21] = [
    "link_rms",
    "link_max",
    "link_rms_after_transient",
    "link_max_after_transient",
    "motor_rms",
    "motor_rms_link_side",
    "motor_rms_after_transient",
    "deflection_rms",
    "deflection_rms_after_transient",
    "input_rms",
    "input_peak",
    "chattering_index",
    "saturation_fraction",
    "reaching_time",
    "settling_time",
    "alpha_hat_final",
    "alpha_hat_peak",
    "beta_hat_final",
    "beta_hat_peak",
    "samples",
    "diverged_at",
];

fn metric_values(m: &Metrics, diverged_at: Option<f64>) -> Vec<Option<f64>> {
    let est = |name: &str, peak: bool| m.estimates.get(name).map(|e| if peak { e.peak } else { e.final_value });
    vec![
        Some(m.link_error.rms),
        Some(m.link_error.max),
        m.link_error.rms_after_transient,
        m.link_error.max_after_transient,
        Some(m.motor_error.rms),
        Some(m.motor_error_link_side.rms),
        m.motor_error.rms_after_transient,
        Some(m.deflection_error.rms),
        m.deflection_error.rms_after_transient,
        Some(m.input_rms),
        Some(m.input_peak),
        Some(m.chattering_index),
        Some(m.saturation_fraction),
        m.sliding.and_then(|s| s.reaching_time),
        m.settling_time,
        est("alpha_hat", false),
        est("alpha_hat", true),
        est("beta_hat", false),
        est("beta_hat", true),
        Some(m.samples as f64),
        diverged_at,
    ]
}

/// The CSV header of a sweep.
pub fn header(params: &[SweepParam]) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    h.extend(params.iter().map(|p| p.path.clone()));
    h.push("status".into());
    h.push("error".into());
    h.extend(METRIC_COLUMNS.iter().map(|s| s.to_string()));
    h
}

/// One row of a sweep, as CSV fields.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRow {
    /// Run index.
    pub index: usize,
    /// Fields, matching [`header`].
    pub fields: Vec<String>,
}

/// Runs the given points in parallel (rayon), with a progress bar unless `quiet`.
/// A run that cannot be built gets status `invalid` and the message in `error`; a diverged
/// run gets `diverged` and its metrics up to the failure.
///
/// # Errors
/// The first point whose scenario does not validate, or (without `force`) whose design the
/// pre-run check refuses (nothing runs then).
pub fn run_points(
    base: &LoadedScenario,
    params: &[SweepParam],
    points: &[SweepPoint],
    quiet: bool,
    force: bool,
) -> Result<Vec<SweepRow>, ScenarioError> {
    let scenarios: Vec<LoadedScenario> = points.iter().map(|p| apply(base, params, p)).collect::<Result<_, _>>()?;
    if !force {
        // The pre-run check of every point before any runs (crate::precheck).
        let refused = points.par_iter().zip(scenarios.par_iter()).find_map_first(|(p, sc)| match crate::precheck::precheck(sc) {
            Ok(pre) if !pre.passed() => Some(Ok((p.index, pre))),
            Ok(_) => None,
            Err(e) => Some(Err(e)),
        });
        match refused {
            Some(Ok((index, pre))) => {
                return Err(ScenarioError::Invalid {
                    origin: format!("sweep point {index}"),
                    key: "controller".into(),
                    message: format!("{}; --force runs the sweep anyway", pre.line()),
                    location: None,
                })
            }
            Some(Err(e)) => return Err(e),
            None => {}
        }
    }
    let bar = if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(points.len() as u64) };
    if let Ok(style) = indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, eta {eta}") {
        bar.set_style(style.progress_chars("=> "));
    }
    let rows: Vec<SweepRow> = points
        .par_iter()
        .zip(scenarios.par_iter())
        .map(|(p, sc)| {
            let mut fields = vec![p.index.to_string()];
            fields.extend(p.values.iter().map(value_text));
            match evaluate(sc) {
                Ok((_, m, div, _, _)) => {
                    fields.push(if div.is_some() { "diverged" } else { "ok" }.into());
                    fields.push(div.as_ref().map(|d| d.to_string()).unwrap_or_default());
                    fields
                        .extend(metric_values(&m, div.as_ref().map(|d| d.time())).into_iter().map(|v| v.map(fmt_f64).unwrap_or_default()));
                }
                Err(e) => {
                    fields.push("invalid".into());
                    fields.push(e.to_string());
                    fields.extend(METRIC_COLUMNS.iter().map(|_| String::new()));
                }
            }
            bar.inc(1);
            SweepRow { index: p.index, fields }
        })
        .collect();
    bar.finish_and_clear();
    Ok(rows)
}

/// CSV text of a header and rows.
pub fn to_csv(header: &[String], rows: &[SweepRow]) -> String {
    let mut s = header.iter().map(|h| csv_field(h)).collect::<Vec<_>>().join(",");
    s.push('\n');
    for r in rows {
        s.push_str(&r.fields.iter().map(|f| csv_field(f)).collect::<Vec<_>>().join(","));
        s.push('\n');
    }
    s
}

/// Splits CSV text into records (quoted fields with `""` escapes).
pub fn parse_csv(text: &str) -> Result<Vec<Vec<String>>, String> {
    let mut out = Vec::new();
    let mut rec = Vec::new();
    let mut field = String::new();
    let mut chars = text.chars().peekable();
    let mut quoted = false;
    let mut any = false;
    while let Some(c) = chars.next() {
        any = true;
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => quoted = false,
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' if field.is_empty() => quoted = true,
            ',' => rec.push(std::mem::take(&mut field)),
            '\r' => {}
            '\n' => {
                rec.push(std::mem::take(&mut field));
                out.push(std::mem::take(&mut rec));
                any = false;
            }
            _ => field.push(c),
        }
    }
    if quoted {
        return Err("unterminated quoted field".into());
    }
    if any {
        rec.push(field);
        out.push(rec);
    }
    Ok(out)
}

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
    /// Rows with status `invalid`.
    pub invalid: usize,
    /// The parameter columns.
    pub params: Vec<String>,
    /// Statistics per metric column.
    pub metrics: BTreeMap<String, ColumnStats>,
    /// The run with the smallest link RMS after the transient (or over the whole run).
    pub best: Option<Best>,
}

/// Summarizes sweep rows (from [`run_points`] or a merged CSV).
pub fn summarize(header: &[String], rows: &[SweepRow]) -> SweepSummary {
    let col = |name: &str| header.iter().position(|h| h == name);
    let status = col("status").unwrap_or(usize::MAX);
    let params: Vec<String> = header.iter().skip(1).take(status.saturating_sub(1)).cloned().collect();
    let count = |s: &str| rows.iter().filter(|r| r.fields.get(status).map(String::as_str) == Some(s)).count();
    let ok_rows: Vec<&SweepRow> = rows.iter().filter(|r| r.fields.get(status).map(String::as_str) == Some("ok")).collect();
    let mut metrics = BTreeMap::new();
    for name in METRIC_COLUMNS {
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
    SweepSummary { runs: rows.len(), ok: count("ok"), diverged: count("diverged"), invalid: count("invalid"), params, metrics, best }
}

/// The CSV files a merge argument stands for: a file itself, or in a directory the shard
/// files `sweep.shard-*-of-*.csv` (else its `sweep.csv`).
pub fn merge_inputs(arg: &Path) -> Result<Vec<PathBuf>, String> {
    if arg.is_file() {
        return Ok(vec![arg.to_path_buf()]);
    }
    if !arg.is_dir() {
        return Err(format!("`{}`: no such file or directory", arg.display()));
    }
    let mut shards: Vec<PathBuf> = std::fs::read_dir(arg)
        .map_err(|e| format!("`{}`: {e}", arg.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("sweep.shard-") && n.ends_with(".csv")))
        .collect();
    shards.sort();
    if shards.is_empty() {
        let whole = arg.join("sweep.csv");
        if whole.is_file() {
            return Ok(vec![whole]);
        }
        return Err(format!("`{}`: no sweep.shard-*.csv or sweep.csv in it", arg.display()));
    }
    Ok(shards)
}

/// Joins sweep CSVs: the headers must agree, an index may appear once; rows come out sorted
/// by index.
///
/// # Errors
/// A file that cannot be read, a header mismatch, a duplicate index, a malformed row.
pub fn merge(files: &[PathBuf]) -> Result<(Vec<String>, Vec<SweepRow>), String> {
    let mut header: Option<(Vec<String>, PathBuf)> = None;
    let mut rows: BTreeMap<usize, (SweepRow, PathBuf)> = BTreeMap::new();
    for f in files {
        let text = std::fs::read_to_string(f).map_err(|e| format!("`{}`: {e}", f.display()))?;
        let recs = parse_csv(&text).map_err(|e| format!("`{}`: {e}", f.display()))?;
        let mut it = recs.into_iter();
        let h = it.next().ok_or_else(|| format!("`{}`: empty file", f.display()))?;
        if h.first().map(String::as_str) != Some("index") {
            return Err(format!("`{}`: not a sweep CSV (first column is not `index`)", f.display()));
        }
        match &header {
            None => header = Some((h.clone(), f.clone())),
            Some((h0, f0)) if *h0 != h => return Err(format!("`{}`: its columns differ from `{}`'s", f.display(), f0.display())),
            _ => {}
        }
        for (line, fields) in it.enumerate() {
            if fields.len() != h.len() {
                return Err(format!("`{}` line {}: {} fields, header has {}", f.display(), line + 2, fields.len(), h.len()));
            }
            let index = fields[0]
                .parse::<usize>()
                .map_err(|_| format!("`{}` line {}: index `{}` is not a number", f.display(), line + 2, fields[0]))?;
            if let Some((_, other)) = rows.get(&index) {
                return Err(format!("run {index} appears in both `{}` and `{}`", other.display(), f.display()));
            }
            rows.insert(index, (SweepRow { index, fields }, f.clone()));
        }
    }
    let (h, _) = header.ok_or("nothing to merge")?;
    Ok((h, rows.into_values().map(|(r, _)| r).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_order_is_first_parameter_slowest() {
        let plan = SweepPlan {
            params: vec![SweepParam::parse("a=1,2").unwrap(), SweepParam::parse("b.c=0.5,0.6,0.7").unwrap()],
            mode: SweepMode::Grid,
        };
        let pts = plan.points().unwrap();
        assert_eq!(pts.len(), 6);
        assert_eq!(pts[4].values, vec![toml::Value::Integer(2), toml::Value::Float(0.6)]);
    }

    #[test]
    fn monte_carlo_draws_depend_on_seed_and_index_only() {
        let plan = SweepPlan {
            params: vec![SweepParam::parse("x=0.8..1.2").unwrap(), SweepParam::parse("y=1,2,3").unwrap()],
            mode: SweepMode::MonteCarlo { samples: 50, seed: 7 },
        };
        let a = plan.points().unwrap();
        let b = SweepPlan { mode: SweepMode::MonteCarlo { samples: 20, seed: 7 }, ..plan.clone() }.points().unwrap();
        assert_eq!(&a[..20], &b[..]);
        for p in &a {
            let x = p.values[0].as_float().unwrap();
            assert!((0.8..1.2).contains(&x));
        }
        assert!(a.windows(2).any(|w| w[0].values != w[1].values));
    }

    #[test]
    fn shards_partition_the_indices() {
        let s0 = Shard::parse("0/3").unwrap();
        let s1 = Shard::parse("1/3").unwrap();
        let s2 = Shard::parse("2/3").unwrap();
        for k in 0..30 {
            assert_eq!([s0, s1, s2].iter().filter(|s| s.contains(k)).count(), 1);
        }
        assert!(Shard::parse("3/3").is_err());
        assert!(Shard::parse("1").is_err());
    }

    #[test]
    fn set_path_creates_tables_and_indexes_arrays() {
        let mut t: toml::Table = toml::from_str("[initial]\noffset = [0.1, 0.2]\n").unwrap();
        set_path(&mut t, "plant.perturbation.stiffness_scale", toml::Value::Float(1.2)).unwrap();
        set_path(&mut t, "initial.offset[1]", toml::Value::Float(0.3)).unwrap();
        assert_eq!(t["plant"]["perturbation"]["stiffness_scale"].as_float(), Some(1.2));
        assert_eq!(t["initial"]["offset"][1].as_float(), Some(0.3));
        assert!(set_path(&mut t, "initial.offset[5]", toml::Value::Float(0.3)).is_err());
        assert!(set_path(&mut t, "initial.offset.x", toml::Value::Float(0.3)).is_err());
    }

    #[test]
    fn csv_round_trips_quoted_fields() {
        let h = vec!["index".to_string(), "error".to_string()];
        let rows = vec![SweepRow { index: 0, fields: vec!["0".into(), "a, \"b\"".into()] }];
        let parsed = parse_csv(&to_csv(&h, &rows)).unwrap();
        assert_eq!(parsed, vec![h, rows[0].fields.clone()]);
    }

    #[test]
    fn bad_params_are_rejected() {
        assert!(SweepParam::parse("novalue").is_err());
        assert!(SweepParam::parse("a=2..1").is_err());
        assert!(SweepParam::parse("a=").is_err());
        assert!(SweepPlan { params: vec![SweepParam::parse("a=0..1").unwrap()], mode: SweepMode::Grid }.points().is_err());
    }
}
