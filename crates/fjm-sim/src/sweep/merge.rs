//! Joining the shard CSVs of a sweep into the file one unsharded sweep writes. Each refusal
//! is one line naming the file: a CSV without its manifest, a shard of another sweep
//! (scenario, grid, mode, run or shard count, fjm version), a shard given twice or missing, a
//! shard with fewer rows than runs (e.g. header only), a row outside its shard.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::csv::{header, parse_csv, SweepRow};
use super::manifest::Manifest;
use super::plan::Shard;
use super::SweepError;

/// The CSV files a merge argument stands for: a file itself, or in a directory the shard
/// files `sweep.shard-*-of-*.csv` (else its `sweep.csv`).
///
/// # Errors
/// [`SweepError::Io`] for a path that is neither, or a directory without sweep files.
pub fn merge_inputs(arg: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let io = |message: String| SweepError::Io { path: arg.to_path_buf(), message };
    if arg.is_file() {
        return Ok(vec![arg.to_path_buf()]);
    }
    if !arg.is_dir() {
        return Err(io("no such file or directory".into()));
    }
    let mut shards: Vec<PathBuf> = std::fs::read_dir(arg)
        .map_err(|e| io(e.to_string()))?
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
        return Err(io("no sweep.shard-*.csv or sweep.csv in it".into()));
    }
    Ok(shards)
}

/// A merged sweep: header, rows by index, and the manifest of the whole.
#[derive(Clone, Debug, PartialEq)]
pub struct Merged {
    /// The CSV header.
    pub header: Vec<String>,
    /// Every run, sorted by index.
    pub rows: Vec<SweepRow>,
    /// The manifest of the merged file (shard 0 of 1; `csv` to be set by the writer).
    pub manifest: Manifest,
}

/// The rows of one shard file, checked against its manifest.
fn read_rows(f: &Path, m: &Manifest, head: &[String]) -> Result<Vec<SweepRow>, SweepError> {
    if m.interrupted {
        return Err(SweepError::InterruptedShard { path: f.to_path_buf() });
    }
    let malformed = |line: Option<usize>, message: String| SweepError::Malformed { path: f.to_path_buf(), line, message };
    let text = std::fs::read_to_string(f).map_err(|e| SweepError::Io { path: f.to_path_buf(), message: e.to_string() })?;
    let recs = parse_csv(&text).map_err(|e| malformed(None, e))?;
    let mut it = recs.into_iter();
    let h = it.next().ok_or_else(|| malformed(None, "empty file".into()))?;
    if h.first().map(String::as_str) != Some("index") {
        return Err(malformed(Some(1), "not a sweep CSV (first column is not `index`)".into()));
    }
    if h != head {
        return Err(malformed(Some(1), "its columns are not those of the sweep its manifest describes".into()));
    }
    let shard = m.shard();
    let mut rows: Vec<SweepRow> = Vec::new();
    for (i, fields) in it.enumerate() {
        let line = i + 2;
        if fields.len() != h.len() {
            return Err(malformed(Some(line), format!("{} fields, header has {}", fields.len(), h.len())));
        }
        let index = fields[0].parse::<usize>().map_err(|_| malformed(Some(line), format!("index `{}` is not a number", fields[0])))?;
        if index >= m.runs || !shard.contains(index) {
            return Err(SweepError::OutOfRange {
                path: f.to_path_buf(),
                line,
                index,
                shard: shard.index,
                count: shard.count,
                total: m.runs,
            });
        }
        if rows.iter().any(|r| r.index == index) {
            return Err(SweepError::DuplicateRun { index, first: f.to_path_buf(), second: f.to_path_buf() });
        }
        rows.push(SweepRow { index, fields });
    }
    let expected = shard.runs_of(m.runs);
    if rows.len() != expected {
        return Err(SweepError::IncompleteShard { path: f.to_path_buf(), rows: rows.len(), expected });
    }
    Ok(rows)
}

/// Joins sweep CSVs (each with its manifest): all of one sweep, every shard exactly once and
/// complete; rows come out sorted by index.
///
/// # Errors
/// The first refusal, one line (see the module doc).
pub fn merge(files: &[PathBuf]) -> Result<Merged, SweepError> {
    let mut first: Option<(Manifest, PathBuf, Vec<String>)> = None;
    let mut shards: BTreeMap<usize, PathBuf> = BTreeMap::new();
    let mut rows: BTreeMap<usize, (SweepRow, PathBuf)> = BTreeMap::new();
    for f in files {
        let m = Manifest::read_for(f)?;
        let head = match &first {
            None => {
                let params: Vec<String> = m.params.iter().map(|p| p.path.clone()).collect();
                let mut h = header(&[]);
                h.splice(1..1, params);
                first = Some((m.clone(), f.clone(), h.clone()));
                h
            }
            Some((m0, f0, h)) => {
                if let Some((what, expected, found)) = m0.differs_from(&m) {
                    return Err(SweepError::Foreign { path: f.clone(), first: f0.clone(), what, expected, found });
                }
                h.clone()
            }
        };
        if let Some(other) = shards.get(&m.shard.index) {
            return Err(SweepError::DuplicateShard { index: m.shard.index, count: m.shard.count, first: other.clone(), second: f.clone() });
        }
        shards.insert(m.shard.index, f.clone());
        for r in read_rows(f, &m, &head)? {
            if let Some((_, other)) = rows.get(&r.index) {
                return Err(SweepError::DuplicateRun { index: r.index, first: other.clone(), second: f.clone() });
            }
            rows.insert(r.index, (r, f.clone()));
        }
    }
    let (m0, _, head) = first.ok_or(SweepError::NothingToMerge)?;
    let missing: Vec<usize> = (0..m0.shard.count).filter(|i| !shards.contains_key(i)).collect();
    if !missing.is_empty() {
        return Err(SweepError::MissingShards { missing, count: m0.shard.count });
    }
    let rows: Vec<SweepRow> = rows.into_values().map(|(r, _)| r).collect();
    let whole = Shard::WHOLE;
    let manifest =
        Manifest { shard: super::ManifestShard { index: whole.index, count: whole.count }, rows: rows.len(), csv: String::new(), ..m0 };
    Ok(Merged { header: head, rows, manifest })
}
