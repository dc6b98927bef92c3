//! MATLAB files: a small writer of level-5 MAT-files (uncompressed; `load` in MATLAB and
//! `scipy.io.loadmat` read them) and the results of a run as MAT variables.
//!
//! One writer serves `fjm run --mat` / `fjm compare --mat` ([`MatRows`] collects the rows of
//! `trajectory.csv` while the run proceeds) and the Python package's `save_mat`
//! ([`write_results_mat`] on a finished record), so both files have the same layout:
//!
//! | variable | size | what |
//! |---|---|---|
//! | `t` | N × 1 | sample times |
//! | `q`, `theta_m`, `dq`, `dtheta_m`, `q_des`, … `dtheta_m_des` | N × n | the blocks of x and x_des |
//! | `u` | N × n | applied inputs |
//! | `s`, `z` | N × m | sliding variables, controller internal states |
//! | `joint_names` | n × 1 cell | joints in model order |
//! | `summary` | struct | `summary.json` (JSON `null` → `[]`, arrays of numbers → column vectors, other arrays → cells) |
//! | every other `trajectory.csv` column | N × 1 | by its name made a MATLAB identifier ([`matlab_name`]) |
//!
//! The format is MathWorks' "MAT-File Format" (level 5): a 128-byte header, then one
//! `miMATRIX` element per variable with its array flags, dimensions, name and column-major
//! data, every element padded to 8 bytes.

use std::collections::HashSet;
use std::io;
use std::path::Path;

use serde_json::Value;

use crate::output::{atomic_write, trajectory_header, written_indices};
use crate::run::{Record, Sample, SampleSink};
use crate::summary::Summary;

/// The longest MATLAB identifier (`namelengthmax`).
pub const NAME_MAX: usize = 63;

/// One MATLAB value.
#[derive(Clone, Debug, PartialEq)]
pub enum MatValue {
    /// A real double matrix, `data` column-major (`rows · cols` values).
    Double {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
        /// Column-major values.
        data: Vec<f64>,
    },
    /// A logical matrix, column-major.
    Logical {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
        /// Column-major values.
        data: Vec<bool>,
    },
    /// A character row vector (`''` when empty).
    Char(String),
    /// A cell array, items column-major.
    Cell {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
        /// Column-major items.
        items: Vec<MatValue>,
    },
    /// A 1 × 1 struct; field names must be MATLAB identifiers, each once.
    Struct(Vec<(String, MatValue)>),
}

impl MatValue {
    /// A 1 × 1 double.
    pub fn scalar(v: f64) -> Self {
        Self::Double { rows: 1, cols: 1, data: vec![v] }
    }

    /// A column vector.
    pub fn column(data: Vec<f64>) -> Self {
        Self::Double { rows: data.len(), cols: 1, data }
    }

    /// `[]`.
    pub fn empty() -> Self {
        Self::Double { rows: 0, cols: 0, data: Vec::new() }
    }

    /// A column cell of strings.
    pub fn strings<S: AsRef<str>>(items: &[S]) -> Self {
        Self::Cell { rows: items.len(), cols: 1, items: items.iter().map(|s| Self::Char(s.as_ref().to_string())).collect() }
    }
}

/// A valid MATLAB identifier for `name` not in `taken` (then added to it): characters other
/// than ASCII letters, digits and `_` become `_`, a name not starting with a letter gets `v_`
/// in front, at most [`NAME_MAX`] characters, `_1`, `_2`, … appended on a clash.
pub fn matlab_name(name: &str, taken: &mut HashSet<String>) -> String {
    let mut s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if !s.starts_with(|c: char| c.is_ascii_alphabetic()) {
        s.insert_str(0, "v_");
    }
    s.truncate(NAME_MAX);
    let base = s.clone();
    let mut k = 1;
    while taken.contains(&s) {
        let suffix = format!("_{k}");
        s = format!("{}{suffix}", &base[..base.len().min(NAME_MAX - suffix.len())]);
        k += 1;
    }
    taken.insert(s.clone());
    s
}

