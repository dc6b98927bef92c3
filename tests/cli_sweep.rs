//! `fjm sweep` and `fjm merge` refusals: every shard has a manifest, and a merge refuses
//! missing, repeated, header-only, foreign and out-of-range shards with one line each; a
//! repeated `--param` and an `--out` that is a file are refused before anything runs.

use std::path::{Path, PathBuf};

use fjm_testkit::cli::{assert_bad_input as assert_refused, fjm_in, scratch};
use fjm_testkit::scenario::write_short_planar2;

/// The short planar2 scenario of `duration` s at 2 kHz, written to `dir/name`.
fn scenario(dir: &Path, name: &str, duration: &str) -> PathBuf {
    let duration = format!("duration = {duration}");
    write_short_planar2(dir, name, &[("duration = 0.2", &duration), ("transient = 0.1", "transient = 0.01")], "")
}

fn sweep(dir: &Path, sc: &Path, out: &str, shard: &str) {
    let o =
        fjm_in(dir, &["sweep", sc.to_str().unwrap(), "--param", "controller.mu=0.5,0.8,1.0", "--shard", shard, "--out", out, "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

fn copy(dir: &Path, from: &str, to: &str) {
    std::fs::create_dir_all(dir.join(to)).unwrap();
    for e in std::fs::read_dir(dir.join(from)).unwrap().flatten() {
        std::fs::copy(e.path(), dir.join(to).join(e.file_name())).unwrap();
    }
}

#[test]
fn merge_refuses_missing_duplicate_header_only_foreign_and_out_of_range_shards() {
    let dir = scratch("refusals");
    let sc = scenario(&dir, "s.toml", "0.02");
    let other = scenario(&dir, "other.toml", "0.03");
    sweep(&dir, &sc, "a", "0/2");
    sweep(&dir, &sc, "b", "1/2");
    let m = serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(dir.join("b/sweep.shard-1-of-2.manifest.json")).unwrap())
        .unwrap();
    assert_eq!((m["shard"]["index"].as_u64(), m["shard"]["count"].as_u64(), m["runs"].as_u64()), (Some(1), Some(2), Some(3)));
    assert!(m["scenario_hash"].as_str().unwrap().starts_with("fnv1a64:"));
    assert_eq!(m["params"][0]["path"], "controller.mu");
    let ok = fjm_in(&dir, &["merge", "a", "b", "--out", "m/sweep.csv", "--quiet"]);
    assert_eq!(ok.status.code(), Some(0), "{}", String::from_utf8_lossy(&ok.stderr));
    assert!(dir.join("m/sweep.manifest.json").is_file());

    assert_refused(&fjm_in(&dir, &["merge", "a", "--out", "x.csv"]), &["shard 1 of 2 missing"]);
    assert_refused(&fjm_in(&dir, &["merge", "a", "a/sweep.shard-0-of-2.csv", "b", "--out", "x.csv"]), &["shard 0 of 2 is given twice"]);

    // Header only.
    copy(&dir, "b", "h");
    let csv = dir.join("h/sweep.shard-1-of-2.csv");
    let head = std::fs::read_to_string(&csv).unwrap().lines().next().unwrap().to_string();
    std::fs::write(&csv, format!("{head}\n")).unwrap();
    assert_refused(&fjm_in(&dir, &["merge", "a", "h", "--out", "x.csv"]), &["h/sweep.shard-1-of-2.csv", "header only"]);

    // A row outside its shard.
    copy(&dir, "b", "r");
    let csv = dir.join("r/sweep.shard-1-of-2.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::write(&csv, text.replacen("\n1,", "\n7,", 1)).unwrap();
    assert_refused(&fjm_in(&dir, &["merge", "a", "r", "--out", "x.csv"]), &["run 7 is not in shard 1 of 2"]);

    // Another scenario.
    sweep(&dir, &other, "o", "1/2");
    assert_refused(&fjm_in(&dir, &["merge", "a", "o", "--out", "x.csv"]), &["from another sweep", "scenario"]);

    // Another grid.
    let o =
        fjm_in(&dir, &["sweep", sc.to_str().unwrap(), "--param", "controller.mu=0.5,0.9,1.0", "--shard", "1/2", "--out", "g", "--quiet"]);
    assert_eq!(o.status.code(), Some(0));
    assert_refused(&fjm_in(&dir, &["merge", "a", "g", "--out", "x.csv"]), &["from another sweep", "parameter grid"]);

    // No manifest.
    copy(&dir, "b", "n");
    std::fs::remove_file(dir.join("n/sweep.shard-1-of-2.manifest.json")).unwrap();
    assert_refused(&fjm_in(&dir, &["merge", "a", "n", "--out", "x.csv"]), &["no manifest"]);
    assert!(!dir.join("x.csv").exists(), "nothing written by a refused merge");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_repeated_param_and_an_out_that_is_a_file_are_refused_before_any_run() {
    let dir = scratch("early");
    let sc = scenario(&dir, "s.toml", "1000.0");
    let sc = sc.to_str().unwrap();
    let o = fjm_in(&dir, &["sweep", sc, "--param", "controller.mu=0.5", "--param", "controller.mu=0.8"]);
    assert_refused(&o, &["--param controller.mu", "twice"]);
    std::fs::write(dir.join("file"), "x").unwrap();
    let start = std::time::Instant::now();
    let o = fjm_in(&dir, &["sweep", sc, "--param", "controller.mu=0.5", "--out", "file", "--force"]);
    assert_refused(&o, &["--out", "file", "is a file"]);
    assert!(start.elapsed().as_secs() < 30, "refused before the 1000 s run");
    std::fs::remove_dir_all(&dir).ok();
}

/// A run that panics inside a sweep (made to, in debug builds, by `FJM_TEST_PANIC_IN_RUN`) is
/// a `failed` row with the panic's message: the process does not abort, prints no panic, the
/// other runs complete with their metrics, the sweep exits 1 with one line, and the shards of
/// such a sweep still merge.
#[test]
fn a_panicking_run_is_a_failed_row_and_the_sweep_completes() {
    let dir = scratch("sweep-panic");
    let sc = scenario(&dir, "s.toml", "0.2");
    for (shard, out) in [("0/1", "whole"), ("0/2", "a"), ("1/2", "b")] {
        let o = std::process::Command::new(fjm_testkit::cli::bin())
            .args(["sweep", sc.to_str().unwrap(), "--param", "controller.mu=0.5,0.6,0.7,0.8", "--shard", shard, "--out", out, "--quiet"])
            .current_dir(&dir)
            .env("FJM_TEST_PANIC_IN_RUN", "2")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let has_run_2 = shard != "1/2";
        assert_eq!(o.status.code(), Some(if has_run_2 { 1 } else { 0 }), "{shard}: {err}");
        assert!(!err.contains("panicked") && !err.contains("backtrace"), "{err}");
        if has_run_2 {
            assert_eq!(err.lines().count(), 1, "{err}");
            assert!(err.contains("1 runs could not be built or failed"), "{err}");
        }
    }
    let csv = std::fs::read_to_string(dir.join("whole/sweep.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    for r in &rows {
        if r[0] == "2" {
            assert_eq!(r[2], "failed", "{csv}");
            assert!(r[3].contains("internal error") && r[3].contains("panics on purpose"), "{csv}");
        } else {
            assert_eq!(r[2], "ok", "{csv}");
            assert!(r[4].parse::<f64>().is_ok_and(f64::is_finite), "metrics of the other runs: {csv}");
        }
    }
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("whole/sweep_summary.json")).unwrap()).unwrap();
    assert_eq!((summary["ok"].as_u64(), summary["failed"].as_u64()), (Some(3), Some(1)));
    // The shards merge into the same table.
    let o = fjm_in(&dir, &["merge", "a", "b", "--out", "merged.csv", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let strip = |t: &str| t.lines().map(|l| l.split(',').take(4).collect::<Vec<_>>().join(",")).collect::<Vec<_>>();
    assert_eq!(strip(&std::fs::read_to_string(dir.join("merged.csv")).unwrap()), strip(&csv));
    std::fs::remove_dir_all(&dir).ok();
}
