//! `CollisionModel::check` does not allocate while no pair is in contact: a counting global
//! allocator sees no allocation over many checks of the Panda near a table and the floor.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

use fjm_collision::{CollisionModelBuilder, CollisionOptions, CollisionWorkspace, Obstacle, ObstacleShape};

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn count() -> usize {
    ALLOCS.with(Cell::get)
}

fn bump() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards to the system allocator; only counts.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

/// parry's penetration depth (EPA) allocates its own buffers, so only a check without
/// contacts is allocation-free.
#[test]
fn check_without_contact_does_not_allocate() {
    let robot = fjm_urdf::load_urdf(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf")).unwrap();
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
    let before = count();
    for k in 0..300 {
        let c = cm.check(&robot.model, &mut ws, &qs[k % 3]);
        assert!(!c.in_contact(), "{:?}", qs[k % 3]);
    }
    assert_eq!(count() - before, 0);
}
