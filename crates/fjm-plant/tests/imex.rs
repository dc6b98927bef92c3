//! The spring-implicit IMEX step ([`SpringImex`], docs/integrators.md) against RK4 at a small
//! step: equilibrium, energy, accuracy and its order.

mod common;

use common::planar2;
use fjm_plant::state::StateMut;
use fjm_plant::{DisturbanceInputs, Drive, FjmModel, ImexTableau, MotorTorqueDrive, PlantWorkspace, Rk4, SpringImex, ARK436, ARS443};

/// `x(T)` from `x0` under the constant input `u`: `steps` IMEX steps (or RK4 steps when `rk4`).
fn run(p: &FjmModel, x0: &[f64], u: &[f64], t_end: f64, steps: usize, imex: Option<ImexTableau>) -> Vec<f64> {
    let mut ws = PlantWorkspace::new(p);
    let mut f = |t: f64, x: &[f64], xd: &mut [f64]| p.derivatives(&mut ws, t, x, u, &DisturbanceInputs::NONE, xd);
    let h = t_end / steps as f64;
    let mut x = x0.to_vec();
    let (mut rk, mut im) = (Rk4::new(p.nx()), SpringImex::new(p, imex.unwrap_or(ARK436)));
    for k in 0..steps {
        let t = k as f64 * h;
        if imex.is_none() {
            rk.step(&mut f, t, h, &mut x).unwrap();
        } else {
            im.step(p, &mut f, t, h, &mut x).unwrap();
        }
    }
    x
}

fn link_error(p: &FjmModel, a: &[f64], b: &[f64]) -> f64 {
    (0..p.n()).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

/// A state away from equilibrium: offsets in q and θm, some velocity.
fn start(p: &FjmModel) -> (Vec<f64>, Vec<f64>) {
    let mut ws = PlantWorkspace::new(p);
    let (mut x, u) = p.equilibrium(&mut ws, &[0.3, -0.2]);
    let s = StateMut::split(&mut x, p.n());
    s.q[0] += 0.02;
    s.theta[1] -= 0.5;
    s.qd[0] += 0.3;
    (x, u)
}

#[test]
fn equilibrium_is_a_fixed_point_at_any_step() {
    let p = planar2();
    let mut ws = PlantWorkspace::new(&p);
    let (x0, u) = p.equilibrium(&mut ws, &[0.3, -0.2]);
    for tb in [ARK436, ARS443] {
        for h in [1e-4, 1e-3, 1e-2] {
            let x = run(&p, &x0, &u, 20.0 * h, 20, Some(tb));
            let drift = x.iter().zip(&x0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(drift < 1e-10, "{} h = {h}: drift {drift:e}", tb.name);
        }
    }
}

#[test]
fn matches_rk4_at_a_small_step_with_the_order_of_the_pair() {
    let p = planar2();
    let (x0, u) = start(&p);
    let t_end = 0.5;
    let reference = run(&p, &x0, &u, t_end, 50_000, None);
    for tb in [ARK436, ARS443] {
        let errs: Vec<f64> = [500, 1000, 2000].iter().map(|&s| link_error(&p, &run(&p, &x0, &u, t_end, s, Some(tb)), &reference)).collect();
        eprintln!("{}: link error vs RK4 1e-5 s at h = 1e-3, 5e-4, 2.5e-4 s: {errs:?}", tb.name);
        assert!(errs[2] < 1e-6, "{} at 2.5e-4 s is {:e} rad from RK4 at 1e-5 s", tb.name, errs[2]);
        for w in errs.windows(2) {
            let rate = (w[0] / w[1]).log2();
            assert!(rate > tb.order as f64 - 0.5, "{}: observed order {rate:.2} (errors {errs:?})", tb.name);
        }
    }
}

#[test]
fn energy_without_damping_drifts_little_and_never_grows() {
    let rigid = fjm_testkit::models::planar2_rigid();
    let d = Drive::motor_torque(MotorTorqueDrive {
        rotor_inertia: 2e-5,
        gear_ratio: 100.0,
        stiffness: 2000.0,
        motor_damping: 0.0,
        link_damping: 0.0,
    });
    let p = FjmModel::new(rigid, vec![d.clone(), d]).unwrap();
    let (x0, _) = start(&p);
    let u = vec![0.0; 2];
    let mut ws = PlantWorkspace::new(&p);
    let e0 = p.energy(&mut ws, &x0);
    for tb in [ARK436, ARS443] {
        // A step that resolves the spring modes: nearly conservative.
        let x = run(&p, &x0, &u, 0.5, 5000, Some(tb));
        let e1 = p.energy(&mut ws, &x);
        eprintln!("{}: energy {e0} -> {e1} (h = 1e-4 s, 0.5 s)", tb.name);
        assert!(((e1 - e0) / e0).abs() < 1e-6, "{}: relative energy drift {:e}", tb.name, (e1 - e0) / e0);
        // A step far beyond RK4's limit: stable, the energy does not grow.
        let x = run(&p, &x0, &u, 2.0, 200, Some(tb));
        let e2 = p.energy(&mut ws, &x);
        eprintln!("{}: energy {e0} -> {e2} (h = 1e-2 s, 2 s)", tb.name);
        assert!(e2.is_finite() && e2 <= e0 * (1.0 + 1e-9), "{}: energy grew from {e0} to {e2}", tb.name);
    }
}
