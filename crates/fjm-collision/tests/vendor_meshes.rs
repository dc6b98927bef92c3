//! Real STL collision meshes: the UR5 of example-robot-data, whose `<collision>` meshes are
//! `package://example-robot-data/robots/ur_description/...stl`, from the committed subset in
//! `tests/fixtures/example-robot-data/` (a missing file fails the test).

use fjm_collision::{CollisionModel, CollisionOptions, CollisionWorkspace};
use fjm_testkit::fixtures::{example_robot_data_file, vendor_share};

#[test]
fn ur5_stl_meshes_resolve_from_package_urls_and_warn_without_a_search_path() {
    let share = vendor_share();
    let robot = fjm_urdf::load_urdf(&example_robot_data_file("ur_description/urdf/ur5_robot.urdf")).unwrap();
    let meshes = robot.collisions.iter().filter(|c| matches!(c.geometry, fjm_urdf::CollisionGeometry::Mesh { .. })).count();
    assert!(meshes >= 7, "{meshes}");
    // Without a search path, every package:// mesh is a warning naming its link.
    let cm = CollisionModel::new(&robot, &CollisionOptions::default()).unwrap();
    assert_eq!(cm.warnings().len(), meshes);
    assert!(cm.warnings().iter().all(|w| w.contains("no collision shape")));
    // With it, convex hulls of the STL files.
    let cm = CollisionModel::new(&robot, &CollisionOptions { mesh_paths: vec![share] }).unwrap();
    assert!(cm.warnings().is_empty(), "{:?}", cm.warnings());
    assert_eq!(cm.n_shapes(), robot.collisions.len());
    let mut ws = CollisionWorkspace::new(&robot.model, &cm);
    let c = cm.check(&robot.model, &mut ws, &[0.0, -1.57, 1.57, -1.57, -1.57, 0.0]).unwrap();
    assert!(!c.in_contact() && c.min_clearance > 0.0 && c.min_clearance < 0.1, "{c:?}");
    // Elbow folded onto the upper arm.
    let c = cm.check(&robot.model, &mut ws, &[0.0, -1.57, 3.0, 0.0, 0.0, 0.0]).unwrap();
    assert!(c.in_contact(), "{c:?}");
}
