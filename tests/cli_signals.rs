//! SIGINT and SIGTERM stop `fjm run` at the next sample: exit 130, the partial results in
//! the output directory with `"status": "interrupted"`, no temporary file or directory left;
//! and an `--out` that is a file is refused before any work.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fjm_testkit::cli::{bin, fjm_in, scratch, stderr};

/// A planar2 scenario long enough (100 s at 2 kHz) to be interrupted.
fn scenario(dir: &Path) -> PathBuf {
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/planar2");
    let s = format!(
        r#"name = "long"
[robot]
urdf = "{u}"
drives = "{d}"
[reference]
kind = "consistent"
trajectory = {{ kind = "signals", joints = [{{ kind = "sine", amplitude = 0.5, omega = 1.0 }}, {{ kind = "sine", amplitude = 0.4, omega = 1.3 }}] }}
[controller]
kind = "rafsmc"
[timing]
duration = 100.0
control_rate = 2000.0
plant_step = 5e-4
[output]
decimate = 20
plots = true
"#,
        u = robots.join("planar2.urdf").display(),
        d = robots.join("planar2.drives.toml").display()
    );
    let p = dir.join("long.toml");
    std::fs::write(&p, s).unwrap();
    p
}

/// Every path under `dir` whose name says it is temporary.
fn temporaries(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if name.contains(".tmp") || name.contains("probe") {
            out.push(e.path());
        }
        if e.path().is_dir() {
            out.extend(temporaries(&e.path()));
        }
    }
    out
}

fn interrupt(signal: &str) {
    let dir = scratch(&format!("signals-{signal}"));
    let sc = scenario(&dir);
    // Spawned (not fjm_in) so that the signal can be sent while it runs.
    let mut child = Command::new(bin())
        .args(["run", sc.to_str().unwrap(), "--out", "res"])
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn fjm");
    // Wait until the run streams its trajectory into the staging directory.
    let start = Instant::now();
    let streaming = loop {
        let staged = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with(".res.tmp-"))
            .any(|e| e.path().join("trajectory.csv").metadata().is_ok_and(|m| m.len() > 70_000));
        if staged {
            break true;
        }
        if start.elapsed() > Duration::from_secs(120) || child.try_wait().unwrap().is_some() {
            break false;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(streaming, "the run did not start streaming");
    assert!(!dir.join("res/summary.json").exists(), "nothing is in place before the run ends");
    let kill = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("res/summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "interrupted");
    let samples = s["metrics"]["samples"].as_u64().unwrap();
    assert!(samples > 1000 && samples < 200_001, "{samples}");
    let rows = std::fs::read_to_string(dir.join("res/trajectory.csv")).unwrap().lines().count() - 1;
    assert_eq!(rows as u64, (samples - 1) / 20 + 1 + u64::from(!(samples - 1).is_multiple_of(20)), "rows of the samples computed");
    assert!(dir.join("res/errors.png").is_file(), "plots of the partial run");
    assert_eq!(temporaries(&dir), Vec::<PathBuf>::new(), "temporary files left");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sigint_keeps_the_partial_results_and_exits_130() {
    interrupt("-INT");
}

#[test]
fn sigterm_keeps_the_partial_results_and_exits_130() {
    interrupt("-TERM");
}

#[test]
fn an_out_that_is_a_file_is_refused_before_any_work() {
    let dir = scratch("signals-outfile");
    let sc = scenario(&dir);
    std::fs::write(dir.join("res"), "x").unwrap();
    let start = Instant::now();
    let out = fjm_in(&dir, &["run", sc.to_str().unwrap(), "--out", "res"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--out") && err.contains("is a file"), "{err}");
    assert!(start.elapsed() < Duration::from_secs(20), "refused before the 100 s run");
    assert_eq!(std::fs::read_to_string(dir.join("res")).unwrap(), "x");
    std::fs::remove_dir_all(&dir).ok();
}
