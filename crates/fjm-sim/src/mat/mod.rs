//! MATLAB files: a small writer of level-5 MAT-files (uncompressed; `load` in MATLAB and
//! `scipy.io.loadmat` read them) and the results of a run as MAT variables.
//!
//! One writer serves `fjm run --mat` / `fjm compare --mat` ([`MatStream`] takes the rows of
//! `trajectory.csv` while the run proceeds, keeping them in a temporary file, not in memory)
//! and the Python package's `save_mat` ([`write_results_mat`] on a finished record), so both
//! files have the same layout, byte for byte:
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

use crate::output::atomic_write;

mod results;

pub use results::{results_variables, write_results_mat, MatStream};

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

/// The 128-byte header of a level-5, little-endian MAT-file.
fn file_header() -> [u8; 128] {
    let mut h = [b' '; 128];
    let text = format!("MATLAB 5.0 MAT-file, written by fjm {}", env!("CARGO_PKG_VERSION"));
    h[..text.len()].copy_from_slice(text.as_bytes());
    h[116..124].fill(0); // no subsystem data
    h[124..126].copy_from_slice(&0x0100u16.to_le_bytes());
    h[126..128].copy_from_slice(b"IM");
    h
}

/// The bytes of a `rows × cols` double matrix named `name` up to its data: the `miMATRIX`
/// tag with the element's full size, flags, dimensions, name and the data element's tag.
/// Followed by the `8 · rows · cols` bytes of the column-major values, these are exactly the
/// bytes [`mat_file`] writes for a [`MatValue::Double`].
fn double_head(name: &str, rows: usize, cols: usize) -> io::Result<Vec<u8>> {
    let mut h = Vec::with_capacity(64 + name.len());
    h.extend_from_slice(&MI_MATRIX.to_le_bytes());
    h.extend_from_slice(&[0; 4]);
    let mut flags = [0u8; 8];
    flags[..4].copy_from_slice(&MX_DOUBLE.to_le_bytes());
    element(&mut h, MI_UINT32, &flags)?;
    let mut dims = [0u8; 8];
    for (i, d) in [rows, cols].into_iter().enumerate() {
        let d = i32::try_from(d).map_err(|_| invalid(format!("{name}: dimension {d} is too large")))?;
        dims[4 * i..4 * i + 4].copy_from_slice(&d.to_le_bytes());
    }
    element(&mut h, MI_INT32, &dims)?;
    element(&mut h, MI_INT8, name.as_bytes())?;
    let data = rows.checked_mul(cols).and_then(|v| v.checked_mul(8)).ok_or_else(|| invalid(format!("{name}: too large")))?;
    h.extend_from_slice(&MI_DOUBLE.to_le_bytes());
    h.extend_from_slice(&size_u32(data)?.to_le_bytes());
    let total = size_u32(h.len() - 8 + data)?;
    h[4..8].copy_from_slice(&total.to_le_bytes());
    Ok(h)
}

/// A whole MAT-file (level 5, little-endian) holding `vars` in order.
///
/// # Errors
/// `InvalidInput` for a name that is not a MATLAB identifier or repeats, a matrix whose data
/// does not fit its size, or a variable over 4 GiB.
pub fn mat_file(vars: &[(String, MatValue)]) -> io::Result<Vec<u8>> {
    let mut out = file_header().to_vec();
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
    fn the_double_head_and_its_data_are_what_mat_file_writes() {
        for (name, rows, cols) in [("x", 1usize, 2usize), ("abcd", 3, 1), ("abcdefghi", 0, 4), ("q_des", 5, 7)] {
            let data: Vec<f64> = (0..rows * cols).map(|i| i as f64 * 0.25 - 1.0).collect();
            let whole = mat_file(&[(name.into(), MatValue::Double { rows, cols, data: data.clone() })]).unwrap();
            let mut streamed = file_header().to_vec();
            streamed.extend(double_head(name, rows, cols).unwrap());
            streamed.extend(data.iter().flat_map(|v| v.to_le_bytes()));
            assert_eq!(streamed, whole, "{name} {rows}x{cols}");
        }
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