/// True for a valid MATLAB identifier.
pub fn is_matlab_name(s: &str) -> bool {
    s.len() <= NAME_MAX && s.starts_with(|c: char| c.is_ascii_alphabetic()) && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// JSON as MATLAB data: objects → structs (keys made identifiers), numbers → doubles, `true`/
/// `false` → logicals, strings → char, `null` → `[]`; arrays of numbers (or of booleans) →
/// column vectors, other arrays → column cells (`{}` when empty).
pub fn json_to_mat(v: &Value) -> MatValue {
    match v {
        Value::Null => MatValue::empty(),
        Value::Bool(b) => MatValue::Logical { rows: 1, cols: 1, data: vec![*b] },
        Value::Number(n) => MatValue::scalar(n.as_f64().unwrap_or(f64::NAN)),
        Value::String(s) => MatValue::Char(s.clone()),
        Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_number) => {
            MatValue::column(a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
        }
        Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_boolean) => {
            MatValue::Logical { rows: a.len(), cols: 1, data: a.iter().map(|x| x.as_bool() == Some(true)).collect() }
        }
        Value::Array(a) => MatValue::Cell { rows: a.len(), cols: usize::from(!a.is_empty()), items: a.iter().map(json_to_mat).collect() },
        Value::Object(o) => {
            let mut taken = HashSet::new();
            MatValue::Struct(o.iter().map(|(k, x)| (matlab_name(k, &mut taken), json_to_mat(x))).collect())
        }
    }
}

// MAT data types and array classes (MAT-File Format, tables 1-3 and 1-4).
const MI_INT8: u32 = 1;
const MI_UINT8: u32 = 2;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_DOUBLE: u32 = 9;
const MI_MATRIX: u32 = 14;
const MI_UTF8: u32 = 16;
const MX_CELL: u32 = 1;
const MX_STRUCT: u32 = 2;
const MX_CHAR: u32 = 4;
const MX_DOUBLE: u32 = 6;
const MX_UINT8: u32 = 9;
const LOGICAL_FLAG: u32 = 0x200;

fn pad8(out: &mut Vec<u8>) {
    out.resize(out.len().next_multiple_of(8), 0);
}

fn size_u32(n: usize) -> io::Result<u32> {
    u32::try_from(n).map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "a MAT v5 variable is limited to 4 GiB"))
}

/// A data element: tag (type, byte count), the bytes, padding to 8.
fn element(out: &mut Vec<u8>, ty: u32, bytes: &[u8]) -> io::Result<()> {
    out.extend_from_slice(&ty.to_le_bytes());
    out.extend_from_slice(&size_u32(bytes.len())?.to_le_bytes());
    out.extend_from_slice(bytes);
    pad8(out);
    Ok(())
}

fn dims_of(v: &MatValue) -> (usize, usize) {
    match v {
        MatValue::Double { rows, cols, .. } | MatValue::Logical { rows, cols, .. } | MatValue::Cell { rows, cols, .. } => (*rows, *cols),
        MatValue::Char(s) => match s.encode_utf16().count() {
            0 => (0, 0),
            n => (1, n),
        },
        MatValue::Struct(_) => (1, 1),
    }
}

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

