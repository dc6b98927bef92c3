//! A run's results as MAT variables, written from a finished record ([`write_results_mat`]) or
//! streamed while the run proceeds ([`MatStream`]), through one writer.
//!
//! Every large variable is a set of `trajectory.csv` columns (by their index in a row
//! `[t, x, x_des, u, diagnostics, internal states]`); the writer asks a column source for
//! each column's values in row order. A record is one such source; [`MatStream`]'s is a
//! temporary file of column-major chunks, so a long run's MAT-file costs a fixed buffer of
//! memory (about 1 MiB), not its length.

use std::collections::HashSet;
use std::fs::File;
use std::io::{self, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::{double_head, file_header, invalid, is_matlab_name, json_to_mat, matlab_name, matrix, MatValue};
use crate::output::{temp_sibling, trajectory_header, written_indices};
use crate::run::{Record, Sample, SampleSink};
use crate::summary::Summary;

/// One variable of a run's MAT-file.
enum ResultVar {
    /// An `N × cols.len()` double matrix of these trajectory columns.
    Columns(Vec<usize>),
    /// A small value (names, the summary).
    Value(MatValue),
}

/// Values per trajectory row: t, x, x_des, u, diagnostics, internal states.
fn row_width(rec: &Record) -> usize {
    1 + 9 * rec.n() + rec.diagnostic_names.len() + rec.internal_names.len()
}

/// The variables of a run's MAT-file (the table in the module docs of [`super`]), in order.
fn results_plan(rec: &Record, summary: &Value) -> Vec<(String, ResultVar)> {
    let n = rec.n();
    let (x0, xd0, u0, d0) = (1, 1 + 4 * n, 1 + 8 * n, 1 + 9 * n);
    let z0 = d0 + rec.diagnostic_names.len();
    let range = |a: usize, b: usize| ResultVar::Columns((a..b).collect());
    let mut taken = HashSet::new();
    let mut vars = Vec::new();
    let mut push = |name: &str, v: ResultVar, taken: &mut HashSet<String>| vars.push((matlab_name(name, taken), v));
    push("t", ResultVar::Columns(vec![0]), &mut taken);
    for (i, b) in ["q", "theta_m", "dq", "dtheta_m"].iter().enumerate() {
        push(b, range(x0 + i * n, x0 + (i + 1) * n), &mut taken);
    }
    for (i, b) in ["q_des", "theta_m_des", "dq_des", "dtheta_m_des"].iter().enumerate() {
        push(b, range(xd0 + i * n, xd0 + (i + 1) * n), &mut taken);
    }
    push("u", range(u0, u0 + n), &mut taken);
    push("s", ResultVar::Columns(rec.sliding_indices().into_iter().map(|c| d0 + c).collect()), &mut taken);
    push("z", range(z0, z0 + rec.internal_names.len()), &mut taken);
    push("joint_names", ResultVar::Value(MatValue::strings(&rec.joint_names)), &mut taken);
    push("summary", ResultVar::Value(json_to_mat(summary)), &mut taken);
    // every trajectory.csv column after t
    for (j, name) in trajectory_header(rec).iter().enumerate().skip(1) {
        push(name, ResultVar::Columns(vec![j]), &mut taken);
    }
    vars
}

/// Value `c` of trajectory row `k` of `rec`.
fn row_value(rec: &Record, k: usize, c: usize) -> f64 {
    let (nx, nu, nd) = (4 * rec.n(), rec.n(), rec.diagnostic_names.len());
    match c {
        0 => rec.t[k],
        c if c <= nx => rec.x(k)[c - 1],
        c if c <= 2 * nx => rec.x_des(k)[c - 1 - nx],
        c if c <= 2 * nx + nu => rec.u(k)[c - 1 - 2 * nx],
        c if c <= 2 * nx + nu + nd => rec.diag(k)[c - 1 - 2 * nx - nu],
        c => rec.z(k)[c - 1 - 2 * nx - nu - nd],
    }
}

/// The variables of a run's MAT-file as values: the samples `rows` of `rec` and `summary` (as
/// `summary.json` has it). What [`write_results_mat`] writes, held in memory.
pub fn results_variables(rec: &Record, rows: &[usize], summary: &Value) -> Vec<(String, MatValue)> {
    results_plan(rec, summary)
        .into_iter()
        .map(|(name, v)| match v {
            ResultVar::Value(v) => (name, v),
            ResultVar::Columns(cols) => {
                let data = cols.iter().flat_map(|&c| rows.iter().map(move |&k| row_value(rec, k, c))).collect();
                (name, MatValue::Double { rows: rows.len(), cols: cols.len(), data })
            }
        })
        .collect()
}

/// A source of trajectory columns: `rows` rows, column `c`'s values handed out in row order,
/// piece by piece.
trait ColumnSource {
    fn rows(&self) -> usize;
    fn column(&mut self, c: usize, out: &mut dyn FnMut(&[f64]) -> io::Result<()>) -> io::Result<()>;
}

/// The samples `rows` of a record.
struct RecordColumns<'a> {
    rec: &'a Record,
    rows: Vec<usize>,
    buf: Vec<f64>,
}

