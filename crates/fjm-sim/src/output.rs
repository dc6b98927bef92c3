//! Results on disk: `trajectory.csv` (streamed while the run proceeds, [`TrajectoryWriter`])
//! and `summary.json`; single files are written atomically (a temporary file in the same
//! directory, then a rename), a whole run through a [`Staging`] directory, so a reader never
//! sees half a file and a directory never mixes two runs. The numbers' text (shortest
//! round-trip digits, std's layout, without `std::fmt`) is in `output/numbers.rs`.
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

use crate::run::{Record, Sample, SampleSink};

mod numbers;

pub use numbers::{fmt_f64, fmt_f64_std, push_f64};

/// The hidden temporary file `.<name>.<what>-<pid>` beside `path` (same directory, so a rename
/// onto `path` is atomic).
pub(crate) fn temp_sibling(path: &Path, what: &str) -> PathBuf {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|s| s.to_string_lossy().to_string()).unwrap_or_else(|| "out".into());
    dir.join(format!(".{name}.{what}-{}", std::process::id()))
}

/// Writes `bytes` to `path` atomically: `.<name>.tmp-<pid>` beside it (`temp_sibling`), then rename.
///
/// # Errors
/// The I/O error, with the path in the message.
pub fn atomic_write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temp_sibling(path, "tmp");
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

/// The files of a run directory another run may have left: those its `summary.json` lists,
/// `trajectory.csv`, `summary.json` and the plots (`links`, `motors`, `sliding`, `adaptive`,
/// `input`, `errors`, `links_2`, …, each `.png` and `.svg`).
fn is_run_file(name: &str) -> bool {
    if name == "trajectory.csv" || name == "summary.json" {
        return true;
    }
    let Some(stem) = name.strip_suffix(".png").or_else(|| name.strip_suffix(".svg")) else { return false };
    let base = stem.rsplit_once('_').filter(|(_, k)| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit())).map_or(stem, |(b, _)| b);
    matches!(base, "links" | "motors" | "sliding" | "adaptive" | "input" | "errors")
}

/// Is the process `pid` alive? (Linux `/proc`; elsewhere assumed alive.)
fn alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

