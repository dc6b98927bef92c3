//! SIGINT and SIGTERM stop `fjm run` at the next sample: exit 130, the partial results in
//! the output directory with `"status": "interrupted"`, no temporary file or directory left;
//! and an `--out` that is a file is refused before any work.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fjm_testkit::cli::{bin, fjm_in, scratch, stderr};
use fjm_testkit::scenario::write_short_planar2;

/// The short planar2 scenario made long enough (100 s at 2 kHz) to be interrupted.
fn scenario(dir: &Path) -> PathBuf {
    write_short_planar2(
        dir,
        "long.toml",
        &[("duration = 0.2", "duration = 100.0"), ("decimate = 4", "decimate = 20"), ("plots = false", "plots = true")],
        "",
    )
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

/// A sweep of 60 runs of 10 s each (about 0.5 s of work each here): SIGINT after 3 s stops
/// it with exit 130; the rows finished by then are kept (status `ok`, metrics over the whole
/// run), the runs in progress are `interrupted` rows, no run starts afterwards, the summary
/// and the manifest say `interrupted`, `fjm merge` refuses the shard, no temporary file stays.
#[test]
fn sigint_stops_a_sweep_and_keeps_the_finished_rows() {
    let dir = scratch("sweep");
    let sc = scenario(&dir);
    let text =
        std::fs::read_to_string(&sc).unwrap().replace("duration = 100.0", "duration = 10.0").replace("plots = true", "plots = false");
    std::fs::write(&sc, text).unwrap();
    let mus: Vec<String> = (0..60).map(|i| format!("{:.3}", 0.5 + 0.005 * f64::from(i))).collect();
    let param = format!("controller.mu={}", mus.join(","));
    // One run of the swept scenario, timed, so that the signal comes after the first sweep run
    // has finished however loaded the machine is (a fixed 3 s wait failed at load 20).
    let timed = Instant::now();
    let one = Command::new(env!("CARGO_BIN_EXE_fjm"))
        .args(["run", sc.to_str().unwrap(), "--out", "one", "--quiet", "--no-report"])
        .current_dir(&dir)
        .output()
        .expect("run fjm");
    assert!(one.status.success(), "{}", String::from_utf8_lossy(&one.stderr));
    let one_run = timed.elapsed();
    let mut child = Command::new(env!("CARGO_BIN_EXE_fjm"))
        .args(["sweep", sc.to_str().unwrap(), "--param", &param, "--out", "res", "--quiet"])
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn fjm");
    // Two workers share the cores, so the first run ends within about twice one run alone;
    // the 60 runs take about 30 times one run.
    std::thread::sleep(Duration::from_secs(1) + one_run * 3);
    assert!(child.try_wait().unwrap().is_none(), "the sweep ended before the signal: make its runs longer");
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    let signalled = Instant::now();
    let out = child.wait_with_output().unwrap();
    assert!(signalled.elapsed() < Duration::from_secs(20), "the sweep took {:?} to stop", signalled.elapsed());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("interrupted after") && err.contains("of 60 runs"), "{err}");
    let csv = std::fs::read_to_string(dir.join("res/sweep.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (status, samples) = (col("status"), col("samples"));
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let ok: Vec<&Vec<&str>> = rows.iter().filter(|r| r[status] == "ok").collect();
    let stopped: Vec<&Vec<&str>> = rows.iter().filter(|r| r[status] == "interrupted").collect();
    assert_eq!(ok.len() + stopped.len(), rows.len(), "only ok and interrupted rows: {csv}");
    assert!(!ok.is_empty() && rows.len() < 60, "{} rows, {} ok", rows.len(), ok.len());
    assert!(stopped.len() <= 2, "at most one run per worker thread (2 cores) is in progress: {}", stopped.len());
    // A finished row has all 20 001 samples, an interrupted one fewer.
    assert!(ok.iter().all(|r| r[samples] == "20001"), "{csv}");
    assert!(stopped.iter().all(|r| r[samples].parse::<u64>().unwrap() < 20001), "{csv}");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("res/sweep_summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "interrupted");
    assert_eq!(summary["runs"].as_u64().unwrap() as usize, rows.len());
    let manifest: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("res/sweep.manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["interrupted"], true);
    let merged = Command::new(env!("CARGO_BIN_EXE_fjm")).args(["merge", "res", "--out", "merged.csv"]).current_dir(&dir).output().unwrap();
    let merr = String::from_utf8_lossy(&merged.stderr);
    assert_eq!(merged.status.code(), Some(2), "{merr}");
    assert!(merr.contains("interrupted sweep") && merr.lines().count() == 1, "{merr}");
    assert_eq!(temporaries(&dir), Vec::<PathBuf>::new(), "temporary files left");
    std::fs::remove_dir_all(&dir).ok();
}
