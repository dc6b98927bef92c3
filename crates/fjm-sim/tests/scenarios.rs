//! Scenario files: every shipped scenario builds; one test per bad input (the key named, with
//! its line); a short end-to-end run writes what it should; sharded sweeps equal one sweep.

mod common;

use common::{repo, scratch};
use fjm_sim::output::written_indices;
use fjm_sim::sweep::{header, run_points, to_csv};
use fjm_sim::{execute, ExecuteOptions, LoadedScenario, ScenarioError, Shard, Status, SweepMode, SweepParam, SweepPlan};

/// fjm-testkit's short planar2 scenario, decimated by 7; `replace` applied, `extra` appended.
fn text(replace: &[(&str, &str)], extra: &str) -> String {
    let mut all = vec![("decimate = 4", "decimate = 7")];
    all.extend_from_slice(replace);
    fjm_testkit::scenario::short_planar2(&all, extra)
}

fn load(replace: &[(&str, &str)], extra: &str) -> Result<LoadedScenario, ScenarioError> {
    LoadedScenario::from_toml_str(&text(replace, extra), "short.toml", repo())
}

/// Load and build; the error, whichever stage it comes from.
fn error(replace: &[(&str, &str)], extra: &str) -> ScenarioError {
    match load(replace, extra) {
        Err(e) => e,
        Ok(l) => match l.build() {
            Err(e) => e,
            Ok(_) => panic!("scenario was accepted"),
        },
    }
}

fn assert_key(e: &ScenarioError, key: &str, line: Option<usize>) {
    assert_eq!(e.key(), key, "{e}");
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "one line: {msg}");
    assert!(msg.contains(key), "{msg}");
    if let Some(line) = line {
        assert_eq!(e.location().map(|l| l.line), Some(line), "{msg}");
        assert!(msg.contains(&format!("line {line}, column")), "{msg}");
    }
}

#[test]
fn every_shipped_scenario_builds() {
    let mut files = Vec::new();
    for dir in ["scenarios", "scenarios/paper"] {
        let Ok(rd) = std::fs::read_dir(repo().join(dir)) else { continue };
        files.extend(rd.flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "toml")));
    }
    assert!(files.iter().any(|p| p.ends_with("scenarios/planar2_tracking.toml")));
    for f in files {
        let l = LoadedScenario::from_path(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        l.build().unwrap_or_else(|e| panic!("{}: {e}", f.display()));
    }
}

#[test]
fn unknown_key_names_key_and_line() {
    let e = error(&[("plant_step = 5e-4", "plant_step = 5e-4\nplant_stepp = 1")], "");
    assert!(matches!(e, ScenarioError::UnknownKey { .. }));
    assert_key(&e, "timing.plant_stepp", Some(16));
}

#[test]
fn unknown_top_level_table() {
    let e = error(&[], "[plnat]\nx = 1\n");
    assert!(matches!(e, ScenarioError::UnknownKey { .. }));
    assert_key(&e, "plnat", Some(20));
}

#[test]
fn unknown_controller_key() {
    let e = error(&[("kind = \"rafsmc\"", "kind = \"rafsmc\"\nkappa = 3.0")], "");
    assert_key(&e, "controller.kappa", Some(12));
}

#[test]
fn wrong_type_names_key_and_line() {
    let e = error(&[("duration = 0.2", "duration = \"short\"")], "");
    assert!(matches!(e, ScenarioError::WrongType { .. }));
    assert_key(&e, "timing.duration", Some(13));
}

#[test]
fn wrong_type_inside_the_controller() {
    let e = error(&[("kind = \"rafsmc\"", "kind = \"rafsmc\"\nmu = \"fast\"")], "");
    assert!(matches!(e, ScenarioError::WrongType { .. }));
    assert_key(&e, "controller.mu", Some(12));
}

#[test]
fn unknown_controller_kind() {
    let e = error(&[("kind = \"rafsmc\"", "kind = \"lqr\"")], "");
    assert_key(&e, "controller.kind", Some(11));
}

#[test]
fn negative_duration() {
    let e = error(&[("duration = 0.2", "duration = -1.0")], "");
    assert!(matches!(e, ScenarioError::Invalid { .. }));
    assert_key(&e, "timing.duration", Some(13));
}

#[test]
fn zero_control_rate() {
    assert_key(&error(&[("control_rate = 2000.0", "control_rate = 0.0")], ""), "timing.control_rate", Some(14));
}

#[test]
fn plant_step_longer_than_the_period() {
    assert_key(&error(&[("plant_step = 5e-4", "plant_step = 1e-3")], ""), "timing.plant_step", Some(15));
}