/// A hidden directory beside a run's output directory (`.<name>.tmp-<pid>`) that the run
/// writes into; [`Staging::commit`] moves the files into place, and dropping it uncommitted
/// (an error, an early return) removes it, so no temporary file outlives the process that
/// made it (short of a SIGKILL; such leftovers of dead processes are removed by the next
/// run into the same directory).
#[derive(Debug)]
pub struct Staging {
    dir: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl Staging {
    /// Creates the staging directory for `target` (which must exist, see [`check_out_dir`]).
    ///
    /// # Errors
    /// I/O errors, with the path.
    pub fn new(target: &Path) -> std::io::Result<Self> {
        let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let name = target.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_else(|| "out".into());
        let prefix = format!(".{name}.tmp-");
        // Leftovers of killed processes.
        if let Ok(entries) = std::fs::read_dir(parent) {
            for e in entries.flatten() {
                let file = e.file_name().to_string_lossy().to_string();
                if let Some(pid) = file.strip_prefix(&prefix).and_then(|p| p.parse::<u32>().ok()) {
                    if pid != std::process::id() && !alive(pid) {
                        let _ = std::fs::remove_dir_all(e.path());
                    }
                }
            }
        }
        let dir = parent.join(format!("{prefix}{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", dir.display())))?;
        Ok(Self { dir, target: target.to_path_buf(), committed: false })
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The final directory.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Moves the staged files into the target: first the previous run's `summary.json`, then
    /// its other files (those it lists and the usual names) are removed, then the new files
    /// are moved in, `summary.json` last. A reader who finds a `summary.json` finds exactly
    /// the files of that run beside it.
    ///
    /// # Errors
    /// I/O errors, with the path (the staging directory is removed all the same).
    pub fn commit(mut self) -> std::io::Result<()> {
        let ctx = |e: std::io::Error, p: &Path| std::io::Error::new(e.kind(), format!("{}: {e}", p.display()));
        let old_summary = self.target.join("summary.json");
        let listed: Vec<String> = std::fs::read_to_string(&old_summary)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| {
                v.get("files").and_then(|f| f.as_array()).map(|a| a.iter().filter_map(|s| s.as_str().map(String::from)).collect())
            })
            .unwrap_or_default();
        match std::fs::remove_file(&old_summary) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(ctx(e, &old_summary)),
            _ => {}
        }
        let plain = |n: &str| !n.is_empty() && !n.contains(['/', '\\']) && n != "." && n != "..";
        let mut stale: Vec<PathBuf> = listed.iter().filter(|n| plain(n)).map(|n| self.target.join(n)).collect();
        if let Ok(entries) = std::fs::read_dir(&self.target) {
            stale.extend(entries.flatten().filter(|e| is_run_file(&e.file_name().to_string_lossy())).map(|e| e.path()));
        }
        for p in stale {
            if p.is_file() {
                std::fs::remove_file(&p).map_err(|e| ctx(e, &p))?;
            }
        }
        let mut staged: Vec<PathBuf> = std::fs::read_dir(&self.dir).map_err(|e| ctx(e, &self.dir))?.flatten().map(|e| e.path()).collect();
        // summary.json last.
        staged.sort_by_key(|p| p.file_name().is_some_and(|n| n == "summary.json"));
        for p in staged {
            let to = self.target.join(p.file_name().unwrap_or_default());
            std::fs::rename(&p, &to).map_err(|e| ctx(e, &to))?;
        }
        self.committed = true;
        std::fs::remove_dir_all(&self.dir).map_err(|e| ctx(e, &self.dir))
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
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

/// `trajectory.csv` written while the run proceeds: the header at creation, then every
/// `decimate`-th sample from k = 0 as it arrives, and the last sample at
/// [`TrajectoryWriter::finish`] (the same rows as [`trajectory_csv`]). Memory: one row.
///
/// An I/O error stops the writing; it is returned by `finish`.
#[derive(Debug)]
pub struct TrajectoryWriter {
    out: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
    decimate: usize,
    last: Vec<f64>,
    last_pending: bool,
    row: Vec<u8>,
    rows: usize,
    error: Option<std::io::Error>,
}

impl TrajectoryWriter {
    /// Creates `path` and writes the header of `layout`'s columns.
    ///
    /// # Errors
    /// I/O errors, with the path.
    pub fn create(path: &Path, layout: &Record, decimate: usize) -> std::io::Result<Self> {
        let ctx = |e: std::io::Error| std::io::Error::new(e.kind(), format!("{}: {e}", path.display()));
        let file = std::fs::File::create(path).map_err(ctx)?;
        let mut out = std::io::BufWriter::with_capacity(1 << 16, file);
        let header = trajectory_header(layout);
        writeln!(out, "{}", header.iter().map(|h| csv_field(h)).collect::<Vec<_>>().join(",")).map_err(ctx)?;
        Ok(Self {
            out,
            path: path.to_path_buf(),
            decimate: decimate.max(1),
            last: Vec::with_capacity(header.len()),
            last_pending: false,
            // 25 bytes per number hold every f64 ("-2.2250738585072014e-308" is 24).
            row: Vec::with_capacity(25 * header.len() + 1),
            rows: 0,
            error: None,
        })
    }

    /// One row from its parts (t, x, x_des, u, diagnostics, internal states), formatted into
    /// `row` and written with one call.
    fn write_row(out: &mut impl std::io::Write, row: &mut Vec<u8>, parts: &[&[f64]]) -> std::io::Result<()> {
        row.clear();
        for (i, &v) in parts.iter().flat_map(|p| p.iter()).enumerate() {
            if i > 0 {
                row.push(b',');
            }
            push_f64(row, v);
        }
        row.push(b'\n');
        out.write_all(row)
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Writes the last sample (if it was not written yet), flushes and syncs; returns the
    /// number of rows.
    ///
    /// # Errors
    /// The first I/O error of the run, with the path.
    pub fn finish(mut self) -> std::io::Result<usize> {
        if self.error.is_none() && self.last_pending {
            match Self::write_row(&mut self.out, &mut self.row, &[&self.last]) {
                Ok(()) => self.rows += 1,
                Err(e) => self.error = Some(e),
            }
        }
        let r = match self.error.take() {
            Some(e) => Err(e),
            None => self.out.flush().and_then(|()| self.out.get_ref().sync_all()),
        };
        r.map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", self.path.display())))?;
        Ok(self.rows)
    }
}

impl SampleSink for TrajectoryWriter {
    fn sample(&mut self, s: &Sample<'_>) {
        if self.error.is_some() {
            return;
        }
        let parts: [&[f64]; 6] = [std::slice::from_ref(&s.t), s.x, s.x_des, s.u, s.diag, s.z];
        if s.k.is_multiple_of(self.decimate) {
            match Self::write_row(&mut self.out, &mut self.row, &parts) {
                Ok(()) => self.rows += 1,
                Err(e) => self.error = Some(e),
            }
            self.last_pending = false;
        } else {
            self.last.clear();
            for p in parts {
                self.last.extend_from_slice(p);
            }
            self.last_pending = true;
        }
    }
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
    fn written_indices_keep_the_last_sample() {
        assert_eq!(written_indices(10, 3), vec![0, 3, 6, 9]);
        assert_eq!(written_indices(11, 3), vec![0, 3, 6, 9, 10]);
        assert_eq!(written_indices(1, 5), vec![0]);
        assert!(written_indices(0, 5).is_empty());
    }