impl ColumnSource for RecordColumns<'_> {
    fn rows(&self) -> usize {
        self.rows.len()
    }

    fn column(&mut self, c: usize, out: &mut dyn FnMut(&[f64]) -> io::Result<()>) -> io::Result<()> {
        for block in self.rows.chunks(1024) {
            self.buf.clear();
            self.buf.extend(block.iter().map(|&k| row_value(self.rec, k, c)));
            out(&self.buf)?;
        }
        Ok(())
    }
}

/// Writes the MAT-file of `plan` with the columns of `src` to `w`.
fn write_plan(w: &mut dyn Write, plan: &[(String, ResultVar)], src: &mut dyn ColumnSource) -> io::Result<()> {
    w.write_all(&file_header())?;
    let mut seen = HashSet::new();
    let mut bytes = Vec::new();
    for (name, v) in plan {
        if !is_matlab_name(name) || !seen.insert(name.as_str()) {
            return Err(invalid(format!("variable `{name}` is not a MATLAB identifier or repeats")));
        }
        match v {
            ResultVar::Value(v) => {
                bytes.clear();
                matrix(&mut bytes, name, v)?;
                w.write_all(&bytes)?;
            }
            ResultVar::Columns(cols) => {
                let rows = src.rows();
                w.write_all(&double_head(name, rows, cols.len())?)?;
                for &c in cols {
                    let mut written = 0;
                    src.column(c, &mut |vals| {
                        bytes.clear();
                        bytes.extend(vals.iter().flat_map(|v| v.to_le_bytes()));
                        written += vals.len();
                        w.write_all(&bytes)
                    })?;
                    if written != rows {
                        return Err(io::Error::other(format!("{name}: column {c} has {written} values for {rows} rows")));
                    }
                }
            }
        }
    }
    Ok(())
}

/// Writes `plan` to `path` through a temporary file in its directory, then renames it.
fn write_plan_to(path: &Path, plan: &[(String, ResultVar)], src: &mut dyn ColumnSource) -> io::Result<()> {
    let ctx = |e: io::Error, p: &Path| io::Error::new(e.kind(), format!("{}: {e}", p.display()));
    let tmp = temp_sibling(path, "tmp");
    let result = (|| {
        let mut w = BufWriter::with_capacity(1 << 16, File::create(&tmp)?);
        write_plan(&mut w, plan, src)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all().ok();
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| ctx(e, path))
}

/// Writes the MAT-file of a run to `path`: the samples of `rec` that `trajectory.csv` keeps
/// for `decimate` (every `decimate`-th and the last; 1: all) and `summary`. Atomic (a
/// temporary file, then a rename).
///
/// # Errors
/// I/O errors, with the path.
pub fn write_results_mat(path: &Path, rec: &Record, decimate: usize, summary: &Summary) -> io::Result<()> {
    let json = serde_json::to_value(summary).map_err(io::Error::other)?;
    let mut src = RecordColumns { rec, rows: written_indices(rec.len(), decimate), buf: Vec::with_capacity(1024) };
    write_plan_to(path, &results_plan(rec, &json), &mut src)
}

/// Trajectory rows kept in a temporary file as column-major chunks of `chunk` rows: chunk i
/// holds, for each column c, its `chunk` values; the rows after the last full chunk stay in
/// memory. Deleted when dropped.
struct ColumnStore {
    path: PathBuf,
    file: File,
    width: usize,
    chunk: usize,
    /// The open chunk, column-major: column c's values at `c * chunk ..`.
    buf: Vec<f64>,
    filled: usize,
    chunks: usize,
    bytes: Vec<u8>,
    vals: Vec<f64>,
}

impl ColumnStore {
    fn create(path: PathBuf, width: usize, chunk: usize) -> io::Result<Self> {
        let file = File::options().read(true).write(true).create(true).truncate(true).open(&path)?;
        let chunk = chunk.max(1);
        Ok(Self {
            path,
            file,
            width,
            chunk,
            buf: vec![0.0; width * chunk],
            filled: 0,
            chunks: 0,
            bytes: Vec::with_capacity(8 * width * chunk),
            vals: Vec::with_capacity(chunk),
        })
    }

    /// Appends one row (`width` values).
    fn push(&mut self, row: &[f64]) -> io::Result<()> {
        debug_assert_eq!(row.len(), self.width);
        for (c, v) in row.iter().enumerate() {
            self.buf[c * self.chunk + self.filled] = *v;
        }
        self.filled += 1;
        if self.filled == self.chunk {
            self.bytes.clear();
            self.bytes.extend(self.buf.iter().flat_map(|v| v.to_le_bytes()));
            self.file.seek(SeekFrom::Start((self.chunks * self.width * self.chunk * 8) as u64))?;
            self.file.write_all(&self.bytes)?;
            self.chunks += 1;
            self.filled = 0;
        }
        Ok(())
    }
}

impl ColumnSource for ColumnStore {
    fn rows(&self) -> usize {
        self.chunks * self.chunk + self.filled
    }

    fn column(&mut self, c: usize, out: &mut dyn FnMut(&[f64]) -> io::Result<()>) -> io::Result<()> {
        for i in 0..self.chunks {
            self.file.seek(SeekFrom::Start(((i * self.width + c) * self.chunk * 8) as u64))?;
            self.bytes.resize(self.chunk * 8, 0);
            self.file.read_exact(&mut self.bytes)?;
            self.vals.clear();
            self.vals.extend(self.bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))));
            out(&self.vals)?;
        }
        out(&self.buf[c * self.chunk..c * self.chunk + self.filled])
    }
}

