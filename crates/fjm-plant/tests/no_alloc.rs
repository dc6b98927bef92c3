//! The hot calls do not allocate: `derivatives` (with and without disturbances), `drift`,
//! `energy` and an RK4 step, counted by fjm-testkit's allocator (this thread only).

mod common;

use common::planar2;
use fjm_plant::{Channel, DisturbanceInputs, Disturbances, PlantWorkspace, Rk4, Term};
use fjm_testkit::alloc::allocations;

fjm_testkit::counting_allocator!();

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
        .with(Channel::MotorDisturbance, 1, Term::constant(0.001));
    let dist = DisturbanceInputs::new(&d, Some(&x_hat));
    let mut xdot = vec![0.0; 8];
    let mut x = x0.clone();
    let mut rk = Rk4::new(8);

    let n = allocations(|| {
        p.derivatives(&mut ws, 5.0, &x0, &u, &DisturbanceInputs::NONE, &mut xdot);
        p.derivatives(&mut ws, 5.0, &x0, &u, &dist, &mut xdot);
        p.drift(&mut ws, &x0, &mut xdot);
        std::hint::black_box(p.energy(&mut ws, &x0));
        let mut f = |t: f64, x: &[f64], xd: &mut [f64]| p.derivatives(&mut ws, t, x, &u, &dist, xd);
        for k in 0..10 {
            rk.step(&mut f, k as f64 * 1e-4, 1e-4, &mut x).unwrap();
        }
    });
    assert_eq!(n, 0, "hot calls allocated {n} times");
}
