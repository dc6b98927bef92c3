//! `CollisionModel::check` does not allocate while no pair is in contact: a counting global
//! allocator sees no allocation over many checks of the Panda near a table and the floor.

use fjm_collision::{CollisionModelBuilder, CollisionOptions, CollisionWorkspace, Obstacle, ObstacleShape};
use fjm_testkit::alloc::allocations;

fjm_testkit::counting_allocator!();

/// parry's penetration depth (EPA) allocates its own buffers, so only a check without
/// contacts is allocation-free.
#[test]
fn check_without_contact_does_not_allocate() {
    let robot = fjm_urdf::load_urdf(&fjm_testkit::fixtures::robot_urdf("panda")).unwrap();
    let mut b = CollisionModelBuilder::new(&robot, &CollisionOptions::default()).unwrap();
    b.add_obstacle(Obstacle {
        name: "table".into(),
        shape: ObstacleShape::Box { size: [0.4, 1.0, 0.1] },
        xyz: [0.7, 0.0, 0.05],
        rpy: [0.0; 3],
    })
    .unwrap();
    b.add_obstacle(Obstacle {
        name: "floor".into(),
        shape: ObstacleShape::Plane { normal: [0.0, 0.0, 1.0] },
        xyz: [0.0; 3],
        rpy: [0.0; 3],
    })
    .unwrap();
    // Clear configurations: distance queries only (GJK), no allocation.
    let cm = b.disable_pair("panda_link4", "panda_link6").unwrap().build();
    let mut ws = CollisionWorkspace::new(&robot.model, &cm);
    let qs =
        [[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785], [0.0, -0.5, 0.0, -2.0, 0.0, 1.571, 0.0], [0.3, -0.3, -0.4, -1.5, 1.0, 2.5, -0.5]];
    let mut contacts = 0;
    let n = allocations(|| {
        for k in 0..300 {
            contacts += usize::from(cm.check(&robot.model, &mut ws, &qs[k % 3]).unwrap().in_contact());
        }
    });
    assert_eq!(contacts, 0, "the configurations must be clear of contact");
    assert_eq!(n, 0, "300 checks allocated {n} times");
}
