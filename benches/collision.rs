//! Criterion benchmark of one collision check (`fjm_collision::CollisionModel::check`:
//! forward kinematics + signed clearance of every pair) on the 7-DOF Panda.
//!
//! Each iteration takes the next of 1000 seeded configurations uniform within the joint
//! limits (cycled through); the workspace is reused (no cache between checks). Variants:
//! - `panda/all_pairs`: every non-adjacent pair (49 + 4 = 53 pairs of 13 shapes); the
//!   primitives of links 4 and 6 always overlap, so each check computes at least one
//!   penetration depth (EPA);
//! - `panda/disabled_4_6`: that pair disabled, as an SRDF would (49 pairs);
//! - `panda/with_obstacles`: `disabled_4_6` plus a table box and the floor plane (+14 pairs).
//!
//! `cargo bench --bench collision`.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use fjm_collision::{CollisionModelBuilder, CollisionOptions, CollisionWorkspace, Obstacle, ObstacleShape};
use fjm_dynamics::random::SplitMix64;

const STATES: usize = 1000;

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/panda/panda.urdf");
    let robot = fjm_urdf::load_urdf(&path).expect("panda");
    let m = &robot.model;
    let mut rng = SplitMix64::new(6);
    let qs: Vec<Vec<f64>> = (0..STATES)
        .map(|_| {
            (0..m.nv())
                .map(|i| {
                    let l = m.limits(i).expect("panda joints have limits");
                    rng.range(l.lower, l.upper)
                })
                .collect()
        })
        .collect();
    let mut builder = CollisionModelBuilder::new(&robot, &CollisionOptions::default()).expect("collision model");
    let all = builder.build();
    let disabled = builder.disable_pair("panda_link4", "panda_link6").expect("links exist").build();
    let obstacles = builder
        .add_obstacle(Obstacle {
            name: "table".into(),
            shape: ObstacleShape::Box { size: [0.4, 1.0, 0.1] },
            xyz: [0.7, 0.0, 0.05],
            rpy: [0.0; 3],
        })
        .expect("table")
        .add_obstacle(Obstacle {
            name: "floor".into(),
            shape: ObstacleShape::Plane { normal: [0.0, 0.0, 1.0] },
            xyz: [0.0; 3],
            rpy: [0.0; 3],
        })
        .expect("floor")
        .build();
    let mut group = c.benchmark_group("collision_check");
    group.warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2)).sample_size(50);
    for (name, cm) in [("panda/all_pairs", &all), ("panda/disabled_4_6", &disabled), ("panda/with_obstacles", &obstacles)] {
        let mut ws = CollisionWorkspace::new(m, cm);
        let mut k = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % STATES;
                black_box(cm.check(m, &mut ws, black_box(&qs[k])).unwrap())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