    #[test]
    fn a_commit_replaces_the_previous_run_and_leaves_no_staging_directory() {
        let root = std::env::temp_dir().join(format!("fjm-sim-staging-{}", std::process::id()));
        let target = root.join("run");
        std::fs::create_dir_all(&target).unwrap();
        for f in ["links_2.png", "trajectory.csv", "old.txt", "notes.md"] {
            std::fs::write(target.join(f), "old").unwrap();
        }
        std::fs::write(target.join("summary.json"), r#"{"files": ["old.txt", "trajectory.csv"]}"#).unwrap();
        // A leftover of a dead process.
        let dead = root.join(".run.tmp-4000000000");
        std::fs::create_dir_all(&dead).unwrap();
        let st = Staging::new(&target).unwrap();
        assert!(!dead.exists());
        std::fs::write(st.path().join("trajectory.csv"), "new").unwrap();
        std::fs::write(st.path().join("summary.json"), "{}").unwrap();
        st.commit().unwrap();
        let mut names: Vec<String> =
            std::fs::read_dir(&target).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into()).collect();
        names.sort();
        assert_eq!(names, ["notes.md", "summary.json", "trajectory.csv"], "the user's file stays, the old run's go");
        assert_eq!(std::fs::read_to_string(target.join("trajectory.csv")).unwrap(), "new");
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 1, "no staging directory left");
        // Dropped without a commit: removed, the target untouched.
        let st = Staging::new(&target).unwrap();
        let p = st.path().to_path_buf();
        std::fs::write(p.join("trajectory.csv"), "x").unwrap();
        drop(st);
        assert!(!p.exists());
        assert_eq!(std::fs::read_to_string(target.join("trajectory.csv")).unwrap(), "new");
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn the_streamed_trajectory_has_the_rows_of_the_whole_one() {
        let dir = std::env::temp_dir().join(format!("fjm-sim-stream-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut rec = Record {
            joint_names: vec!["a".into()],
            diagnostic_names: vec!["s_0".into()],
            internal_names: vec![],
            reduction: vec![0.5],
            input_limits: vec![f64::INFINITY],
            ..Default::default()
        };
        for len in [1usize, 2, 9, 10, 11] {
            rec.t.clear();
            for v in [&mut rec.x, &mut rec.x_des, &mut rec.u, &mut rec.diag] {
                v.clear();
            }
            for k in 0..len {
                rec.t.push(k as f64 * 0.1);
                rec.x.extend([k as f64, 1e-7, 2e7, -0.5]);
                rec.x_des.extend([0.0; 4]);
                rec.u.push(f64::NAN);
                rec.diag.push(k as f64 / 3.0);
            }
            let p = dir.join("t.csv");
            let mut w = TrajectoryWriter::create(&p, &rec, 3).unwrap();
            for k in 0..len {
                w.sample(&Sample { k, t: rec.t[k], x: rec.x(k), x_des: rec.x_des(k), u: rec.u(k), diag: rec.diag(k), z: rec.z(k) });
            }
            assert_eq!(w.finish().unwrap(), written_indices(len, 3).len());
            assert_eq!(std::fs::read_to_string(&p).unwrap(), trajectory_csv(&rec, 3), "{len} samples");
        }
        std::fs::remove_dir_all(&dir).unwrap();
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
