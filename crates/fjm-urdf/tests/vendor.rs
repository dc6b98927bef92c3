//! Real vendor URDFs of example-robot-data 6.0.0, loaded unchanged: the committed subset in
//! `tests/fixtures/example-robot-data/` and the copies in `robots/vendor/` (both read through
//! `fjm_testkit::fixtures`; a missing file fails the test, nothing skips). The sweeps over every
//! file of the installed package are in `vendor_sweep.rs` (ignored by default).
//!
//! What happens to the floating-base robots: no file of example-robot-data declares an
//! active `floating` joint (Pinocchio adds the free flyer itself; g1's is commented out), so
//! humanoids and quadrupeds load as fixed-base trees with the root link welded to the world.
//! A file whose root joint *is* floating gives `UrdfError::UnsupportedJoint` naming it.

use std::path::PathBuf;

use fjm_dynamics::{aba, crba, gravity, rnea, ModelError, Workspace};
use fjm_testkit::checks::consistent_dynamics;
use fjm_testkit::fixtures::{example_robot_data, example_robot_data_file, repo_file};
use fjm_urdf::{load_urdf, load_urdf_with, parse_urdf, LoadOptions, MimicMode, Robot, UrdfError};
use nalgebra::DMatrix;

/// `robots/vendor/...` from the repository, anything else from the committed
/// example-robot-data subset.
fn file(rel: &str) -> PathBuf {
    if rel.starts_with("robots/") {
        repo_file(rel)
    } else {
        example_robot_data_file(rel)
    }
}

