//! Results on disk: `trajectory.csv` and `summary.json`, each written atomically (a temporary
//! file in the same directory, then a rename), so a reader never sees half a file.
//!
//! `trajectory.csv` has one header row and one row per written sample (every `decimate`-th
//! control sample from t = 0, plus the last sample):
//!
//! ```text
//! t, q_<j>…, thm_<j>…, qd_<j>…, thmd_<j>…,            x (4n), motor angles in motor rad
//!    q_<j>_des…, thm_<j>_des…, qd_<j>_des…, thmd_<j>_des…,   x_des (4n)
//!    u_<j>…,                                          applied input (n)
//!    <diagnostics>…, <internal states>…
//! ```

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::run::Record;

/// Writes `bytes` to `path` atomically: `path.tmp-<pid>` in the same directory, then rename.
///
/// # Errors
/// The I/O error, with the path in the message.
pub fn atomic_write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|s| s.to_string_lossy().to_string()).unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let ctx = |e: std::io::Error, p: &Path| std::io::Error::new(e.kind(), format!("{}: {e}", p.display()));
    {
        let mut f = std::fs::File::create(&tmp).map_err(|e| ctx(e, &tmp))?;
        f.write_all(bytes).map_err(|e| ctx(e, &tmp))?;
        f.sync_all().ok();
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        ctx(e, path)
    })
}

/// Checks, before any work, that `dir` can hold results: created if missing, not a file,
/// writable (a probe file is created and removed).
///
/// # Errors
/// One line naming the directory: `out/x: is a file`, `out/x: not writable (Permission
/// denied …)`.
pub fn check_out_dir(dir: &Path) -> std::io::Result<()> {
    let err = |kind: std::io::ErrorKind, what: String| std::io::Error::new(kind, format!("{}: {what}", dir.display()));
    if dir.exists() && !dir.is_dir() {
        return Err(err(std::io::ErrorKind::AlreadyExists, "is a file, not a directory".into()));
    }
    std::fs::create_dir_all(dir).map_err(|e| err(e.kind(), format!("cannot create it ({e})")))?;
    let probe = dir.join(format!(".fjm-write-probe-{}", std::process::id()));
    std::fs::File::create(&probe).map_err(|e| err(e.kind(), format!("not writable ({e})")))?;
    std::fs::remove_file(&probe).map_err(|e| err(e.kind(), format!("cannot remove a file in it ({e})")))?;
    Ok(())
}

/// A number for CSV: the shortest text that reads back to the same `f64`, in scientific
/// notation outside [1e-4, 1e6).
pub fn fmt_f64(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Quotes a CSV field when it needs it.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The column names of `trajectory.csv`.
pub fn trajectory_header(rec: &Record) -> Vec<String> {
    let mut h = vec!["t".to_string()];
    let states = rec.state_names();
    h.extend(states.iter().cloned());
    h.extend(states.iter().map(|s| format!("{s}_des")));
    h.extend(rec.joint_names.iter().map(|j| format!("u_{j}")));
    h.extend(rec.diagnostic_names.iter().cloned());
    h.extend(rec.internal_names.iter().cloned());
    h
}

/// The sample indices written for a decimation factor: every `decimate`-th from 0, plus the
/// last.
pub fn written_indices(len: usize, decimate: usize) -> Vec<usize> {
    let d = decimate.max(1);
    let mut v: Vec<usize> = (0..len).step_by(d).collect();
    if len > 0 && v.last() != Some(&(len - 1)) {
        v.push(len - 1);
    }
    v
}

/// `trajectory.csv` as text.
pub fn trajectory_csv(rec: &Record, decimate: usize) -> String {
    let header = trajectory_header(rec);
    let idx = written_indices(rec.len(), decimate);
    let mut s = String::with_capacity((idx.len() + 1) * header.len() * 12);
    s.push_str(&header.iter().map(|h| csv_field(h)).collect::<Vec<_>>().join(","));
    s.push('\n');
    for k in idx {
        let _ = write!(s, "{}", fmt_f64(rec.t[k]));
        for v in rec.x(k).iter().chain(rec.x_des(k)).chain(rec.u(k)).chain(rec.diag(k)).chain(rec.z(k)) {
            s.push(',');
            s.push_str(&fmt_f64(*v));
        }
        s.push('\n');
    }
    s
}

/// Writes `trajectory.csv` into `dir`; returns its path.
///
/// # Errors
/// I/O errors.
pub fn write_trajectory(dir: &Path, rec: &Record, decimate: usize) -> std::io::Result<PathBuf> {
    let path = dir.join("trajectory.csv");
    atomic_write(&path, trajectory_csv(rec, decimate).as_bytes())?;
    Ok(path)
}

/// Writes any serializable value as pretty JSON (non-finite numbers become `null`).
///
/// # Errors
/// I/O errors.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    let mut text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    text.push('\n');
    atomic_write(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for v in [0.0, 1.0, -0.1, 1e-20, 123456789.0, 3.0e-5, f64::MIN_POSITIVE, 0.1 + 0.2] {
            assert_eq!(fmt_f64(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(fmt_f64(1e-20), "1e-20");
        assert_eq!(fmt_f64(f64::NAN), "NaN");
    }

    #[test]
    fn written_indices_keep_the_last_sample() {
        assert_eq!(written_indices(10, 3), vec![0, 3, 6, 9]);
        assert_eq!(written_indices(11, 3), vec![0, 3, 6, 9, 10]);
        assert_eq!(written_indices(1, 5), vec![0]);
        assert!(written_indices(0, 5).is_empty());
    }

    #[test]
    fn atomic_write_replaces() {
        let dir = std::env::temp_dir().join(format!("fjm-sim-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        atomic_write(&p, b"one").unwrap();
        atomic_write(&p, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "two");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "no temporary file left");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