#[test]
fn plant_step_that_does_not_divide_the_period() {
    assert_key(&error(&[("plant_step = 5e-4", "plant_step = 3e-4")], ""), "timing.plant_step", Some(15));
}

#[test]
fn zero_decimation() {
    assert_key(&error(&[("decimate = 7", "decimate = 0")], ""), "output.decimate", Some(17));
}

#[test]
fn missing_robot_file() {
    let e = error(&[("planar2.urdf\"", "nope.urdf\"")], "");
    assert_key(&e, "robot.urdf", Some(3));
    assert!(e.to_string().contains("nope.urdf"), "{e}");
}

#[test]
fn missing_drive_file() {
    assert_key(&error(&[("planar2.drives.toml\"", "nope.drives.toml\"")], ""), "robot.drives", Some(4));
}

#[test]
fn bad_controller_gain() {
    let e = error(&[("kind = \"rafsmc\"", "kind = \"rafsmc\"\ngamma = 1.5")], "");
    assert_key(&e, "controller.gamma", Some(12));
    assert!(e.to_string().contains("1.5"));
}

#[test]
fn bad_nested_controller_gain() {
    let e = error(&[("kind = \"rafsmc\"", "kind = \"rafsmc\"\nadaptation = { k1 = -1.0 }")], "");
    assert_key(&e, "controller.adaptation.k1", Some(12));
}

#[test]
fn offset_of_the_wrong_length() {
    assert_key(&error(&[("offset = [0.05, 0.05]", "offset = [0.05, 0.05, 0.05]")], ""), "initial.offset", Some(9));
}

#[test]
fn x0_and_offset_together() {
    assert_key(&error(&[("offset = [0.05, 0.05]", "offset = [0.05, 0.05]\nx0 = [0, 0, 0, 0, 0, 0, 0, 0]")], ""), "initial.x0", Some(10));
}

#[test]
fn disturbance_with_too_many_joints() {
    let e = error(
        &[],
        "[disturbances]\nmotor_disturbance = [{ kind = \"constant\", value = 1.0 }, { kind = \"zero\" }, { kind = \"zero\" }]\n",
    );
    assert_key(&e, "disturbances.motor_disturbance", Some(21));
}

#[test]
fn disturbance_term_with_an_unknown_key() {
    let e = error(&[], "[disturbances]\nlink_uncertainty = [{ kind = \"sine\", amplitude = 1.0, omegaa = 2.0 }, { kind = \"zero\" }]\n");
    assert!(matches!(e, ScenarioError::UnknownKey { .. }), "{e}");
    assert!(e.key().starts_with("disturbances.link_uncertainty") && e.key().ends_with("omegaa"), "{e}");
    assert_eq!(e.location().map(|l| l.line), Some(21));
}

#[test]
fn step_window_backwards() {
    let e = error(&[], "[disturbances]\nactuator_fault = [{ kind = \"step\", value = 1.0, t0 = 2.0, t1 = 1.0 }, { kind = \"zero\" }]\n");
    assert_key(&e, "disturbances.actuator_fault[0]", Some(21));
}

#[test]
fn non_positive_perturbation() {
    assert_key(&error(&[], "[plant.perturbation]\nstiffness_scale = -1.2\n"), "plant.perturbation.stiffness_scale", Some(21));
}

#[test]
fn perturbation_of_the_wrong_length() {
    assert_key(&error(&[], "[plant.perturbation]\nlink_mass_scale = [0.8, 0.9, 1.0]\n"), "plant.perturbation.link_mass_scale", Some(21));
}

#[test]
fn input_limit_of_the_wrong_length() {
    assert_key(&error(&[], "[plant]\ninput_limit = [1.0]\n"), "plant.input_limit", Some(21));
}

#[test]
fn reference_for_the_wrong_number_of_joints() {
    let e = error(
        &[(
            "{ kind = \"sine\", amplitude = 0.4, omega = 1.3, phase = 0.5 }",
            "{ kind = \"sine\", amplitude = 0.4, omega = 1.3 }, { kind = \"constant\", value = 0.0 }",
        )],
        "",
    );
    assert_key(&e, "reference.trajectory", Some(7));
}

#[test]
fn missing_timing_table() {
    let e = error(&[("[timing]\nduration = 0.2\ncontrol_rate = 2000.0\nplant_step = 5e-4\n", "")], "");
    assert!(matches!(e, ScenarioError::MissingKey { .. }));
    assert_key(&e, "timing", None);
}

