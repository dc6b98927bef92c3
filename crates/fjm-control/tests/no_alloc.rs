//! `Controller::compute` and `Reference::sample` do not allocate (fjm-testkit's counting
//! allocator, this thread only).

mod common;

use common::{drives, planar2, trajectory};
use fjm_control::{build_controller, ConsistentReference, ControllerSpec, Reference, ReferenceSample};
use fjm_plant::FjmModel;
use fjm_testkit::alloc::allocations;

fjm_testkit::counting_allocator!();

#[test]
fn controller_steps_do_not_allocate() {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let mut reference =
        ConsistentReference::new(trajectory(), nominal.rigid(), nominal.reduction(), nominal.stiffness(), nominal.link_damping());
    let (mut xd, mut xdd) = (vec![0.0; 8], vec![0.0; 8]);
    reference.sample(0.3, &mut xd, &mut xdd);
    let n_ref = allocations(|| {
        for step in 0..10 {
            reference.sample(0.4 + step as f64 * 1e-3, &mut xd, &mut xdd);
        }
    });
    assert_eq!(n_ref, 0, "reference sampling allocated");
    let x: Vec<f64> = xd.iter().map(|v| v + 0.01).collect();
    for name in ["rafsmc", "rafsmc_paper", "bl_smc", "pd", "composite"] {
        let mut c = build_controller(&ControllerSpec::default_for(name).unwrap(), &nominal, &[0.0, 0.0], Some(1e-4), &[]).unwrap();
        let mut z = vec![0.0; c.n_internal()];
        let mut zdot = z.clone();
        let mut u = vec![0.0; 2];
        let rs = ReferenceSample { x_des: &xd, xdot_des: &xdd };
        c.init_internal(0.0, &x, &rs, &mut z);
        c.compute(0.0, &x, &rs, &z, &mut u, &mut zdot);
        let k = allocations(|| {
            for step in 0..10 {
                c.compute(step as f64 * 1e-4, &x, &rs, &z, &mut u, &mut zdot);
            }
        });
        assert_eq!(k, 0, "{name}: compute allocated {k} times");
    }
}

#[test]
fn the_consistent_reference_does_not_allocate_with_mimic_joints() {
    // A 9-body tree with prismatic joints and mimic followers: the reduced path of the
    // Taylor-mode RNEA takes its full-coordinate buffers out of the workspace and back.
    use fjm_control::{LinkTrajectory, Signal};
    let m = fjm_dynamics::random::random_mimic_model(9, 3, fjm_dynamics::random::Topology::Tree, true);
    let n = m.nv();
    assert!(n < m.nb());
    let traj = LinkTrajectory::Signals {
        joints: (0..n).map(|k| Signal::Sine { amplitude: 0.4, omega: 1.0 + k as f64, phase: 0.0, offset: 0.0 }).collect(),
    };
    let mut reference = ConsistentReference::new(traj, &m, &vec![0.01; n], &vec![1e3; n], &vec![0.05; n]);
    let (mut xd, mut xdd) = (vec![0.0; 4 * n], vec![0.0; 4 * n]);
    reference.sample(0.0, &mut xd, &mut xdd);
    let k = allocations(|| {
        for step in 0..10 {
            reference.sample(step as f64 * 1e-3, &mut xd, &mut xdd);
        }
    });
    assert_eq!(k, 0, "reference sampling allocated {k} times");
    assert!(xd.iter().chain(&xdd).all(|v| v.is_finite()));
}

#[test]
fn the_batched_fractional_power_does_not_allocate() {
    let v: Vec<f64> = (0..28).map(|i| (i as f64 - 14.0) * 1e-3).collect();
    let mut out = vec![0.0; 28];
    let k = allocations(|| fjm_control::sig_power::sig_pow(&v, 0.7, &mut out));
    assert_eq!(k, 0);
    assert_eq!(out[14], 0.0);
}