fn load(rel: &str) -> Robot {
    load_urdf(&file(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// (file, movable joints nb, movable mimic joints, number of joints with a gear-ratio hint).
const FIXED_BASE_ARMS: &[(&str, usize, usize, usize)] = &[
    ("ur_description/urdf/ur5_robot.urdf", 6, 0, 6),
    ("panda_description/urdf/panda.urdf", 9, 1, 0),
    ("kinova_description/robots/kinova.urdf", 6, 0, 6),
    ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", 2, 0, 0),
    ("robots/vendor/ur3/ur3.urdf", 6, 0, 6),
    ("robots/vendor/ur10/ur10.urdf", 6, 0, 6),
    ("robots/vendor/xarm7/xarm7.urdf", 7, 0, 7),
    ("robots/vendor/z1/z1.urdf", 7, 0, 6),
    ("robots/vendor/so100/so100.urdf", 6, 0, 6),
];

/// The checks of one fixed-base arm (shared with the sweep of every arm of the package): by
/// default mimic joints follow their leader (nv = nb − mimics, no warning); with
/// `MimicMode::Independent` every joint is a DoF and each mimic joint gets a warning.
fn check_arm(r: &Robot, rel: &str, nb: usize, mimics: usize, gears: usize) {
    assert_eq!((r.model.nb(), r.model.nv()), (nb, nb - mimics), "{rel}: nb, nv");
    assert_eq!(r.joints.len(), nb, "{rel}: joint infos");
    assert_eq!(r.joints.iter().filter(|j| j.mimic.is_some()).count(), mimics, "{rel}: mimic infos");
    assert_eq!(r.drive_hints.len(), nb - mimics, "{rel}: drive hints");
    assert!(!r.warnings.iter().any(|w| w.contains("mimics")), "{rel}: {:?}", r.warnings);
    assert_eq!(r.drive_hints.iter().filter(|h| h.gear_ratio.is_some()).count(), gears, "{rel}: gear hints");
    assert!(r.model.moving_mass() > 0.0, "{rel}");
    consistent_dynamics(&r.model, rel);
    let options = LoadOptions { mimic: MimicMode::Independent, ..LoadOptions::default() };
    let r = load_urdf_with(&file(rel), options).unwrap_or_else(|e| panic!("{rel}: {e}"));
    assert_eq!(r.model.nv(), nb, "{rel}: nv independent");
    assert_eq!(r.drive_hints.len(), nb, "{rel}: drive hints independent");
    let n_mimic = r.warnings.iter().filter(|w| w.contains("mimics")).count();
    assert_eq!(n_mimic, mimics, "{rel}: mimic warnings {:?}", r.warnings);
    consistent_dynamics(&r.model, rel);
}

#[test]
fn fixed_base_vendor_arms_load_unchanged() {
    for &(rel, nv, mimics, gears) in FIXED_BASE_ARMS {
        check_arm(&load(rel), rel, nv, mimics, gears);
    }
}

#[test]
fn panda_mimic_finger_follows_unless_independent() {
    let r = load("panda_description/urdf/panda.urdf");
    assert_eq!(r.model.joint_names()[7..], ["panda_finger_joint1"]);
    assert_eq!(r.model.body_joint_names()[7..], ["panda_finger_joint1", "panda_finger_joint2"]);
    let mimic = r.joints[8].mimic.as_ref().map(|m| m.joint.as_str());
    assert_eq!(mimic, Some("panda_finger_joint1"));
    let c = r.model.coupling().expect("coupled");
    assert_eq!((c.dof_of_body(8), c.multiplier(8), c.offset(8)), (7, 1.0, 0.0));
    let options = LoadOptions { mimic: MimicMode::Independent, ..LoadOptions::default() };
    let r = load_urdf_with(&file("panda_description/urdf/panda.urdf"), options).unwrap();
    assert_eq!(r.model.joint_names()[7..], ["panda_finger_joint1", "panda_finger_joint2"]);
    assert!(r.warnings.iter().any(|w| w.contains("`panda_finger_joint2`") && w.contains("independent")));
}

/// The Talos left arm: seven revolute joints and twelve `<mimic>` on fixed gripper joints
/// (ignored). Its force-torque sensor link `wrist_left_ft_link` is a point mass (0.1 kg, zero
/// inertia), which loads.
#[test]
fn talos_left_arm() {
    let rel = "talos_data/robots/talos_left_arm.urdf";
    let r = load(rel);
    assert_eq!(r.model.nv(), 7);
    assert!(!r.warnings.iter().any(|w| w.contains("mimics")), "{:?}", r.warnings);
    consistent_dynamics(&r.model, rel);
}

#[test]
fn vendor_files_match_pinocchio_fixtures() {
    let fixtures = repo_file("tests/fixtures/pinocchio");
    let entries = std::fs::read_dir(&fixtures).unwrap_or_else(|e| panic!("{}: {e}", fixtures.display()));
    let mut checked = 0;
    for e in entries.flatten() {
        let text = std::fs::read_to_string(e.path()).unwrap_or_default();
        let Ok(fx) = serde_json::from_str::<serde_json::Value>(&text) else { continue };
        let Some(rel) = fx["urdf"].as_str().and_then(|u| u.strip_prefix("example-robot-data/robots/")) else { continue };
        let mimic = if fx["mimic"].as_bool() == Some(true) { MimicMode::Follow } else { MimicMode::Independent };
        let r = load_urdf_with(&file(rel), LoadOptions { mimic, ..LoadOptions::default() }).unwrap_or_else(|e| panic!("{rel}: {e}"));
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
    for (rel, root, nv) in
        [("g1_description/urdf/g1_29dof_rev_1_0.urdf", "pelvis", 29), ("solo_description/robots/solo12.urdf", "base_link", 12)]
    {
        let r = load(rel);
        assert_eq!(r.model.root_link(), root, "{rel}");
        assert_eq!(r.model.nv(), nv, "{rel}");
    }
}

#[test]
fn a_floating_root_joint_is_rejected_by_name() {
    let rel = "g1_description/urdf/g1_29dof_rev_1_0.urdf";
    let text = std::fs::read_to_string(file(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    // The file ships its free flyer commented out; put it back.
    let active =
        text.replacen("<!-- <link name=\"world\"></link>", "<link name=\"world\"></link>", 1).replacen("</joint> -->", "</joint>", 1);
    assert_ne!(active, text, "{rel}: the commented floating joint is not where it was");
    let e = parse_urdf(&active).unwrap_err();
    assert!(matches!(&e, UrdfError::UnsupportedJoint { joint, kind } if joint == "floating_base_joint" && kind == "floating"), "{e:?}");
}

/// Two rejections that are right whatever the builder's inertia policy.
#[test]
fn an_empty_stub_and_a_massless_subtree_are_rejected() {
    let e = load_urdf(&file("ur_description/urdf/ur3.urdf")).unwrap_err();
    assert!(matches!(e, UrdfError::Model(ModelError::Empty)), "ur3.urdf is an empty xacro stub: {e}");
    let e = load_urdf(&file("romeo_description/urdf/romeo.urdf")).unwrap_err();
    assert!(matches!(&e, UrdfError::Model(ModelError::MasslessSubtree { joint }) if joint == "LHand"), "{e}");
}

/// The Allegro hand's tensors violate the triangle inequality: refused by default, loaded with
/// `repair_inertia`, each repaired link named in a warning.
#[test]
fn allegro_hand_loads_only_with_inertia_repair() {
    use fjm_urdf::{load_urdf_with, LoadOptions};
    let path = file("allegro_hand_description/urdf/allegro_right_hand.urdf");
    let e = load_urdf(&path).unwrap_err();
    let UrdfError::Model(ModelError::BadInertia { link, .. }) = &e else { panic!("expected BadInertia, got {e}") };
    let r = load_urdf_with(&path, LoadOptions { repair_inertia: true, ..LoadOptions::default() }).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.repaired_inertia.iter().any(|x| &x.link == link), "{link} not repaired: {:?}", r.repaired_inertia);
    for x in &r.repaired_inertia {
        assert!(r.warnings.iter().any(|w| w.contains(&format!("link `{}`", x.link)) && w.contains("->")), "{}", x.link);
    }
    consistent_dynamics(&r.model, "allegro_right_hand.urdf (repaired)");
}

/// The committed subset is what its README lists (a file added without a note, or a note
/// without its file, fails here).
#[test]
fn the_committed_subset_matches_its_readme() {
    let readme = std::fs::read_to_string(repo_file("tests/fixtures/example-robot-data/README.md")).unwrap();
    let root = example_robot_data();
    let mut stack = vec![root.clone()];
    let mut urdfs = Vec::new();
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "urdf") {
                urdfs.push(p.strip_prefix(&root).unwrap().display().to_string());
            }
        }
    }
    urdfs.sort();
    assert!(urdfs.len() >= 9, "{urdfs:?}");
    for u in &urdfs {
        assert!(readme.contains(&format!("`{u}`")), "{u} is committed but not listed in the README");
        let desc = u.split('/').next().unwrap();
        assert!(root.join(desc).join("README.md").is_file(), "{desc}: upstream README (source and licence) missing");
    }
    assert!(root.parent().unwrap().join("LICENSE").is_file(), "the package licence is missing");
}
