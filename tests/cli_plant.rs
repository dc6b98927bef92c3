//! `fjm plant` and `fjm analyze`: JSON contracts, values against the library, bad input exits 2.

use fjm_testkit::cli::{assert_bad_input, fjm};
use fjm_testkit::fixtures::repo_arg as repo;
use serde_json::Value;

#[test]
fn plant_json_matches_the_library() {
    let (urdf, drives) = (repo("robots/planar2/planar2.urdf"), repo("robots/planar2/planar2.drives.toml"));
    let x = [0.3, -0.2, 31.0, -18.0, 0.5, -0.1, 40.0, -12.0];
    let u = [0.02, -0.01];
    let xs: Vec<String> = x.iter().map(|v| v.to_string()).collect();
    let us: Vec<String> = u.iter().map(|v| v.to_string()).collect();
    let out = fjm(&["plant", &urdf, "--drives", &drives, "--x", &xs.join(","), "--u", &us.join(","), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["joint_names"], serde_json::json!(["shoulder", "elbow"]));
    let xdot: Vec<f64> = v["xdot"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let robot = fjm::urdf::load_urdf(std::path::Path::new(&urdf)).unwrap();
    let d = fjm::plant::load_drive_file(&drives, robot.model.joint_names(), &[]).unwrap();
    let model = fjm::plant::FjmModel::new(robot.model, d).unwrap();
    let mut ws = fjm::plant::PlantWorkspace::new(&model);
    let mut want = vec![0.0; 8];
    model.derivatives(&mut ws, 0.0, &x, &u, &fjm::plant::DisturbanceInputs::NONE, &mut want);
    for k in 0..8 {
        assert!((xdot[k] - want[k]).abs() <= 1e-12 * (1.0 + want[k].abs()), "xdot[{k}] {} vs {}", xdot[k], want[k]);
    }
    // q̇ and θ̇m rows copy the velocities.
    assert_eq!(&xdot[..4], &x[4..]);
}

#[test]
fn plant_bad_input_exits_2() {
    let (urdf, drives) = (repo("robots/planar2/planar2.urdf"), repo("robots/planar2/planar2.drives.toml"));
    let e = assert_bad_input(&fjm(&["plant", &urdf, "--drives", &drives, "--x", "0,0,0", "--u", "0,0", "--json"]), &[]);
    assert!(e.contains("--x") && e.contains("8"), "{e}");
    let e = assert_bad_input(&fjm(&["plant", &urdf, "--drives", &drives, "--x", "0,0,0,0,0,0,0,0", "--u", "0", "--json"]), &[]);
    assert!(e.contains("--u"), "{e}");
    let e = assert_bad_input(&fjm(&["plant", &urdf, "--drives", &drives, "--x", "0,0,,0,0,0,0,0", "--u", "0,0"]), &[]);
    assert!(e.contains("empty"), "{e}");
    let dir = std::env::temp_dir().join(format!("fjm_cli_plant_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.drives.toml");
    std::fs::write(&bad, "[defaults]\nrotor_inertia = 2e-5\ngear_ratio = -3.0\nstiffness = 2000.0\nmotor_damping = 0.0\n").unwrap();
    let e = assert_bad_input(&fjm(&["plant", &urdf, "--drives", bad.to_str().unwrap(), "--x", "0,0,0,0,0,0,0,0", "--u", "0,0"]), &[]);
    assert!(e.contains("gear_ratio") && e.contains("-3"), "{e}");
    let e = assert_bad_input(&fjm(&["check", &urdf, "--drives", bad.to_str().unwrap()]), &[]);
    assert!(e.contains("gear_ratio"), "{e}");
}

#[test]
fn analyze_reports_modes_and_a_step() {
    let out = fjm(&[
        "analyze",
        &repo("robots/planar2/planar2.urdf"),
        "--drives",
        &repo("robots/planar2/planar2.drives.toml"),
        "--q",
        "0.3,-0.2",
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert!(!modes.is_empty());
    // Two lightly damped spring modes, one per joint.
    let springs = modes.iter().filter(|m| m["oscillatory"].as_bool().unwrap()).count();
    assert_eq!(springs, 2, "{modes:?}");
    let h = v["recommended_rk4_step"].as_f64().unwrap();
    let max = v["max_abs_eigenvalue"].as_f64().unwrap();
    assert!(h > 0.0 && h * max < 2.9, "step {h} for |λ|max {max}");
    // The equilibrium input holds the arm: U* = r g(q) for torque drives.
    let u: Vec<f64> = v["u_equilibrium"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!(u.iter().all(|x| x.is_finite()) && u[0].abs() > 0.0);
}

#[test]
fn analyze_surface_reports_a_stable_design() {
    let out =
        fjm(&["analyze", &repo("robots/panda/panda.urdf"), "--drives", &repo("robots/panda/panda.drives.toml"), "--surface", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &v["surface"];
    assert_eq!(s["c4"].as_array().unwrap().len(), 7);
    assert_eq!(s["zero_dynamics"].as_array().unwrap().len(), 21, "3 zero-dynamics poles per joint");
    assert!(s["zero_dynamics"].as_array().unwrap().iter().all(|l| l["re"].as_f64().unwrap() < 0.0));
    assert_eq!(s["closed_loop_stable"], Value::Bool(true));
    let bad = fjm(&[
        "analyze",
        &repo("robots/panda/panda.urdf"),
        "--drives",
        &repo("robots/panda/panda.drives.toml"),
        "--surface",
        "--kappa",
        "-1",
    ]);
    let e = assert_bad_input(&bad, &[]);
    assert!(e.contains("kappa"), "{e}");
}

#[test]
fn bench_with_drives_times_the_plant_and_every_controller() {
    let out = fjm(&[
        "bench",
        &repo("robots/planar2/planar2.urdf"),
        "--drives",
        &repo("robots/planar2/planar2.drives.toml"),
        "--states",
        "20",
        "--batches",
        "3",
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["rnea", "aba", "plant_derivatives", "rk4_step", "rafsmc_step", "bl_smc_step", "pd_step", "composite_step"] {
        let ns = v[key].as_f64().unwrap_or_else(|| panic!("missing {key}: {v}"));
        assert!(ns.is_finite() && ns > 0.0, "{key} = {ns}");
    }
}
