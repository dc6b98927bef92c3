//! Real vendor URDFs from the PyPI package `example-robot-data` (`pip install
//! example-robot-data`), loaded unchanged.
//!
//! The directory `.../share/example-robot-data/robots` is found through the environment
//! variable `FJM_EXAMPLE_ROBOT_DATA` (that directory, or a prefix containing it), or else
//! through `python3` (site-packages/cmeel.prefix). When it cannot be found the tests fail if
//! `CI` is set and print a skip message otherwise.
//!
//! What happens to the floating-base robots: no file of example-robot-data 4.x declares an
//! active `floating` joint (Pinocchio adds the free flyer itself; g1's is commented out), so
//! humanoids and quadrupeds load as fixed-base trees with the root link welded to the world.
//! A file whose root joint *is* floating gives `UrdfError::UnsupportedJoint` naming it.

use std::path::{Path, PathBuf};
use std::process::Command;

use fjm_dynamics::{aba, bias, crba, gravity, rnea, ModelError, Workspace};
use fjm_urdf::{load_urdf, load_urdf_with, parse_urdf, LoadOptions, MimicMode, Robot, UrdfError};
use nalgebra::DMatrix;

const SUBDIR: &str = "share/example-robot-data/robots";

fn locate() -> Option<PathBuf> {
    if let Ok(d) = std::env::var("FJM_EXAMPLE_ROBOT_DATA") {
        let d = PathBuf::from(d);
        return [d.clone(), d.join("robots"), d.join(SUBDIR)].into_iter().find(|p| p.join("ur_description").is_dir());
    }
    let out = Command::new("python3").args(["-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).output().ok()?;
    let site = PathBuf::from(String::from_utf8(out.stdout).ok()?.trim());
    let d = site.join("cmeel.prefix").join(SUBDIR);
    d.is_dir().then_some(d)
}

/// The robots directory, or `None` (skip) outside CI.
fn robots_dir() -> Option<PathBuf> {
    match locate() {
        Some(d) => Some(d),
        None if std::env::var_os("CI").is_some() => {
            panic!("example-robot-data not found: `pip install example-robot-data` or set FJM_EXAMPLE_ROBOT_DATA")
        }
        None => {
            eprintln!("skipping: example-robot-data not found (pip install example-robot-data, or set FJM_EXAMPLE_ROBOT_DATA)");
            None
        }
    }
}

fn load(dir: &Path, rel: &str) -> Robot {
    let path = dir.join(rel);
    load_urdf(&path).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// D symmetric positive definite; rnea(q, v, a) = D a + bias(q, v); aba inverts rnea.
fn check_consistency(robot: &Robot, rel: &str) {
    let m = &robot.model;
    let n = m.nv();
    let mut ws = Workspace::new(m);
    let mut d = DMatrix::zeros(n, n);
    for k in 0..3 {
        let q: Vec<f64> = (0..n).map(|i| 0.3 * ((i * 7 + k * 3) as f64).sin()).collect();
        let v: Vec<f64> = (0..n).map(|i| 0.5 * ((i * 5 + k) as f64).cos()).collect();
        let a: Vec<f64> = (0..n).map(|i| ((i + 2 * k) as f64 * 0.37).sin()).collect();
        crba(m, &mut ws, &q, &mut d);
        assert!((&d - d.transpose()).abs().max() <= 1e-12 * d.abs().max(), "{rel}: D not symmetric");
        assert!(d.clone().cholesky().is_some(), "{rel}: D not positive definite at q = {q:?}");
        let mut tau = vec![0.0; n];
        let mut b = vec![0.0; n];
        rnea(m, &mut ws, &q, &v, &a, &mut tau);
        bias(m, &mut ws, &q, &v, &mut b);
        let da = &d * nalgebra::DVector::from_column_slice(&a);
        let scale = 1.0 + tau.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for i in 0..n {
            assert!((tau[i] - da[i] - b[i]).abs() < 1e-9 * scale, "{rel}: rnea ≠ D a + bias at {i}");
        }
        let mut acc = vec![0.0; n];
        aba(m, &mut ws, &q, &v, &tau, &mut acc);
        for i in 0..n {
            assert!((acc[i] - a[i]).abs() < 1e-6 * (1.0 + a[i].abs()), "{rel}: aba(rnea) ≠ a at {i}: {} vs {}", acc[i], a[i]);
        }
    }
}

/// (file, movable joints nb, movable mimic joints, number of joints with a gear-ratio hint).
const FIXED_BASE_ARMS: &[(&str, usize, usize, usize)] = &[
    ("ur_description/urdf/ur5_robot.urdf", 6, 0, 6),
    ("ur_description/urdf/ur5_joint_limited_robot.urdf", 6, 0, 6),
    ("ur_description/urdf/ur5_gripper.urdf", 6, 0, 6),
    ("ur_description/urdf/ur3_robot.urdf", 6, 0, 6),
    ("ur_description/urdf/ur10_robot.urdf", 6, 0, 6),
    ("panda_description/urdf/panda.urdf", 9, 1, 0),
    ("panda_description/urdf/panda_collision.urdf", 9, 1, 0),
    ("kinova_description/robots/kinova.urdf", 6, 0, 6),
    ("xarm_description/urdf/xarm7.urdf", 7, 0, 7),
    ("z1_description/urdf/z1.urdf", 7, 0, 6),
    ("so_arm_description/urdf/so100.urdf", 6, 0, 6),
    ("asr_twodof_description/urdf/TwoDofs.urdf", 2, 0, 0),
    ("double_pendulum_description/urdf/double_pendulum.urdf", 2, 0, 0),
    ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", 2, 0, 0),
    ("tiago_pro_description/robots/tiago_pro.urdf", 33, 10, 0),
];

#[test]
fn fixed_base_vendor_arms_load_unchanged() {
    let Some(dir) = robots_dir() else { return };
    for &(rel, nb, mimics, gears) in FIXED_BASE_ARMS {
        // Default: mimic joints follow their leader, nv = nb − mimics.
        let r = load(&dir, rel);
        assert_eq!((r.model.nb(), r.model.nv()), (nb, nb - mimics), "{rel}: nb, nv");
        assert_eq!(r.joints.len(), nb, "{rel}: joint infos");
        assert_eq!(r.joints.iter().filter(|j| j.mimic.is_some()).count(), mimics, "{rel}: mimic infos");
        assert_eq!(r.drive_hints.len(), nb - mimics, "{rel}: drive hints");
        assert!(!r.warnings.iter().any(|w| w.contains("mimics")), "{rel}: {:?}", r.warnings);
        assert_eq!(r.drive_hints.iter().filter(|h| h.gear_ratio.is_some()).count(), gears, "{rel}: gear hints");
        assert!(r.model.moving_mass() > 0.0, "{rel}");
        check_consistency(&r, rel);
        // Opt-in: every mimic joint independent, one warning each.
        let options = LoadOptions { mimic: MimicMode::Independent, ..LoadOptions::default() };
        let r = load_urdf_with(&dir.join(rel), options).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert_eq!(r.model.nv(), nb, "{rel}: nv independent");
        assert_eq!(r.drive_hints.len(), nb, "{rel}: drive hints independent");
        let n_mimic = r.warnings.iter().filter(|w| w.contains("mimics")).count();
        assert_eq!(n_mimic, mimics, "{rel}: mimic warnings {:?}", r.warnings);
        check_consistency(&r, rel);
    }
}

#[test]
fn panda_mimic_finger_follows_unless_independent() {
    let Some(dir) = robots_dir() else { return };
    let r = load(&dir, "panda_description/urdf/panda.urdf");
    assert_eq!(r.model.joint_names()[7..], ["panda_finger_joint1"]);
    assert_eq!(r.model.body_joint_names()[7..], ["panda_finger_joint1", "panda_finger_joint2"]);
    let mimic = r.joints[8].mimic.as_ref().map(|m| m.joint.as_str());
    assert_eq!(mimic, Some("panda_finger_joint1"));
    let c = r.model.coupling().expect("coupled");
    assert_eq!((c.dof_of_body(8), c.multiplier(8), c.offset(8)), (7, 1.0, 0.0));
    let options = LoadOptions { mimic: MimicMode::Independent, ..LoadOptions::default() };
    let r = load_urdf_with(&dir.join("panda_description/urdf/panda.urdf"), options).unwrap();
    assert_eq!(r.model.joint_names()[7..], ["panda_finger_joint1", "panda_finger_joint2"]);
    assert!(r.warnings.iter().any(|w| w.contains("`panda_finger_joint2`") && w.contains("independent")));
}

/// The Talos left arm: seven revolute joints and twelve `<mimic>` on fixed gripper joints
/// (ignored). Its force-torque sensor link `wrist_left_ft_link` is a point mass (0.1 kg, zero
/// inertia), which loads.
#[test]
fn talos_left_arm() {
    let Some(dir) = robots_dir() else { return };
    let rel = "talos_data/robots/talos_left_arm.urdf";
    let r = load_urdf(&dir.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    assert_eq!(r.model.nv(), 7);
    assert!(!r.warnings.iter().any(|w| w.contains("mimics")), "{:?}", r.warnings);
    check_consistency(&r, rel);
}

#[test]
fn vendor_files_match_pinocchio_fixtures() {
    let Some(dir) = robots_dir() else { return };
    let fixtures = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/pinocchio");
    let Ok(entries) = std::fs::read_dir(&fixtures) else {
        eprintln!("skipping: no fixtures in {}", fixtures.display());
        return;
    };
    let mut checked = 0;
    for e in entries.flatten() {
        let text = std::fs::read_to_string(e.path()).unwrap_or_default();
        let Ok(fx) = serde_json::from_str::<serde_json::Value>(&text) else { continue };
        let Some(rel) = fx["urdf"].as_str().and_then(|u| u.strip_prefix("example-robot-data/robots/")) else { continue };
        let mimic = if fx["mimic"].as_bool() == Some(true) { MimicMode::Follow } else { MimicMode::Independent };
        let r = load_urdf_with(&dir.join(rel), LoadOptions { mimic, ..LoadOptions::default() }).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let names: Vec<String> = fx["joint_names"].as_array().into_iter().flatten().filter_map(|v| v.as_str().map(String::from)).collect();
        assert_eq!(r.model.joint_names(), names.as_slice(), "{rel}: joint order");
        let m = &r.model;
        let n = m.nv();
        let mut ws = Workspace::new(m);
        let vec_of = |v: &serde_json::Value| -> Vec<f64> { v.as_array().into_iter().flatten().filter_map(|x| x.as_f64()).collect() };
        for s in fx["states"].as_array().into_iter().flatten() {
            let (q, v, a, tau) = (vec_of(&s["q"]), vec_of(&s["v"]), vec_of(&s["a"]), vec_of(&s["tau"]));
            let mut d = DMatrix::zeros(n, n);
            crba(m, &mut ws, &q, &mut d);
            let d_ref: Vec<f64> = s["mass_matrix"].as_array().into_iter().flatten().flat_map(vec_of).collect();
            let d_scale = d.abs().max();
            for i in 0..n {
                for j in 0..n {
                    assert!(
                        (d[(i, j)] - d_ref[i * n + j]).abs() < 1e-9 * d_scale,
                        "{rel}: D[{i},{j}] {} vs {}",
                        d[(i, j)],
                        d_ref[i * n + j]
                    );
                }
            }
            let mut out = vec![0.0; n];
            gravity(m, &mut ws, &q, &mut out);
            close(&out, &vec_of(&s["gravity"]), rel, "gravity");
            rnea(m, &mut ws, &q, &v, &a, &mut out);
            close(&out, &vec_of(&s["rnea"]), rel, "rnea");
            aba(m, &mut ws, &q, &v, &tau, &mut out);
            close(&out, &vec_of(&s["aba"]), rel, "aba");
        }
        checked += 1;
    }
    assert!(checked > 0, "no vendor fixture in {}", fixtures.display());
}

fn close(a: &[f64], b: &[f64], rel: &str, what: &str) {
    assert_eq!(a.len(), b.len(), "{rel}: {what} length");
    let scale = 1.0 + b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() < 1e-8 * scale, "{rel}: {what}[{i}] {x} vs {y}");
    }
}

/// Humanoids and quadrupeds whose files have no active floating joint load as fixed-base
/// trees (root link welded to the world).
#[test]
fn legged_robots_without_a_floating_joint_load_fixed_base() {
    let Some(dir) = robots_dir() else { return };
    for (rel, root, nv) in [
        ("g1_description/urdf/g1_29dof_rev_1_0.urdf", "pelvis", 29),
        ("simple_humanoid_description/urdf/simple_humanoid.urdf", "base_link", 29),
        ("solo_description/robots/solo12.urdf", "base_link", 12),
        ("go2_description/urdf/go2.urdf", "base", 12),
    ] {
        let r = load(&dir, rel);
        assert_eq!(r.model.root_link(), root, "{rel}");
        assert_eq!(r.model.nv(), nv, "{rel}");
    }
}

#[test]
fn a_floating_root_joint_is_rejected_by_name() {
    let Some(dir) = robots_dir() else { return };
    let rel = "g1_description/urdf/g1_29dof_rev_1_0.urdf";
    let text = std::fs::read_to_string(dir.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    // The file ships its free flyer commented out; put it back.
    let active =
        text.replacen("<!-- <link name=\"world\"></link>", "<link name=\"world\"></link>", 1).replacen("</joint> -->", "</joint>", 1);
    assert_ne!(active, text, "{rel}: the commented floating joint is not where it was");
    let e = parse_urdf(&active).unwrap_err();
    assert!(matches!(&e, UrdfError::UnsupportedJoint { joint, kind } if joint == "floating_base_joint" && kind == "floating"), "{e:?}");
}

/// Every file of the package loads or gives a one-line error; none panics.
#[test]
fn every_vendor_file_loads_or_fails_cleanly() {
    let Some(dir) = robots_dir() else { return };
    let mut files = Vec::new();
    let mut stack = vec![dir.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "urdf") {
                files.push(p);
            }
        }
    }
    files.sort();
    assert!(files.len() > 20, "only {} URDF files under {}", files.len(), dir.display());
    let (mut ok, mut failed) = (0, 0);
    for p in &files {
        let rel = p.strip_prefix(&dir).unwrap_or(p).display().to_string();
        match load_urdf(p) {
            Ok(r) => {
                ok += 1;
                eprintln!("ok    {rel}: nv = {}", r.model.nv());
            }
            Err(e) => {
                failed += 1;
                let msg = e.to_string();
                assert!(!msg.is_empty() && !msg.contains('\n'), "{rel}: {msg:?}");
                eprintln!("error {rel}: {msg}");
            }
        }
    }
    eprintln!("{ok} loaded, {failed} rejected");
    // Two rejections that are right whatever the builder's inertia policy.
    let e = load_urdf(&dir.join("ur_description/urdf/ur3.urdf")).unwrap_err();
    assert!(matches!(e, UrdfError::Model(ModelError::Empty)), "ur3.urdf is an empty xacro stub: {e}");
    let e = load_urdf(&dir.join("romeo_description/urdf/romeo.urdf")).unwrap_err();
    assert!(matches!(&e, UrdfError::Model(ModelError::MasslessSubtree { joint }) if joint == "LHand"), "{e}");
}

/// The Allegro hand's tensors violate the triangle inequality: refused by default, loaded with
/// `repair_inertia`, each repaired link named in a warning.
#[test]
fn allegro_hand_loads_only_with_inertia_repair() {
    use fjm_urdf::{load_urdf_with, LoadOptions};
    let Some(dir) = robots_dir() else { return };
    let path = dir.join("allegro_hand_description/urdf/allegro_right_hand.urdf");
    let e = load_urdf(&path).unwrap_err();
    let UrdfError::Model(ModelError::BadInertia { link, .. }) = &e else { panic!("expected BadInertia, got {e}") };
    let r = load_urdf_with(&path, LoadOptions { repair_inertia: true, ..LoadOptions::default() }).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.repaired_inertia.iter().any(|x| &x.link == link), "{link} not repaired: {:?}", r.repaired_inertia);
    for x in &r.repaired_inertia {
        assert!(r.warnings.iter().any(|w| w.contains(&format!("link `{}`", x.link)) && w.contains("->")), "{}", x.link);
    }
    check_consistency(&r, "allegro_right_hand.urdf (repaired)");
}

