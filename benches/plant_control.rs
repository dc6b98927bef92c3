//! Criterion benchmarks of one plant right-hand side `f(x, U, t)`, one RK4 step, one
//! reference sample and one controller step (every controller) on the shipped robots with
//! their drives (planar2, UR5, Panda) and random chains n ∈ {2, 7, 64} with uniform drives.
//! The ABA alone is measured beside them in the same run, so the ratios are side by side.
//!
//! `cargo bench --bench plant_control [-- FILTER]`.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fjm_control::{build_controller, ConsistentReference, ControllerSpec, LinkTrajectory, Reference, ReferenceSample, Signal};
use fjm_dynamics::random::{random_model, SplitMix64, Topology};
use fjm_dynamics::{aba, Workspace};
use fjm_plant::state::StateRef;
use fjm_plant::{DisturbanceInputs, Drive, FjmModel, MotorTorqueDrive, PlantWorkspace, Rk4};

const STATES: usize = 1000;

fn systems() -> Vec<(String, FjmModel)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for robot in ["planar2", "ur5", "panda"] {
        let dir = root.join(format!("robots/{robot}"));
        let r = fjm_sim::load_plant(&dir.join(format!("{robot}.urdf")), &dir.join(format!("{robot}.drives.toml")), Default::default())
            .expect("shipped robot and drives");
        out.push((robot.to_string(), r.plant));
    }
    for n in [2usize, 7, 64] {
        let m = random_model(n, 100 + n as u64, Topology::Chain, false);
        let d = (0..n)
            .map(|_| {
                Drive::motor_torque(MotorTorqueDrive {
                    rotor_inertia: 2e-5,
                    gear_ratio: 100.0,
                    stiffness: 2000.0,
                    motor_damping: 2e-5,
                    link_damping: 0.05,
                })
            })
            .collect();
        out.push((format!("chain{n}"), FjmModel::new(m, d).expect("n drives")));
    }
    out
}

/// Seeded states near the static equilibrium of random configurations, and small inputs.
fn states(model: &FjmModel) -> Vec<(Vec<f64>, Vec<f64>)> {
    let n = model.n();
    let mut rng = SplitMix64::new(3);
    let mut ws = PlantWorkspace::new(model);
    (0..STATES)
        .map(|_| {
            let q = rng.vector(n, -1.0, 1.0);
            let (mut x, u) = model.equilibrium(&mut ws, &q);
            for v in x.iter_mut() {
                *v += rng.range(-0.01, 0.01);
            }
            (x, u)
        })
        .collect()
}

fn trajectory(n: usize) -> LinkTrajectory {
    LinkTrajectory::Signals {
        joints: (0..n).map(|i| Signal::Sine { amplitude: 0.3, omega: 1.0 + 0.1 * i as f64, phase: 0.3 * i as f64, offset: 0.0 }).collect(),
    }
}

fn bench(c: &mut Criterion) {
    let systems = systems();
    let mut group = c.benchmark_group("plant");
    group.warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2)).sample_size(50);
    for (name, model) in &systems {
        let n = model.n();
        let xs = states(model);
        let mut ws = PlantWorkspace::new(model);
        let mut rigid_ws = Workspace::new(model.rigid());
        let mut xdot = vec![0.0; 4 * n];
        let mut qdd = vec![0.0; n];
        let mut k = 0usize;
        group.bench_function(BenchmarkId::new("aba", name), |b| {
            b.iter(|| {
                k = (k + 1) % STATES;
                let x = StateRef::split(&xs[k].0, n);
                aba(model.rigid(), &mut rigid_ws, black_box(x.q), black_box(x.qd), black_box(&xs[k].1), &mut qdd);
                black_box(&qdd);
            })
        });
        group.bench_function(BenchmarkId::new("plant_derivatives", name), |b| {
            b.iter(|| {
                k = (k + 1) % STATES;
                model.derivatives(&mut ws, 0.0, black_box(&xs[k].0), black_box(&xs[k].1), &DisturbanceInputs::NONE, &mut xdot);
                black_box(&xdot);
            })
        });
        let mut rk4 = Rk4::new(4 * n);
        let mut x = vec![0.0; 4 * n];
        group.bench_function(BenchmarkId::new("rk4_step", name), |b| {
            b.iter(|| {
                k = (k + 1) % STATES;
                x.copy_from_slice(&xs[k].0);
                let u = &xs[k].1;
                rk4.step(
                    &mut |t, xx: &[f64], out: &mut [f64]| model.derivatives(&mut ws, t, xx, u, &DisturbanceInputs::NONE, out),
                    0.0,
                    1e-4,
                    black_box(&mut x),
                )
                .expect("finite");
                black_box(&x);
            })
        });
    }
    group.finish();

    let mut group = c.benchmark_group("control");
    group.warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2)).sample_size(50);
    for (name, model) in &systems {
        let n = model.n();
        let xs = states(model);
        let mut reference =
            ConsistentReference::new(trajectory(n), model.rigid(), model.reduction(), model.stiffness(), model.link_damping());
        let (mut xd, mut xdd) = (vec![0.0; 4 * n], vec![0.0; 4 * n]);
        let mut t = 0.0;
        group.bench_function(BenchmarkId::new("reference_sample", name), |b| {
            b.iter(|| {
                t += 1e-4;
                reference.sample(black_box(t), &mut xd, &mut xdd);
                black_box(&xd);
            })
        });
        reference.sample(0.5, &mut xd, &mut xdd);
        for ctrl in ["rafsmc", "bl_smc", "pd", "composite"] {
            let mut c =
                build_controller(&ControllerSpec::default_for(ctrl).expect("known"), model, &xd[..n], Some(1e-4), &[]).expect("builds");
            let mut z = vec![0.0; c.n_internal()];
            let mut zdot = z.clone();
            let mut u = vec![0.0; n];
            let rs = ReferenceSample { x_des: &xd, xdot_des: &xdd };
            c.init_internal(0.0, &xs[0].0, &rs, &mut z);
            let mut k = 0usize;
            group.bench_function(BenchmarkId::new(format!("{ctrl}_step"), name), |b| {
                b.iter(|| {
                    k = (k + 1) % STATES;
                    c.compute(1e-3, black_box(&xs[k].0), &rs, &z, &mut u, &mut zdot);
                    black_box(&u);
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
