//! `fjm run`, `compare`, `sweep` and `merge` as a user runs them: outputs, exit codes, one-line
//! errors naming the key, sharded sweeps, diverging runs, the embedded default.

use std::path::{Path, PathBuf};

use fjm_testkit::cli::{assert_bad_input, fjm_in, scratch, stderr, stdout};
use fjm_testkit::scenario::write_short_planar2;
use serde_json::Value;

/// fjm-testkit's short planar2 scenario (0.2 s at 2 kHz, absolute robot paths), edited by
/// `replace` and `extra`, written to `dir/name`.
fn scenario(dir: &Path, name: &str, replace: &[(&str, &str)], extra: &str) -> PathBuf {
    write_short_planar2(dir, name, replace, extra)
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    (head, lines.map(|l| l.split(',').map(String::from).collect()).collect())
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

#[test]
fn run_writes_trajectory_summary_and_a_table() {
    let dir = scratch("run");
    let sc = scenario(&dir, "s.toml", &[], "");
    let o = fjm_in(&dir, &["run", sc.to_str().unwrap(), "--out", "res"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("link error") && stdout(&o).contains("short — rafsmc"), "{}", stdout(&o));
    let (head, rows) = csv(&dir.join("res/trajectory.csv"));
    assert_eq!(head[0], "t");
    assert_eq!(
        head[1..9],
        ["q_shoulder", "q_elbow", "thm_shoulder", "thm_elbow", "qd_shoulder", "qd_elbow", "thmd_shoulder", "thmd_elbow"]
    );
    assert_eq!(head[9], "q_shoulder_des");
    assert_eq!(head[17..19], ["u_shoulder", "u_elbow"]);
    assert!(head.contains(&"s_0".to_string()) && head.contains(&"beta_hat".to_string()));
    // 401 control samples (0 … 0.2 s at 2 kHz), every 4th: 0, 4, …, 400.
    assert_eq!(rows.len(), 101);
    assert!(rows.iter().all(|r| r.len() == head.len() && r.iter().all(|v| v.parse::<f64>().unwrap().is_finite())));
    assert_eq!(rows[100][0].parse::<f64>().unwrap(), 0.2);
    let s = json(&dir.join("res/summary.json"));
    assert_eq!(s["status"], "ok");
    assert_eq!(s["error"], Value::Null);
    assert_eq!(s["controller"], "rafsmc");
    assert_eq!(s["scenario"]["name"], "short");
    for group in ["link_error", "motor_error", "motor_error_link_side", "deflection_error"] {
        for k in ["rms", "max", "rms_after_transient", "max_after_transient"] {
            assert!(s["metrics"][group][k].as_f64().is_some_and(f64::is_finite), "{group}.{k}");
        }
    }
    for k in ["input_rms", "input_peak", "chattering_index", "saturation_fraction"] {
        assert!(s["metrics"][k].as_f64().is_some_and(f64::is_finite), "{k}");
    }
    assert!(s["metrics"]["estimates"]["alpha_hat"]["final"].as_f64().is_some());
    std::fs::remove_dir_all(&dir).ok();
}

/// The first variable of a MAT-file fjm wrote (`t`, N × 1 doubles): (rows, cols, values).
fn first_mat_variable(path: &Path) -> (i32, i32, Vec<f64>) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(b.starts_with(b"MATLAB 5.0 MAT-file") && &b[126..128] == b"IM", "a level-5 header");
    let word = |at: usize| u32::from_le_bytes(b[at..at + 4].try_into().unwrap());
    assert_eq!(word(128), 14, "miMATRIX");
    // flags (16 bytes) at 136, dims tag at 152, rows and cols at 160, name `t` at 168 (16 bytes)
    let (rows, cols) = (word(160) as i32, word(164) as i32);
    assert_eq!(&b[168..177], &[1, 0, 0, 0, 1, 0, 0, 0, b't']);
    assert_eq!(word(184), 9, "miDOUBLE");
    let n = word(188) as usize / 8;
    let values = (0..n).map(|i| f64::from_le_bytes(b[192 + 8 * i..200 + 8 * i].try_into().unwrap())).collect();
    (rows, cols, values)
}

#[test]
fn mat_writes_results_mat_with_the_rows_of_trajectory_csv_even_when_the_run_diverges() {
    let dir = scratch("mat");
    let sc = scenario(&dir, "s.toml", &[], "");
    let o = fjm_in(&dir, &["run", sc.to_str().unwrap(), "--out", "res", "--quiet", "--no-plots", "--no-report", "--mat"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (_, rows) = csv(&dir.join("res/trajectory.csv"));
    let (r, c, t) = first_mat_variable(&dir.join("res/results.mat"));
    assert_eq!((r as usize, c), (rows.len(), 1));
    let csv_t: Vec<f64> = rows.iter().map(|row| row[0].parse().unwrap()).collect();
    assert_eq!(t, csv_t);
    assert_eq!(json(&dir.join("res/summary.json"))["files"], serde_json::json!(["trajectory.csv", "results.mat", "summary.json"]));
    // without --mat there is none
    let o = fjm_in(&dir, &["run", sc.to_str().unwrap(), "--out", "plain", "--quiet", "--no-plots", "--no-report"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!dir.join("plain/results.mat").exists());
    // a diverging run writes the rows up to its failure
    let sc =
        scenario(&dir, "d.toml", &[], "[disturbances]\nlink_uncertainty = [{ kind = \"state_norm\", c = -1e9 }, { kind = \"zero\" }]\n");
    let o = fjm_in(&dir, &["run", sc.to_str().unwrap(), "--out", "div", "--quiet", "--no-plots", "--no-report", "--mat"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let (_, rows) = csv(&dir.join("div/trajectory.csv"));
    let (r, _, t) = first_mat_variable(&dir.join("div/results.mat"));
    assert!(r > 0 && r as usize == rows.len() && t.last() == rows.last().map(|row| row[0].parse::<f64>().unwrap()).as_ref());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unknown_key_exits_2_with_key_and_line() {
    let dir = scratch("unknown");
    let sc = scenario(&dir, "s.toml", &[("plant_step = 5e-4", "plant_step = 5e-4\ncontrol_rat = 1")], "");
    assert_bad_input(&fjm_in(&dir, &["run", sc.to_str().unwrap()]), &["timing.control_rat", "line 16, column 1", "s.toml"]);
}

#[test]
fn wrong_type_exits_2_with_key() {
    let dir = scratch("type");
    let sc = scenario(&dir, "s.toml", &[("decimate = 4", "decimate = 2.5")], "");
    assert_bad_input(&fjm_in(&dir, &["run", sc.to_str().unwrap()]), &["output.decimate", "line 17", "wrong type"]);
}

#[test]
fn invalid_value_exits_2_with_key() {
    let dir = scratch("value");
    let sc = scenario(&dir, "s.toml", &[("plant_step = 5e-4", "plant_step = 3e-4")], "");
    assert_bad_input(&fjm_in(&dir, &["run", sc.to_str().unwrap()]), &["timing.plant_step", "line 15", "divide"]);
    let sc = scenario(&dir, "t.toml", &[("duration = 0.2", "duration = 0")], "");
    assert_bad_input(&fjm_in(&dir, &["run", sc.to_str().unwrap()]), &["timing.duration", "must be > 0"]);
}

#[test]
fn missing_robot_file_exits_2_naming_it() {
    let dir = scratch("robot");
    let sc = scenario(&dir, "s.toml", &[("planar2.urdf\"", "no_such_robot.urdf\"")], "");
    assert_bad_input(&fjm_in(&dir, &["run", sc.to_str().unwrap()]), &["robot.urdf", "no_such_robot.urdf", "line 3"]);
}

#[test]
fn bad_controller_gains_exit_2_naming_the_gain() {
    let dir = scratch("gains");
    let sc = scenario(&dir, "s.toml", &[("kind = \"rafsmc\"", "kind = \"rafsmc\"\nmu = -0.8")], "");
    assert_bad_input(&fjm_in(&dir, &["run", sc.to_str().unwrap()]), &["controller.mu", "line 12", "-0.8"]);
    let sc = scenario(&dir, "t.toml", &[("kind = \"rafsmc\"", "kind = \"rafsmc\"\nswitching = { kind = \"tanh\", epsilon = 0.0 }")], "");
    assert_bad_input(&fjm_in(&dir, &["run", sc.to_str().unwrap()]), &["controller.switching.epsilon"]);
}

#[test]
fn missing_scenario_file_exits_2() {
    let dir = scratch("nofile");
    assert_bad_input(&fjm_in(&dir, &["run", "nope.toml"]), &["nope.toml"]);
}

#[test]
fn a_diverging_run_keeps_its_results_and_exits_1() {
    let dir = scratch("diverge");
    // Δf = −1e9 ‖x‖: positive feedback that overflows within a few steps.
    let sc =
        scenario(&dir, "s.toml", &[], "[disturbances]\nlink_uncertainty = [{ kind = \"state_norm\", c = -1e9 }, { kind = \"zero\" }]\n");
    let o = fjm_in(&dir, &["run", sc.to_str().unwrap(), "--out", "res"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("diverged") && stderr(&o).lines().count() == 1, "{}", stderr(&o));
    let s = json(&dir.join("res/summary.json"));
    assert_eq!(s["status"], "diverged");
    assert_eq!(s["error"]["kind"], "state");
    let t_fail = s["error"]["t"].as_f64().unwrap();
    assert!(t_fail > 0.0 && t_fail < 0.2);
    let (_, rows) = csv(&dir.join("res/trajectory.csv"));
    assert!(!rows.is_empty(), "the samples before the failure are written");
    assert!(rows.last().unwrap()[0].parse::<f64>().unwrap() < t_fail);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sweep_shards_and_merge_give_the_rows_of_one_sweep() {
    let dir = scratch("sweep");
    let sc = scenario(&dir, "s.toml", &[("duration = 0.2", "duration = 0.05")], "");
    let sc = sc.to_str().unwrap();
    let params = ["--param", "plant.perturbation.stiffness_scale=0.8,1.0,1.2", "--param", "controller.mu=0.5,0.8"];
    let run = |extra: &[&str]| {
        let mut args = vec!["sweep", sc];
        args.extend(params);
        args.extend(extra);
        let o = fjm_in(&dir, &args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    };
    run(&["--out", "whole", "--quiet"]);
    run(&["--out", "shards", "--shard", "0/2", "--quiet"]);
    run(&["--out", "shards", "--shard", "1/2", "--quiet"]);
    let (_, r0) = csv(&dir.join("shards/sweep.shard-0-of-2.csv"));
    let (_, r1) = csv(&dir.join("shards/sweep.shard-1-of-2.csv"));
    assert_eq!((r0.len(), r1.len()), (3, 3));
    let o = fjm_in(&dir, &["merge", "shards", "--out", "merged/sweep.csv"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let whole = std::fs::read_to_string(dir.join("whole/sweep.csv")).unwrap();
    let merged = std::fs::read_to_string(dir.join("merged/sweep.csv")).unwrap();
    assert_eq!(whole, merged);
    let (head, rows) = csv(&dir.join("whole/sweep.csv"));
    assert_eq!(head[..4], ["index", "plant.perturbation.stiffness_scale", "controller.mu", "status"]);
    assert_eq!(rows.len(), 6);
    assert!(rows.iter().all(|r| r[3] == "ok"));
    assert_eq!(json(&dir.join("whole/sweep_summary.json")), json(&dir.join("merged/sweep_summary.json")));
    // Merging the same shard twice is an error.
    let o = fjm_in(&dir, &["merge", "shards/sweep.shard-0-of-2.csv", "shards/sweep.shard-0-of-2.csv", "--out", "dup.csv"]);
    assert_bad_input(&o, &["shard 0 of 2 is given twice"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn monte_carlo_shards_and_merge_give_the_rows_of_one_sweep() {
    let dir = scratch("mc");
    let sc = scenario(&dir, "s.toml", &[("duration = 0.2", "duration = 0.02")], "");
    let sc = sc.to_str().unwrap();
    let base = ["sweep", sc, "--param", "plant.perturbation.link_mass_scale=0.8..1.2", "--samples", "5", "--seed", "11", "--quiet"];
    let run = |extra: &[&str]| {
        let mut args = base.to_vec();
        args.extend(extra);
        let o = fjm_in(&dir, &args);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    };
    run(&["--out", "whole"]);
    run(&["--out", "a", "--shard", "0/3"]);
    run(&["--out", "b", "--shard", "1/3"]);
    run(&["--out", "b", "--shard", "2/3"]);
    let o = fjm_in(&dir, &["merge", "a", "b", "--out", "merged.csv"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(dir.join("whole/sweep.csv")).unwrap(), std::fs::read_to_string(dir.join("merged.csv")).unwrap());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_sweep_with_a_bad_path_or_value_exits_2() {
    let dir = scratch("sweepbad");
    let sc = scenario(&dir, "s.toml", &[], "");
    let sc = sc.to_str().unwrap();
    assert_bad_input(&fjm_in(&dir, &["sweep", sc, "--param", "controller.gama=0.5"]), &["controller.gama"]);
    assert_bad_input(&fjm_in(&dir, &["sweep", sc, "--param", "controller.gamma=0.5,1.5"]), &["controller.gamma"]);
    assert_bad_input(&fjm_in(&dir, &["sweep", sc, "--param", "controller.mu=0.5..1"]), &["--samples"]);
    assert_bad_input(&fjm_in(&dir, &["sweep", sc, "--param", "controller.mu=0.5", "--shard", "2/2"]), &["--shard"]);
}

#[test]
fn compare_runs_each_controller_and_writes_one_table() {
    let dir = scratch("compare");
    let sc = scenario(&dir, "s.toml", &[("plots = false", "plots = true")], "");
    let o = fjm_in(&dir, &["compare", sc.to_str().unwrap(), "--controllers", "rafsmc,pd", "--out", "cmp"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("rafsmc") && out.contains("pd"), "{out}");
    let (head, rows) = csv(&dir.join("cmp/compare.csv"));
    assert_eq!(head[0], "controller");
    assert_eq!(rows.iter().map(|r| r[0].as_str()).collect::<Vec<_>>(), ["rafsmc", "pd"]);
    for f in ["cmp/rafsmc/summary.json", "cmp/pd/trajectory.csv", "cmp/compare.json", "cmp/compare_errors.png", "cmp/compare_input.svg"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    assert_bad_input(&fjm_in(&dir, &["compare", sc.to_str().unwrap(), "--controllers", "rafsmc,lqr"]), &["lqr"]);
    std::fs::remove_dir_all(&dir).ok();
}

/// `fjm` alone runs the embedded default (docs/math.md §5 case 1, 10 s at 10 kHz) into
/// out/planar2_tracking/ and reaches the benchmark's target accuracy (docs/math.md §5).
#[test]
fn no_subcommand_runs_the_embedded_default() {
    let dir = scratch("default");
    let o = fjm_in(&dir, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = json(&dir.join("out/planar2_tracking/summary.json"));
    assert_eq!(s["status"], "ok");
    assert_eq!(s["metrics"]["samples"], 100_001);
    let rms = s["metrics"]["link_error"]["rms_after_transient"].as_f64().unwrap();
    assert!(rms <= 1e-5, "link RMS over [2, 10] s = {rms:e} (docs/math.md §5 case 1: ≤ 1e-5)");
    assert!(dir.join("out/planar2_tracking/errors.png").is_file());
    std::fs::remove_dir_all(&dir).ok();
}

/// Link RMS (whole run) of controller `name` in `compare.json`, and its gains source.
fn compare_row(dir: &Path, name: &str) -> (f64, String) {
    let j = json(&dir.join("compare.json"));
    let run = j["runs"].as_array().unwrap().iter().find(|r| r["controller"] == name).unwrap_or_else(|| panic!("no {name}: {j}"));
    (run["metrics"]["link_error"]["rms"].as_f64().unwrap(), run["gains"].as_str().unwrap().to_string())
}

#[test]
fn compare_uses_the_scenarios_controller_and_its_controllers_tables() {
    let dir = scratch("compare-gains");
    let args = |sc: &Path, out: &str| -> Vec<String> {
        ["compare", sc.to_str().unwrap(), "--controllers", "pd,bl_smc,rafsmc", "--out", out, "--quiet"].map(String::from).to_vec()
    };
    let run = |sc: &Path, out: &str| {
        let a = args(sc, out);
        let o = fjm_in(&dir, &a.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        dir.join(out)
    };
    // Defaults for all but the scenario's own rafsmc.
    let plain = scenario(&dir, "plain.toml", &[], "");
    let d0 = run(&plain, "plain");
    let (pd0, g) = compare_row(&d0, "pd");
    assert_eq!(g, "defaults");
    assert_eq!(compare_row(&d0, "rafsmc").1, "scenario");
    // The scenario's [controller] is a pd with a slower loop: compare's pd uses it.
    let slow = scenario(&dir, "slow.toml", &[("kind = \"rafsmc\"", "kind = \"pd\"\nbandwidth_factor = 0.1")], "");
    let d1 = run(&slow, "slow");
    let (pd1, g) = compare_row(&d1, "pd");
    assert_eq!(g, "scenario");
    assert!((pd1 - pd0).abs() > 1e-3 * pd0, "pd with bandwidth_factor 0.1: {pd1:e}, defaults: {pd0:e}");
    let s = json(&d1.join("pd/summary.json"));
    assert_eq!(s["scenario"]["controller"]["bandwidth_factor"], 0.1);
    assert_eq!(compare_row(&d1, "rafsmc").1, "defaults");
    // [controllers.pd] gives the same gains to compare's pd in a rafsmc scenario.
    let table = scenario(&dir, "table.toml", &[], "[controllers.pd]\nbandwidth_factor = 0.1\n");
    let d2 = run(&table, "table");
    let (pd2, g) = compare_row(&d2, "pd");
    assert_eq!(g, "[controllers.pd]");
    assert_eq!(pd2, pd1);
    assert_eq!(compare_row(&d2, "bl_smc").1, "defaults");
    assert_eq!(json(&d2.join("pd/summary.json"))["scenario"]["controller"]["bandwidth_factor"], 0.1);
    let (head, rows) = csv(&d2.join("compare.csv"));
    assert_eq!(head.last().unwrap(), "gains");
    assert_eq!(rows[0].last().unwrap(), "[controllers.pd]");
    // fjm run ignores the tables: the rafsmc run is the same as without them.
    let o = fjm_in(&dir, &["run", table.to_str().unwrap(), "--out", "run-table", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(json(&dir.join("run-table/summary.json"))["controller"], "rafsmc");
    assert_eq!(json(&dir.join("run-table/summary.json"))["metrics"], json(&d0.join("rafsmc/summary.json"))["metrics"]);
    // The printed table says where the gains came from.
    let o = fjm_in(&dir, &["compare", table.to_str().unwrap(), "--controllers", "rafsmc,pd", "--out", "printed"]);
    let out = stdout(&o);
    assert!(out.contains("gains") && out.contains("[controllers.pd]") && out.contains("scenario"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn compare_refuses_a_controller_named_twice_and_bad_controllers_tables() {
    let dir = scratch("compare-bad");
    let sc = scenario(&dir, "s.toml", &[], "");
    assert_bad_input(&fjm_in(&dir, &["compare", sc.to_str().unwrap(), "--controllers", "pd,rafsmc,pd"]), &["`pd`", "twice"]);
    assert!(!dir.join("out").exists(), "nothing runs");
    let bad = scenario(&dir, "bad.toml", &[], "[controllers.pd]\nbandwidth_factr = 0.1\n");
    for cmd in ["compare", "run"] {
        assert_bad_input(&fjm_in(&dir, &[cmd, bad.to_str().unwrap()]), &["controllers.pd.bandwidth_factr", "line 21", "bad.toml"]);
    }
    let other = scenario(&dir, "kind.toml", &[], "[controllers.pd]\nkind = \"bl_smc\"\n");
    assert_bad_input(&fjm_in(&dir, &["compare", other.to_str().unwrap()]), &["controllers.pd.kind", "implied by the table name"]);
    let unknown = scenario(&dir, "unknown.toml", &[], "[controllers.lqr]\nq = 1.0\n");
    assert_bad_input(&fjm_in(&dir, &["compare", unknown.to_str().unwrap()]), &["controllers.lqr"]);
    let own = scenario(&dir, "own.toml", &[], "[controllers.rafsmc]\nmu = 1.0\n");
    assert_bad_input(&fjm_in(&dir, &["compare", own.to_str().unwrap()]), &["controllers.rafsmc", "[controller]"]);
    std::fs::remove_dir_all(&dir).ok();
}
