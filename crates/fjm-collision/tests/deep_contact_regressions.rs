//! Configurations where fjm once printed clearance −0.000000 and depth 0 for a pair that
//! interpenetrates deeply: parry's penetration query (EPA) fails there and returns no contact.
//! On a primitive copy of the Unitree Z1 (robots/vendor/z1/z1.urdf with its two gripper
//! meshes removed: cylinders only) the pair link02–link04 (radii 0.0225 and 0.0325 m) at the
//! issue's configuration interpenetrates by exactly 0.055 m: the two cylinders' axes cross
//! (offset 0 to 1e-17 m on the poses from Pinocchio 4.1), so the least overlap is the sum of
//! the radii, along the common normal of the axes. scripts/support_referee.py on those poses
//! gives 0.05499999999999999 m. coal 3.0.3 gives 0.0549999978 m with its default tolerances
//! (its EPA stops early) and 0.05500000000333 m with GJK/EPA tolerances of 1e-12.

use std::path::Path;

use fjm_collision::{CollisionModel, CollisionOptions, CollisionWorkspace};

/// The Z1 URDF without its `<collision>` meshes.
fn z1_primitive() -> fjm_urdf::Robot {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/vendor/z1/z1.urdf");
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = String::new();
    let mut rest = text.as_str();
    let mut removed = 0;
    while let Some(start) = rest.find("<collision>") {
        let end = start + rest[start..].find("</collision>").unwrap() + "</collision>".len();
        let element = &rest[start..end];
        out.push_str(&rest[..start]);
        if element.contains("<mesh") {
            removed += 1;
        } else {
            out.push_str(element);
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    assert_eq!(removed, 2);
    fjm_urdf::parse_urdf(&out).unwrap()
}

/// At `q` the pair link02–link04 interpenetrates by 0.055 m (± 1e-9) and is the deepest.
fn deep_contact_at(q: &[f64]) {
    let robot = z1_primitive();
    let cm = CollisionModel::new(&robot, &CollisionOptions::default()).unwrap();
    assert!(cm.warnings().is_empty(), "{:?}", cm.warnings());
    let mut ws = CollisionWorkspace::new(&robot.model, &cm);
    let c = cm.check(&robot.model, &mut ws, q).unwrap();
    let deepest = c.deepest.expect("in contact");
    assert_eq!(cm.pair_names(deepest.pair), ("link02".into(), "link04".into()));
    assert!((deepest.depth - 0.055).abs() < 1e-9, "depth {}", deepest.depth);
    assert!((c.min_clearance + 0.055).abs() < 1e-9, "clearance {}", c.min_clearance);
    // No contact is reported with a zero depth.
    assert!(ws.contacts().iter().all(|k| k.depth > 1e-3), "{:?}", ws.contacts());
}

#[test]
fn z1_deep_contact_reports_its_true_depth_not_zero() {
    deep_contact_at(&[0.975057, 1.7494, -0.0657046, 1.22083, 0.950641, -1.42411, -1.32452]);
}

/// The second configuration of the same defect. The issue names only one; this one was found
/// by a seeded search (SplitMix64 seed 7, 623rd configuration uniform within the joint limits)
/// for configurations where parry's contact query on this pair returns a depth of 7e-20 m
/// (the silent zero). The axes cross here too: the exact depth is 0.055 m (the referee:
/// 0.05499999999999998 m); coal 3.0.3 gives 0.054999972 m with its default tolerances,
/// 0.05500000000208 m with tolerances of 1e-12.
#[test]
fn z1_second_deep_contact_reports_its_true_depth_not_zero() {
    deep_contact_at(&[
        2.067423525474432,
        1.6890722688143447,
        -0.011450611815925882,
        1.1024189276792409,
        -0.7430833077413941,
        -0.20348419648257465,
        -0.9132169446383478,
    ]);
}
