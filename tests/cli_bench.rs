//! `fjm bench`: runs on the planar 2-link robot with few states and batches, prints JSON with
//! the algorithm timings (finite, positive ns), `nv` and `joint_names`; writes the states
//! file the peer benchmarks read. No timing thresholds.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn bench_prints_json_timings_for_planar2() {
    let dump = std::env::temp_dir().join(format!("fjm_cli_bench_states_{}.txt", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_fjm"))
        .arg("bench")
        .arg(root().join("robots/planar2/planar2.urdf"))
        .args(["--json", "--states", "8", "--batches", "3", "--dump-states"])
        .arg(&dump)
        .output()
        .expect("fjm runs");
    assert!(out.status.success(), "fjm bench failed: {}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["nv"], 2);
    let names = v["joint_names"].as_array().expect("joint_names is an array");
    assert_eq!(names.len(), 2);
    assert!(names.iter().all(|n| n.is_string()));
    for key in ["rnea", "crba", "aba", "coriolis_matrix", "gravity"] {
        let ns = v[key].as_f64().unwrap_or_else(|| panic!("`{key}` missing or not a number in {v}"));
        assert!(ns.is_finite() && ns > 0.0, "`{key}` = {ns}");
    }

    let text = std::fs::read_to_string(&dump).expect("states file written");
    let _ = std::fs::remove_file(&dump);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("fjm-states 2 8"));
    assert!(lines.next().unwrap().starts_with("joints "));
    let states: Vec<&str> = text.lines().filter(|l| l.starts_with("state ")).collect();
    assert_eq!(states.len(), 8);
    assert!(states.iter().all(|l| l
        .split_whitespace()
        .skip(1)
        .map(|x| x.parse::<f64>())
        .collect::<Result<Vec<_>, _>>()
        .is_ok_and(|v| v.len() == 6)));
    for key in ["rnea ", "aba ", "gravity ", "crba "] {
        assert!(text.lines().any(|l| l.starts_with(key)), "no `{key}` line");
    }
}

#[test]
fn bench_rejects_a_missing_file() {
    let out = Command::new(env!("CARGO_BIN_EXE_fjm")).args(["bench", "no/such/robot.urdf", "--json"]).output().expect("fjm runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("robot.urdf"));
}

#[test]
fn bench_of_a_scenario_times_its_parts_and_its_loop_step() {
    let out = Command::new(env!("CARGO_BIN_EXE_fjm"))
        .arg("bench")
        .arg(root().join("scenarios/planar2_disturbed.toml"))
        .args(["--json", "--states", "6", "--chunk", "3", "--rounds", "2"])
        .output()
        .expect("fjm runs");
    assert!(out.status.success(), "fjm bench failed: {}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["rounds"], 4, "2 passes over 2 chunks: {v}");
    for key in ["aba", "reference", "controller", "plant_step", "loop_step"] {
        let ns = v[key].as_f64().unwrap_or_else(|| panic!("`{key}` missing or not a number in {v}"));
        assert!(ns.is_finite() && ns > 0.0, "`{key}` = {ns}");
        assert!(v["ratio_to_aba"][key].as_f64().is_some_and(|r| r > 0.0), "ratio of `{key}`: {v}");
        assert!(v["spread"][key].as_f64().is_some_and(|s| s >= 0.0), "spread of `{key}`: {v}");
    }
    assert!(v["loop_over_parts"].as_f64().is_some_and(|r| r.is_finite() && r > 0.0), "{v}");
    assert!(v["disturbed"].is_boolean());
}

#[test]
fn bench_of_a_bad_scenario_is_bad_input() {
    let dir = std::env::temp_dir().join(format!("fjm_cli_bench_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, "name = \"x\"\n[robot]\nurdf = \"missing.urdf\"\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_fjm")).arg("bench").arg(&path).output().expect("fjm runs");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(String::from_utf8_lossy(&out.stderr).trim().lines().count(), 1);
}

#[test]
fn a_closed_stdout_ends_the_output_quietly_not_with_a_panic() {
    // `fjm bench … | head`: the reader goes away; every later write fails with EPIPE (Rust
    // ignores SIGPIPE), which `println!` would turn into a panic.
    use std::process::Stdio;
    let urdf = root().join("robots/planar2/planar2.urdf");
    for args in [vec!["check", urdf.to_str().unwrap()], vec!["bench", urdf.to_str().unwrap(), "--states", "20", "--rounds", "3"]] {
        let mut child =
            Command::new(env!("CARGO_BIN_EXE_fjm")).args(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("fjm runs");
        drop(child.stdout.take()); // close the read end before fjm writes
        let out = child.wait_with_output().expect("fjm ends");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked") && !err.contains("cannot write"), "fjm {args:?}: {err}");
        assert!(out.status.success(), "fjm {args:?}: {:?}, {err}", out.status);
    }
}
