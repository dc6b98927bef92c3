//! The hot calls do not allocate: `derivatives` (with and without disturbances), `drift`,
//! `energy`, a user disturbance term, an RK4 step and a spring-implicit IMEX step (both pairs), counted by fjm-testkit's allocator (this thread only).

mod common;

use common::planar2;
use fjm_plant::{Channel, DisturbanceInputs, Disturbances, MotorTorqueDrive, PlantWorkspace, Rk4, SpringImex, Term, ARK436, ARS443};
use fjm_testkit::alloc::allocations;

fjm_testkit::counting_allocator!();

#[derive(Debug)]
struct Viscous(f64);

impl fjm_plant::UserTerm for Viscous {
    fn eval(&self, ctx: &fjm_plant::EvalContext<'_>, joint: usize) -> f64 {
        -self.0 * fjm_plant::StateRef::split(ctx.x, ctx.reduction.len()).qd[joint]
    }
}

#[test]
fn hot_calls_do_not_allocate() {
    let p = planar2();
    let mut ws = PlantWorkspace::new(&p);
    let (x0, u) = p.equilibrium(&mut ws, &[0.3, -0.2]);
    let x_hat = vec![0.01; 8];
    let d = Disturbances::none(2)
        .with(
            Channel::LinkUncertainty,
            0,
            Term::sine(0.5, 0.3, 0.0) + Term::SignOfLinkAngle { c: 0.7 } + Term::ErrorNorm { c: 2.0, scale_motor_by_reduction: true },
        )
        .with(Channel::LinkDisturbance, 1, Term::StateNorm { c: 0.01 })
        .with(Channel::ActuatorFault, 0, Term::step(4.0, 4.0, 9.0))
        .with(Channel::MotorDisturbance, 1, Term::constant(0.001))
        // A user term (a `dyn UserTerm` call inside the right-hand side).
        .with(Channel::LinkDisturbance, 0, Term::custom("viscous", Viscous(0.2)));
    let dist = DisturbanceInputs::new(&d, Some(&x_hat));
    let mut xdot = vec![0.0; 8];
    let mut x = x0.clone();
    let mut rk = Rk4::new(8);
    let (mut im4, mut im3) = (SpringImex::new(&p, ARK436), SpringImex::new(&p, ARS443));
    let mut ws2 = PlantWorkspace::new(&p);

    let n = allocations(|| {
        p.derivatives(&mut ws, 5.0, &x0, &u, &DisturbanceInputs::NONE, &mut xdot);
        p.derivatives(&mut ws, 5.0, &x0, &u, &dist, &mut xdot);
        p.drift(&mut ws, &x0, &mut xdot);
        std::hint::black_box(p.energy(&mut ws, &x0));
        let mut f = |t: f64, x: &[f64], xd: &mut [f64]| p.derivatives(&mut ws, t, x, &u, &dist, xd);
        for k in 0..10 {
            rk.step(&mut f, k as f64 * 1e-4, 1e-4, &mut x).unwrap();
        }
        let mut g = |t: f64, x: &[f64], xd: &mut [f64]| p.derivatives(&mut ws2, t, x, &u, &dist, xd);
        for k in 0..10 {
            im4.step(&p, &mut g, k as f64 * 1e-3, 1e-3, &mut x).unwrap();
            im3.step(&p, &mut g, k as f64 * 1e-3, 1e-3, &mut x).unwrap();
        }
    });
    assert_eq!(n, 0, "hot calls allocated {n} times");
}

/// A plant whose rigid model has mimic joints (reduced coordinates, Cholesky forward dynamics).
#[test]
fn hot_calls_do_not_allocate_with_mimic_joints() {
    let rigid = fjm_dynamics::random::random_mimic_model(6, 3, fjm_dynamics::random::Topology::Chain, false);
    let n = rigid.nv();
    assert!(n < rigid.nb());
    let drive = fjm_plant::Drive::motor_torque(MotorTorqueDrive {
        rotor_inertia: 2e-5,
        gear_ratio: 100.0,
        stiffness: 2000.0,
        motor_damping: 2e-5,
        link_damping: 0.05,
    });
    let p = fjm_plant::FjmModel::new(rigid, vec![drive; n]).unwrap();
    let mut ws = PlantWorkspace::new(&p);
    let (x0, u) = p.equilibrium(&mut ws, &vec![0.2; n]);
    let mut xdot = vec![0.0; 4 * n];
    let mut x = x0.clone();
    let mut rk = Rk4::new(4 * n);
    let mut im = SpringImex::new(&p, ARK436);
    let mut ws2 = PlantWorkspace::new(&p);
    p.derivatives(&mut ws, 0.0, &x0, &u, &DisturbanceInputs::NONE, &mut xdot);
    // at the static equilibrium the link and motor accelerations vanish
    assert!(xdot.iter().all(|v| v.abs() < 1e-8), "{xdot:?}");
    let k = allocations(|| {
        p.derivatives(&mut ws, 0.0, &x0, &u, &DisturbanceInputs::NONE, &mut xdot);
        std::hint::black_box(p.energy(&mut ws, &x0));
        let mut f = |t: f64, x: &[f64], xd: &mut [f64]| p.derivatives(&mut ws, t, x, &u, &DisturbanceInputs::NONE, xd);
        for s in 0..10 {
            rk.step(&mut f, s as f64 * 1e-4, 1e-4, &mut x).unwrap();
        }
        let mut g = |t: f64, x: &[f64], xd: &mut [f64]| p.derivatives(&mut ws2, t, x, &u, &DisturbanceInputs::NONE, xd);
        for s in 0..10 {
            im.step(&p, &mut g, s as f64 * 1e-3, 1e-3, &mut x).unwrap();
        }
    });
    assert_eq!(k, 0, "hot calls allocated {k} times");
}