/// One `miMATRIX` element named `name` (empty inside cells and structs).
fn matrix(out: &mut Vec<u8>, name: &str, v: &MatValue) -> io::Result<()> {
    out.extend_from_slice(&MI_MATRIX.to_le_bytes());
    let size_at = out.len();
    out.extend_from_slice(&[0; 4]);
    let start = out.len();
    let class = match v {
        MatValue::Double { .. } => MX_DOUBLE,
        MatValue::Logical { .. } => MX_UINT8 | LOGICAL_FLAG,
        MatValue::Char(_) => MX_CHAR,
        MatValue::Cell { .. } => MX_CELL,
        MatValue::Struct(_) => MX_STRUCT,
    };
    let mut flags = Vec::with_capacity(8);
    flags.extend_from_slice(&class.to_le_bytes());
    flags.extend_from_slice(&0u32.to_le_bytes());
    element(out, MI_UINT32, &flags)?;
    let (rows, cols) = dims_of(v);
    let mut dims = Vec::with_capacity(8);
    for d in [rows, cols] {
        let d = i32::try_from(d).map_err(|_| invalid(format!("{name}: dimension {d} is too large")))?;
        dims.extend_from_slice(&d.to_le_bytes());
    }
    element(out, MI_INT32, &dims)?;
    element(out, MI_INT8, name.as_bytes())?;
    match v {
        MatValue::Double { data, .. } => {
            if data.len() != rows * cols {
                return Err(invalid(format!("{name}: {} values for a {rows} × {cols} matrix", data.len())));
            }
            let mut bytes = Vec::with_capacity(8 * data.len());
            for x in data {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
            element(out, MI_DOUBLE, &bytes)?;
        }
        MatValue::Logical { data, .. } => {
            if data.len() != rows * cols {
                return Err(invalid(format!("{name}: {} values for a {rows} × {cols} matrix", data.len())));
            }
            element(out, MI_UINT8, &data.iter().map(|b| u8::from(*b)).collect::<Vec<u8>>())?;
        }
        MatValue::Char(s) => element(out, MI_UTF8, s.as_bytes())?,
        MatValue::Cell { items, .. } => {
            if items.len() != rows * cols {
                return Err(invalid(format!("{name}: {} items for a {rows} × {cols} cell", items.len())));
            }
            for it in items {
                matrix(out, "", it)?;
            }
        }
        MatValue::Struct(fields) => {
            let mut seen = HashSet::new();
            for (f, _) in fields {
                if !is_matlab_name(f) || !seen.insert(f.as_str()) {
                    return Err(invalid(format!("{name}: field `{f}` is not a MATLAB identifier or repeats")));
                }
            }
            // Field name length as a small data element (type and size in one word), then
            // the names, each padded with NULs to that length.
            let len = NAME_MAX + 1;
            out.extend_from_slice(&((4u32 << 16) | MI_INT32).to_le_bytes());
            out.extend_from_slice(&size_u32(len)?.to_le_bytes());
            let mut names = vec![0u8; len * fields.len()];
            for (i, (f, _)) in fields.iter().enumerate() {
                names[i * len..i * len + f.len()].copy_from_slice(f.as_bytes());
            }
            element(out, MI_INT8, &names)?;
            for (_, x) in fields {
                matrix(out, "", x)?;
            }
        }
    }
    let size = size_u32(out.len() - start)?;
    out[size_at..size_at + 4].copy_from_slice(&size.to_le_bytes());
    Ok(())
}

/// A whole MAT-file (level 5, little-endian) holding `vars` in order.
///
/// # Errors
/// `InvalidInput` for a name that is not a MATLAB identifier or repeats, a matrix whose data
/// does not fit its size, or a variable over 4 GiB.
pub fn mat_file(vars: &[(String, MatValue)]) -> io::Result<Vec<u8>> {
    let mut out = Vec::new();
    let text = format!("MATLAB 5.0 MAT-file, written by fjm {}", env!("CARGO_PKG_VERSION"));
    let mut header = [b' '; 116];
    header[..text.len()].copy_from_slice(text.as_bytes());
    out.extend_from_slice(&header);
    out.extend_from_slice(&[0; 8]); // no subsystem data
    out.extend_from_slice(&0x0100u16.to_le_bytes());
    out.extend_from_slice(b"IM");
    let mut seen = HashSet::new();
    for (name, v) in vars {
        if !is_matlab_name(name) || !seen.insert(name.as_str()) {
            return Err(invalid(format!("variable `{name}` is not a MATLAB identifier or repeats")));
        }
        matrix(&mut out, name, v)?;
    }
    Ok(out)
}

/// Writes `vars` to `path` as a MAT-file (atomically: a temporary file, then a rename).
///
/// # Errors
/// As [`mat_file`], and I/O errors with the path.
pub fn write_mat(path: &Path, vars: &[(String, MatValue)]) -> io::Result<()> {
    let bytes = mat_file(vars).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
    atomic_write(path, &bytes)
}

/// The variables of a run's MAT-file (the table in the module docs): the samples `rows` of
/// `rec` and `summary` (as `summary.json` has it).
pub fn results_variables(rec: &Record, rows: &[usize], summary: &Value) -> Vec<(String, MatValue)> {
    let n = rec.n();
    let nr = rows.len();
    // An N × w matrix: the columns `cols` of `value(k, c)` over the rows.
    let block = |cols: &[usize], value: &dyn Fn(usize, usize) -> f64| {
        let mut data = Vec::with_capacity(nr * cols.len());
        for &c in cols {
            data.extend(rows.iter().map(|&k| value(k, c)));
        }
        MatValue::Double { rows: nr, cols: cols.len(), data }
    };
    let range = |a: usize, b: usize| (a..b).collect::<Vec<usize>>();
    let mut taken = HashSet::new();
    let mut vars = Vec::new();
    let mut push = |name: &str, v: MatValue, taken: &mut HashSet<String>| vars.push((matlab_name(name, taken), v));
    push("t", MatValue::column(rows.iter().map(|&k| rec.t[k]).collect()), &mut taken);
    for (i, b) in ["q", "theta_m", "dq", "dtheta_m"].iter().enumerate() {
        push(b, block(&range(i * n, (i + 1) * n), &|k, c| rec.x(k)[c]), &mut taken);
    }
    for (i, b) in ["q_des", "theta_m_des", "dq_des", "dtheta_m_des"].iter().enumerate() {
        push(b, block(&range(i * n, (i + 1) * n), &|k, c| rec.x_des(k)[c]), &mut taken);
    }
    push("u", block(&range(0, n), &|k, c| rec.u(k)[c]), &mut taken);
    push("s", block(&rec.sliding_indices(), &|k, c| rec.diag(k)[c]), &mut taken);
    push("z", block(&range(0, rec.internal_names.len()), &|k, c| rec.z(k)[c]), &mut taken);
    push("joint_names", MatValue::strings(&rec.joint_names), &mut taken);
    push("summary", json_to_mat(summary), &mut taken);
    // every trajectory.csv column after t
    let header = trajectory_header(rec);
    let (nx, nu, nd) = (4 * n, n, rec.diagnostic_names.len());
    for (j, name) in header.iter().enumerate().skip(1) {
        let c = j - 1;
        let col: Vec<f64> = rows
            .iter()
            .map(|&k| match c {
                c if c < nx => rec.x(k)[c],
                c if c < 2 * nx => rec.x_des(k)[c - nx],
                c if c < 2 * nx + nu => rec.u(k)[c - 2 * nx],
                c if c < 2 * nx + nu + nd => rec.diag(k)[c - 2 * nx - nu],
                c => rec.z(k)[c - 2 * nx - nu - nd],
            })
            .collect();
        push(name, MatValue::column(col), &mut taken);
    }
    vars
}

/// Writes the MAT-file of a run to `path`: the samples of `rec` that `trajectory.csv` keeps
/// for `decimate` (every `decimate`-th and the last; 1: all) and `summary`.
///
/// # Errors
/// I/O errors, with the path.
pub fn write_results_mat(path: &Path, rec: &Record, decimate: usize, summary: &Summary) -> io::Result<()> {
    let json = serde_json::to_value(summary).map_err(io::Error::other)?;
    write_mat(path, &results_variables(rec, &written_indices(rec.len(), decimate), &json))
}

/// The rows of `trajectory.csv` (every `decimate`-th sample from k = 0 and the last), kept as
/// the run proceeds, for `results.mat`. Memory: the rows kept (8 bytes per value),
/// reserved up front for the run's length.
#[derive(Clone, Debug)]
pub struct MatRows {
    record: Record,
    decimate: usize,
    last: Record,
}

impl MatRows {
    /// Rows of `layout`'s columns for a run of `samples` samples decimated by `decimate`.
    pub fn new(layout: &Record, decimate: usize, samples: usize) -> Self {
        let decimate = decimate.max(1);
        let rows = samples.div_ceil(decimate) + 1;
        let mut record = layout.clone();
        record.reserve(rows);
        let mut last = layout.clone();
        last.reserve(1);
        Self { record, decimate, last }
    }

    /// The rows, the last sample included.
    pub fn finish(mut self) -> Record {
        if !self.last.is_empty() {
            let r = &mut self.record;
            r.t.append(&mut self.last.t);
            r.x.append(&mut self.last.x);
            r.x_des.append(&mut self.last.x_des);
            r.u.append(&mut self.last.u);
            r.diag.append(&mut self.last.diag);
            r.z.append(&mut self.last.z);
        }
        self.record
    }
}

impl SampleSink for MatRows {
    fn sample(&mut self, s: &Sample<'_>) {
        let l = &mut self.last;
        for v in [&mut l.t, &mut l.x, &mut l.x_des, &mut l.u, &mut l.diag, &mut l.z] {
            v.clear();
        }
        if s.k.is_multiple_of(self.decimate) {
            self.record.sample(s);
        } else {
            self.last.sample(s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_unique_identifiers() {
        let mut taken = HashSet::new();
        assert_eq!(matlab_name("q_shoulder", &mut taken), "q_shoulder");
        assert_eq!(matlab_name("q shoulder", &mut taken), "q_shoulder_1");
        assert_eq!(matlab_name("0abc", &mut taken), "v_0abc");
        assert_eq!(matlab_name("‖s‖", &mut taken), "v__s_");
        let long = "a".repeat(80);
        assert_eq!(matlab_name(&long, &mut taken).len(), NAME_MAX);
        let again = matlab_name(&long, &mut taken);
        assert!(again.ends_with("_1") && again.len() == NAME_MAX, "{again}");
        assert!(taken.iter().all(|n| is_matlab_name(n)));
    }

    #[test]
    fn bad_names_and_sizes_are_errors() {
        assert!(mat_file(&[("1x".into(), MatValue::scalar(1.0))]).is_err());
        assert!(mat_file(&[("a".into(), MatValue::scalar(1.0)), ("a".into(), MatValue::scalar(2.0))]).is_err());
        assert!(mat_file(&[("a".into(), MatValue::Double { rows: 2, cols: 2, data: vec![1.0] })]).is_err());
        assert!(mat_file(&[("a".into(), MatValue::Struct(vec![("b c".into(), MatValue::empty())]))]).is_err());
    }

    #[test]
    fn the_layout_is_level_5() {
        let bytes = mat_file(&[("x".into(), MatValue::Double { rows: 1, cols: 2, data: vec![1.5, -2.0] })]).unwrap();
        assert!(bytes.starts_with(b"MATLAB 5.0 MAT-file"));
        assert_eq!(&bytes[124..128], &[0x00, 0x01, b'I', b'M']);
        // miMATRIX, 72 bytes: flags (16), dims (16), name (16), data (8 + 16)
        assert_eq!(&bytes[128..136], &[14, 0, 0, 0, 72, 0, 0, 0]);
        assert_eq!(bytes.len(), 128 + 8 + 72);
        assert_eq!(&bytes[bytes.len() - 16..bytes.len() - 8], &1.5f64.to_le_bytes());
        assert!(bytes.len().is_multiple_of(8));
    }

    #[test]
    fn json_maps_to_structs_vectors_and_cells() {
        let v: Value = serde_json::from_str(r#"{"a": 1, "b": [1, 2], "c": ["x", 2], "d": null, "e": true, "f b": {}}"#).unwrap();
        let MatValue::Struct(f) = json_to_mat(&v) else { panic!("a struct") };
        let names: Vec<&str> = f.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(names, ["a", "b", "c", "d", "e", "f_b"]);
        assert_eq!(f[1].1, MatValue::column(vec![1.0, 2.0]));
        assert!(matches!(&f[2].1, MatValue::Cell { rows: 2, cols: 1, .. }));
        assert_eq!(f[3].1, MatValue::empty());
        assert!(mat_file(&[("s".into(), json_to_mat(&v))]).is_ok());
    }
}