impl Drop for ColumnStore {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The rows of `trajectory.csv` (every `decimate`-th sample from k = 0, and the last) taken
/// as the run proceeds and written as `results.mat` by [`MatStream::finish`]. The rows go to
/// a temporary file next to the MAT-file (removed at the end), so memory stays at a fixed
/// buffer of about 1 MiB however long the run; `sample` does not allocate.
pub struct MatStream {
    path: PathBuf,
    layout: Record,
    decimate: usize,
    store: ColumnStore,
    row: Vec<f64>,
    /// The latest sample, written at the end when `pending` (its k is not a multiple of
    /// `decimate`, so no decimated row holds it).
    last: Vec<f64>,
    pending: bool,
    error: Option<io::Error>,
}

impl std::fmt::Debug for MatStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MatStream").field("path", &self.path).field("rows", &self.store.rows()).finish_non_exhaustive()
    }
}

impl MatStream {
    /// A stream for the MAT-file `path` of a run with `layout`'s columns, decimated by
    /// `decimate`.
    ///
    /// # Errors
    /// When the temporary file next to `path` cannot be created.
    pub fn create(path: &Path, layout: &Record, decimate: usize) -> io::Result<Self> {
        let width = row_width(layout);
        // about 1 MiB of f64 per chunk
        Self::with_chunk(path, layout, decimate, ((1 << 17) / width).max(64))
    }

    fn with_chunk(path: &Path, layout: &Record, decimate: usize, chunk: usize) -> io::Result<Self> {
        let width = row_width(layout);
        let cols = temp_sibling(path, "columns");
        let store =
            ColumnStore::create(cols.clone(), width, chunk).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", cols.display())))?;
        let mut layout = layout.clone();
        for v in [&mut layout.t, &mut layout.x, &mut layout.x_des, &mut layout.u, &mut layout.diag, &mut layout.z] {
            *v = Vec::new();
        }
        Ok(Self {
            path: path.to_path_buf(),
            layout,
            decimate: decimate.max(1),
            store,
            row: vec![0.0; width],
            last: vec![0.0; width],
            pending: false,
            error: None,
        })
    }

    /// Writes the MAT-file with `summary` (atomically) and removes the temporary file.
    ///
    /// # Errors
    /// The first I/O error of the run's writes, or of this one, with the path.
    pub fn finish(self, summary: &Summary) -> io::Result<()> {
        let json = serde_json::to_value(summary).map_err(io::Error::other)?;
        self.finish_json(&json)
    }

    fn finish_json(mut self, summary: &Value) -> io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(io::Error::new(e.kind(), format!("{}: {e}", self.path.display())));
        }
        if self.pending {
            let last = std::mem::take(&mut self.last);
            self.store.push(&last).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", self.path.display())))?;
        }
        write_plan_to(&self.path, &results_plan(&self.layout, summary), &mut self.store)
    }
}