/// Every file refused for an impossible inertia tensor loads with the repair, and the repair
/// touches nothing in a file that loads without it.
#[test]
fn inertia_repair_fixes_exactly_the_refused_tensors() {
    use fjm_urdf::{load_urdf_with, LoadOptions};
    let Some(dir) = robots_dir() else { return };
    let opts = LoadOptions { repair_inertia: true, ..LoadOptions::default() };
    let mut stack = vec![dir.clone()];
    let mut files = Vec::new();
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "urdf") {
                files.push(p);
            }
        }
    }
    files.sort();
    let mut repaired_files = 0;
    for p in &files {
        let rel = p.strip_prefix(&dir).unwrap_or(p).display().to_string();
        match load_urdf(p) {
            Ok(strict) => {
                let r = load_urdf_with(p, opts).unwrap_or_else(|e| panic!("{rel}: {e}"));
                // Only welded links (never checked by the builder) may be repaired here.
                assert_eq!(r.model.nv(), strict.model.nv(), "{rel}");
                for i in 0..r.model.nv() {
                    let changed = r.model.inertia(i).i != strict.model.inertia(i).i || r.model.inertia(i).h != strict.model.inertia(i).h;
                    assert!(!changed, "{rel}: body {i} changed although the strict load accepted it");
                }
            }
            Err(UrdfError::Model(ModelError::BadInertia { link, .. })) => match load_urdf_with(p, opts) {
                Ok(r) => {
                    assert!(r.repaired_inertia.iter().any(|x| x.link == link), "{rel}: `{link}` not among the repaired");
                    check_consistency(&r, &rel);
                    repaired_files += 1;
                    eprintln!("repaired {rel}: {} links", r.repaired_inertia.len());
                }
                // The repair gets past the tensors; another problem of the file may remain.
                Err(e) => {
                    assert!(!matches!(e, UrdfError::Model(ModelError::BadInertia { .. })), "{rel}: still refused: {e}");
                    eprintln!("repaired {rel}, then: {e}");
                }
            },
            Err(_) => {}
        }
    }
    // example-robot-data 4.x: the two Allegro hands, HyQ, two iCubs, PR2, Romeo small.
    assert!(repaired_files >= 7, "only {repaired_files} files loaded after a repair");
}
