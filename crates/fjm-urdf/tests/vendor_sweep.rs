//! Optional wider sweeps over *every* file of the installed PyPI package example-robot-data
//! (`python3 -m pip install example-robot-data`, or `FJM_EXAMPLE_ROBOT_DATA` pointing at its
//! `robots/` directory). Ignored by default; run with
//! `cargo test -p fjm-urdf --test vendor_sweep -- --ignored`. Asked for without the package,
//! they fail (never pass vacuously). The default tests (`vendor.rs`) read the committed subset.

use std::path::{Path, PathBuf};

use fjm_dynamics::ModelError;
use fjm_testkit::checks::consistent_dynamics;
use fjm_testkit::fixtures::installed_example_robot_data;
use fjm_urdf::{load_urdf, Robot, UrdfError};

fn load(dir: &Path, rel: &str) -> Robot {
    load_urdf(&dir.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn every_urdf(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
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
    files
}

/// (file, nv, number of mimic warnings, number of joints with a gear-ratio hint).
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
#[ignore = "wider sweep: needs the installed example-robot-data package; run with --ignored"]
fn sweep_fixed_base_vendor_arms_load_unchanged() {
    let dir = installed_example_robot_data();
    for &(rel, nv, mimics, gears) in FIXED_BASE_ARMS {
        let r = load(&dir, rel);
        assert_eq!(r.model.nv(), nv, "{rel}: nv");
        assert_eq!(r.joints.len(), nv, "{rel}: joint infos");
        assert_eq!(r.drive_hints.len(), nv, "{rel}: drive hints");
        let n_mimic = r.warnings.iter().filter(|w| w.contains("mimics")).count();
        assert_eq!(n_mimic, mimics, "{rel}: mimic warnings {:?}", r.warnings);
        assert_eq!(r.drive_hints.iter().filter(|h| h.gear_ratio.is_some()).count(), gears, "{rel}: gear hints");
        assert!(r.model.moving_mass() > 0.0, "{rel}");
        consistent_dynamics(&r.model, rel);
    }
}

#[test]
#[ignore = "wider sweep: needs the installed example-robot-data package; run with --ignored"]
fn sweep_legged_robots_without_a_floating_joint_load_fixed_base() {
    let dir = installed_example_robot_data();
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

/// Every file of the package loads or gives a one-line error; none panics.
#[test]
#[ignore = "wider sweep: needs the installed example-robot-data package; run with --ignored"]
fn sweep_every_vendor_file_loads_or_fails_cleanly() {
    let dir = installed_example_robot_data();
    let files = every_urdf(&dir);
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
}

/// Every file refused for an impossible inertia tensor loads with the repair, and the repair
/// touches nothing in a file that loads without it.
#[test]
#[ignore = "wider sweep: needs the installed example-robot-data package; run with --ignored"]
fn sweep_inertia_repair_fixes_exactly_the_refused_tensors() {
    use fjm_urdf::{load_urdf_with, LoadOptions};
    let dir = installed_example_robot_data();
    let opts = LoadOptions { repair_inertia: true, ..LoadOptions::default() };
    let files = every_urdf(&dir);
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
                    consistent_dynamics(&r.model, &rel);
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
    // example-robot-data 4.x–6.0: the two Allegro hands, HyQ, two iCubs, PR2, Romeo small.
    assert!(repaired_files >= 7, "only {repaired_files} files loaded after a repair");
}