impl SampleSink for MatStream {
    fn sample(&mut self, s: &Sample<'_>) {
        let mut i = 0;
        for part in [std::slice::from_ref(&s.t), s.x, s.x_des, s.u, s.diag, s.z] {
            self.row[i..i + part.len()].copy_from_slice(part);
            i += part.len();
        }
        if s.k.is_multiple_of(self.decimate) {
            self.pending = false;
            if self.error.is_none() {
                if let Err(e) = self.store.push(&self.row) {
                    self.error = Some(e);
                }
            }
        } else {
            self.last.copy_from_slice(&self.row);
            self.pending = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A record of `len` samples of a 1-joint controller with two diagnostics (the first a
    /// sliding variable) and one internal state; every value distinct.
    fn record(len: usize) -> Record {
        let mut rec = Record {
            joint_names: vec!["j".into()],
            diagnostic_names: vec!["s_j".into(), "other".into()],
            internal_names: vec!["z0".into()],
            reduction: vec![0.5],
            input_limits: vec![f64::INFINITY],
            ..Default::default()
        };
        rec.signals.sliding = 0..1;
        for k in 0..len {
            let f = k as f64;
            rec.t.push(f * 1e-3);
            rec.x.extend([f, f + 0.1, f + 0.2, f + 0.3]);
            rec.x_des.extend([-f, -f - 0.1, -f - 0.2, -f - 0.3]);
            rec.u.push(f * 10.0);
            rec.diag.extend([f * 100.0, f * 1000.0]);
            rec.z.push(f * 1e4);
        }
        rec
    }

    fn in_memory(rec: &Record, decimate: usize, summary: &Value) -> Vec<u8> {
        super::super::mat_file(&results_variables(rec, &written_indices(rec.len(), decimate), summary)).unwrap()
    }

    #[test]
    fn the_stream_writes_the_bytes_of_the_whole_record_for_any_length_chunk_and_decimation() {
        let dir = std::env::temp_dir().join(format!("fjm-sim-mat-stream-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let summary: Value = serde_json::from_str(r#"{"name": "x", "metrics": {"link_rms": 0.5}, "files": ["a", "b"]}"#).unwrap();
        let path = dir.join("results.mat");
        for len in [1usize, 2, 3, 7, 10, 31] {
            let rec = record(len);
            for decimate in [1usize, 2, 3, 10] {
                let want = in_memory(&rec, decimate, &summary);
                // the record path (the Python package's save_mat)
                let mut src = RecordColumns { rec: &rec, rows: written_indices(rec.len(), decimate), buf: Vec::new() };
                write_plan_to(&path, &results_plan(&rec, &summary), &mut src).unwrap();
                assert_eq!(std::fs::read(&path).unwrap(), want, "record, {len} samples, decimate {decimate}");
                // the streamed path, chunks of 1, 2 and 4 rows (full and partial chunks)
                for chunk in [1usize, 2, 4, 64] {
                    let mut m = MatStream::with_chunk(&path, &rec, decimate, chunk).unwrap();
                    for k in 0..len {
                        m.sample(&Sample { k, t: rec.t[k], x: rec.x(k), x_des: rec.x_des(k), u: rec.u(k), diag: rec.diag(k), z: rec.z(k) });
                    }
                    m.finish_json(&summary).unwrap();
                    assert_eq!(std::fs::read(&path).unwrap(), want, "stream, {len} samples, decimate {decimate}, chunk {chunk}");
                }
            }
        }
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(left, [std::ffi::OsString::from("results.mat")], "no temporary file left");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_layout_puts_blocks_then_every_column() {
        let rec = record(4);
        let vars = results_variables(&rec, &[0, 3], &Value::Null);
        let names: Vec<&str> = vars.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            &names[..13],
            ["t", "q", "theta_m", "dq", "dtheta_m", "q_des", "theta_m_des", "dq_des", "dtheta_m_des", "u", "s", "z", "joint_names"]
        );
        let get = |name: &str| vars.iter().find(|(n, _)| n == name).map(|(_, v)| v.clone()).unwrap();
        assert_eq!(get("t"), MatValue::Double { rows: 2, cols: 1, data: vec![0.0, 3e-3] });
        assert_eq!(get("dq_des"), MatValue::Double { rows: 2, cols: 1, data: vec![-0.2, -3.2] });
        assert_eq!(get("s"), MatValue::Double { rows: 2, cols: 1, data: vec![0.0, 300.0] });
        assert_eq!(get("z"), MatValue::Double { rows: 2, cols: 1, data: vec![0.0, 3e4] });
        assert_eq!(get("other"), MatValue::Double { rows: 2, cols: 1, data: vec![0.0, 3000.0] });
        assert_eq!(get("u_j"), MatValue::Double { rows: 2, cols: 1, data: vec![0.0, 30.0] });
    }

    #[test]
    fn a_write_error_during_the_run_is_reported_at_the_end() {
        let dir = std::env::temp_dir().join(format!("fjm-sim-mat-error-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rec = record(3);
        let mut m = MatStream::with_chunk(&dir.join("results.mat"), &rec, 1, 1).unwrap();
        m.error = Some(io::Error::other("disk full"));
        m.sample(&Sample { k: 0, t: 0.0, x: rec.x(0), x_des: rec.x_des(0), u: rec.u(0), diag: rec.diag(0), z: rec.z(0) });
        let e = m.finish_json(&Value::Null).unwrap_err();
        assert!(e.to_string().contains("results.mat: disk full"), "{e}");
        assert!(!dir.join("results.mat").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
