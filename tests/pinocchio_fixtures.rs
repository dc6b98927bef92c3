//! fjm against Pinocchio 4.1 (an independent implementation): D, C, C q̇, g, C q̇ + g, RNEA,
//! ABA and kinetic energy at seeded random states, for every shipped robot and several
//! vendor URDFs of example-robot-data (committed under tests/fixtures/example-robot-data). Fixtures: tests/fixtures/pinocchio/*.json, made by
//! scripts/pinocchio_fixtures.py. Tolerance: 1e-9 relative to the size of each quantity.

use std::path::{Path, PathBuf};

use fjm::dynamics::{aba, bias, coriolis_matrix, crba, gravity, kinetic_energy, rnea, Workspace};
use fjm_testkit::fixtures::{example_robot_data_file, repo, repo_file};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

fn vec(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn mat(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(vec).collect();
    DMatrix::from_fn(rows.len(), rows.len(), |i, j| rows[i][j])
}

fn close(name: &str, what: &str, got: &[f64], want: &[f64]) {
    let g = DVector::from_column_slice(got);
    let w = DVector::from_column_slice(want);
    let err = (&g - &w).norm();
    assert!(
        err <= 1e-9 * (1.0 + w.norm()),
        "{name}: {what} differs from Pinocchio by {err:e} (|ref| = {:e})\n fjm {g}\n pin {w}",
        w.norm()
    );
}

fn check_fixture(path: &Path) -> usize {
    let fx: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let name = fx["robot"].as_str().unwrap().to_string();
    let urdf = fx["urdf"].as_str().unwrap();
    // Vendor files from the committed example-robot-data subset (tests/fixtures/example-robot-data).
    let urdf_path = match urdf.strip_prefix("example-robot-data/robots/") {
        Some(rest) => example_robot_data_file(rest),
        None => repo_file(urdf),
    };
    // Fixtures made with `mimic=True` (Pinocchio's JointModelMimic) compare the reduced
    // dynamics; the others were made with Pinocchio's default (mimic joints independent).
    let mimic = if fx["mimic"].as_bool() == Some(true) { fjm::urdf::MimicMode::Follow } else { fjm::urdf::MimicMode::Independent };
    let options = fjm::urdf::LoadOptions { mimic, ..Default::default() };
    let robot = fjm::urdf::load_urdf_with(&urdf_path, options).unwrap_or_else(|e| panic!("{name}: {e}"));
    let model = &robot.model;
    let names: Vec<String> = fx["joint_names"].as_array().unwrap().iter().map(|v| v.as_str().unwrap().to_string()).collect();
    let n = names.len();
    assert_eq!(model.nv(), n, "{name}: nv");
    // Pinocchio's joint order → ours.
    let perm: Vec<usize> = names.iter().map(|j| model.joint_index(j).unwrap_or_else(|| panic!("{name}: joint {j} missing"))).collect();
    let to_ours = |v: &[f64]| {
        let mut o = vec![0.0; n];
        for (k, &p) in perm.iter().enumerate() {
            o[p] = v[k];
        }
        o
    };
    let to_pin = |v: &[f64]| perm.iter().map(|&p| v[p]).collect::<Vec<f64>>();
    let mut ws = Workspace::new(model);
    let mut count = 0;
    for st in fx["states"].as_array().unwrap() {
        let (q, v, a, tau) = (to_ours(&vec(&st["q"])), to_ours(&vec(&st["v"])), to_ours(&vec(&st["a"])), to_ours(&vec(&st["tau"])));
        let mut d = DMatrix::zeros(n, n);
        crba(model, &mut ws, &q, &mut d);
        let dp = mat(&st["mass_matrix"]);
        let d_pin = DMatrix::from_fn(n, n, |i, j| d[(perm[i], perm[j])]);
        assert!((&d_pin - &dp).norm() <= 1e-9 * (1.0 + dp.norm()), "{name}: mass matrix differs by {:e}", (&d_pin - &dp).norm());
        let mut c = DMatrix::zeros(n, n);
        coriolis_matrix(model, &mut ws, &q, &v, &mut c);
        // The mimic fixtures carry no C (Pinocchio's is not consistent with its RNEA there), only C q̇.
        if let Some(cm) = st.get("coriolis_matrix") {
            let cp = mat(cm);
            let c_pin = DMatrix::from_fn(n, n, |i, j| c[(perm[i], perm[j])]);
            assert!((&c_pin - &cp).norm() <= 1e-9 * (1.0 + cp.norm()), "{name}: Coriolis matrix differs by {:e}", (&c_pin - &cp).norm());
        }
        let cv = &c * DVector::from_column_slice(&v);
        close(&name, "C q̇", &to_pin(cv.as_slice()), &vec(&st["coriolis_times_v"]));
        let mut out = vec![0.0; n];
        gravity(model, &mut ws, &q, &mut out);
        close(&name, "g", &to_pin(&out), &vec(&st["gravity"]));
        bias(model, &mut ws, &q, &v, &mut out);
        close(&name, "C q̇ + g", &to_pin(&out), &vec(&st["nonlinear_effects"]));
        rnea(model, &mut ws, &q, &v, &a, &mut out);
        close(&name, "rnea", &to_pin(&out), &vec(&st["rnea"]));
        aba(model, &mut ws, &q, &v, &tau, &mut out);
        close(&name, "aba", &to_pin(&out), &vec(&st["aba"]));
        let ke = kinetic_energy(model, &mut ws, &q, &v);
        let kp = st["kinetic_energy"].as_f64().unwrap();
        assert!((ke - kp).abs() <= 1e-9 * (1.0 + kp.abs()), "{name}: kinetic energy {ke} vs {kp}");
        count += 1;
    }
    count
}

#[test]
fn every_fixture_matches_pinocchio() {
    let dir = repo().join("tests/fixtures/pinocchio");
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "json")).collect();
    files.sort();
    assert!(files.len() >= 4, "expected fixtures for the shipped robots");
    let mut total = 0;
    for f in &files {
        let k = check_fixture(f);
        println!("{}: {k} states match", f.file_name().unwrap().to_string_lossy());
        total += k;
    }
    assert!(total >= 32);
}
