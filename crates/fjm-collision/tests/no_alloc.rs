//! `CollisionModel::check` does not allocate: a counting global allocator sees no allocation
//! over many checks of the Panda near a table and the floor, nor, once parry's penetration
//! buffers in the workspace have grown, over checks with pairs in contact.

use fjm_collision::{CollisionModelBuilder, CollisionOptions, CollisionWorkspace, Obstacle, ObstacleShape};
use fjm_testkit::alloc::allocations;

fjm_testkit::counting_allocator!();

/// Clear of contact: GJK and the bounds only, allocation-free from the first check.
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

/// With contacts too: parry's penetration solver keeps its buffers in the workspace, so after
/// one pass over 1000 seeded Panda configurations (most with a pair in contact) a second pass
/// over them allocates nothing.
#[test]
fn checks_in_contact_do_not_allocate_once_the_buffers_have_grown() {
    let robot = fjm_urdf::load_urdf(&fjm_testkit::fixtures::robot_urdf("panda")).unwrap();
    let cm = CollisionModelBuilder::new(&robot, &CollisionOptions::default()).unwrap().build();
    let m = &robot.model;
    let mut ws = CollisionWorkspace::new(m, &cm);
    let mut rng = fjm_dynamics::random::SplitMix64::new(6);
    let qs: Vec<Vec<f64>> =
        (0..1000).map(|_| (0..m.nv()).map(|i| m.limits(i).map_or(0.0, |l| rng.range(l.lower, l.upper))).collect()).collect();
    let mut contacts = 0;
    for q in &qs {
        contacts += cm.check(m, &mut ws, q).unwrap().n_contacts;
    }
    assert!(contacts > 1000, "{contacts} contacts");
    let n = allocations(|| {
        for q in &qs {
            std::hint::black_box(cm.check(m, &mut ws, q).unwrap());
        }
    });
    assert_eq!(n, 0, "1000 checks with {contacts} contacts allocated {n} times");
}