#[test]
fn a_toml_syntax_error_has_a_line() {
    let e = error(&[("duration = 0.2", "duration = = 0.2")], "");
    assert!(matches!(e, ScenarioError::Syntax { .. }));
    assert_eq!(e.location().map(|l| l.line), Some(13));
}

#[test]
fn a_short_run_writes_csv_summary_and_plots() {
    let dir = scratch("short-run");
    let l = load(&[("plots = false", "plots = true")], "").unwrap();
    let rep = execute(&l, &ExecuteOptions { out_dir: dir.clone(), plots: None, force: false, ..Default::default() }).unwrap();
    assert_eq!(rep.summary.status, Status::Ok);
    assert_eq!(rep.summary.metrics.samples, 401, "0.2 s at 2 kHz: samples 0 … 400");
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(head[..3], ["t", "q_shoulder", "q_elbow"]);
    assert!(head.contains(&"thmd_elbow_des") && head.contains(&"u_elbow") && head.contains(&"s_1") && head.contains(&"alpha_hat"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), written_indices(401, 7).len());
    assert!(rows.iter().all(|r| r.split(',').count() == head.len()));
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "ok");
    assert_eq!(json["scenario"]["timing"]["control_rate"], 2000.0);
    for k in ["rms", "max", "rms_after_transient"] {
        assert!(json["metrics"]["link_error"][k].as_f64().unwrap().is_finite());
    }
    for f in ["links", "motors", "sliding", "adaptive", "input", "errors"] {
        for ext in ["png", "svg"] {
            assert!(dir.join(format!("{f}.{ext}")).metadata().unwrap().len() > 1000, "{f}.{ext}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_diverging_run_writes_its_partial_results() {
    let dir = scratch("diverge");
    let l = load(&[], "[disturbances]\nlink_uncertainty = [{ kind = \"state_norm\", c = -1e9 }, { kind = \"zero\" }]\n").unwrap();
    let rep = execute(&l, &ExecuteOptions { out_dir: dir.clone(), plots: Some(false), force: false, ..Default::default() }).unwrap();
    assert_eq!(rep.summary.status, Status::Diverged);
    assert!(rep.summary.metrics.samples > 0 && rep.summary.metrics.samples < 401);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "diverged");
    assert_eq!(json["error"]["kind"], "state");
    assert!(json["error"]["t"].as_f64().unwrap() > 0.0);
    let rows = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap().lines().count() - 1;
    assert_eq!(rows, written_indices(rep.summary.metrics.samples, 7).len());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn shards_of_a_sweep_are_the_sweep() {
    let base = load(&[("duration = 0.2", "duration = 0.05")], "").unwrap();
    let plan = SweepPlan {
        params: vec![
            SweepParam::parse("plant.perturbation.stiffness_scale=0.9,1.1").unwrap(),
            SweepParam::parse("controller.mu=0.5,0.8,1.0").unwrap(),
        ],
        mode: SweepMode::Grid,
    };
    let points = plan.points().unwrap();
    let all = run_points(&base, &plan.params, &points, true, false).unwrap();
    let mut parts = Vec::new();
    for i in 0..2 {
        let s = Shard { index: i, count: 2 };
        let pts: Vec<_> = points.iter().filter(|p| s.contains(p.index)).cloned().collect();
        parts.extend(run_points(&base, &plan.params, &pts, true, false).unwrap());
    }
    parts.sort_by_key(|r| r.index);
    let h = header(&plan.params);
    assert_eq!(to_csv(&h, &all), to_csv(&h, &parts));
    assert_eq!(all.len(), 6);
    assert!(all.iter().all(|r| r.fields[3] == "ok"), "{all:?}");
}

#[test]
fn a_sweep_value_that_breaks_the_scenario_is_named_before_anything_runs() {
    let base = load(&[], "").unwrap();
    let plan = SweepPlan { params: vec![SweepParam::parse("controller.gamma=0.5,1.5").unwrap()], mode: SweepMode::Grid };
    let key = |e: fjm_sim::SweepError| match e {
        fjm_sim::SweepError::Scenario(e) => e.key().to_string(),
        other => panic!("not a scenario error: {other}"),
    };
    let e = run_points(&base, &plan.params, &plan.points().unwrap(), true, false).unwrap_err();
    assert_eq!(key(e), "controller.gamma");
    let plan = SweepPlan { params: vec![SweepParam::parse("controller.bogus=1").unwrap()], mode: SweepMode::Grid };
    let e = run_points(&base, &plan.params, &plan.points().unwrap(), true, false).unwrap_err();
    assert_eq!(key(e), "controller.bogus");
}
