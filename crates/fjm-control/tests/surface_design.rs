//! The surface helper places the requested poles with gravity included, the pole limit holds
//! on the coupled zero dynamics, and the sampled-data check tells a diverging design from a
//! working one.

mod common;

use common::{drives, planar2};
use fjm_control::{
    coupled_zero_dynamics, design_surface, link_rows, numerical_law, sampled_loop_check, Controller, PdConfig, PdGravity, Rafsmc,
    RafsmcConfig, ReferenceSample, SurfaceSpec, Verdict,
};
use fjm_dynamics::LinkInertia;
use fjm_plant::{Drive, FjmModel, MotorTorqueDrive, PlantWorkspace};
use nalgebra::{Complex, Matrix3, Vector3};

/// One link swinging in a vertical plane (gravity acts: at q ≠ 0 the gravity stiffness is
/// m g h cos q), a soft geared drive.
fn pendulum() -> FjmModel {
    let (m, l) = (0.8, 0.3);
    let rigid = common::one_link(LinkInertia {
        mass: m,
        com: Vector3::new(0.0, l / 2.0, 0.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(m * l * l / 12.0, 1e-6, m * l * l / 12.0)),
    });
    FjmModel::new(
        rigid,
        vec![Drive::motor_torque(MotorTorqueDrive {
            rotor_inertia: 1e-5,
            gear_ratio: 50.0,
            stiffness: 5.0,
            motor_damping: 1e-5,
            link_damping: 0.01,
        })],
    )
    .unwrap()
}

fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    v
}

#[test]
fn requested_poles_are_placed_with_gravity_included() {
    let model = pendulum();
    let q = [0.4];
    let want = vec![Complex::new(-20.0, 0.0), Complex::new(-6.0, 16.0), Complex::new(-6.0, -16.0)];
    let spec = SurfaceSpec::Poles { poles: want.iter().map(|p| [p.re, p.im]).collect() };
    let cfg = RafsmcConfig { surface: spec.clone(), ..Default::default() };
    let ctrl = Rafsmc::for_period(cfg, model.clone(), &q, 1e-4, &[]).unwrap();
    // The full linearization of the plant at the equilibrium (exact Jacobians, gravity in it).
    let rep = ctrl.smooth_loop_report(&q).unwrap();
    let got = sorted(rep.zero_dynamics.clone());
    let want = sorted(want);
    assert_eq!(got.len(), 3);
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).norm() <= 1e-6 * w.norm(), "placed {got:?}, wanted {want:?}");
    }
    // Gravity matters here: a design that ignored it (a = Ks/D only) would miss by far more.
    let (aqq, aqm, _) = link_rows(&model, &q);
    let gravity_stiffness = -aqq[(0, 0)] - aqm[(0, 0)];
    assert!(gravity_stiffness.abs() > 0.05 * aqm[(0, 0)], "the test must exercise gravity: {gravity_stiffness} vs {}", aqm[(0, 0)]);
}

#[test]
fn the_pole_limit_holds_on_the_coupled_zero_dynamics() {
    let model = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let q = [0.3, -0.2];
    let along = vec![vec![0.8, 0.5], vec![-0.4, 1.2]];
    for rate in [2000.0, 500.0] {
        let ts = 1.0 / rate;
        let d = design_surface(&SurfaceSpec::default(), &model, &q, Some(ts), &along).unwrap();
        assert!(d.limited.iter().any(|&l| l), "at {rate} Hz some joint must be limited");
        let diag: [Vec<f64>; 4] = std::array::from_fn(|k| (0..2).map(|i| d.c[(i, k * 2 + i)]).collect());
        for qq in std::iter::once(q.to_vec()).chain(along.iter().cloned()) {
            let zd = coupled_zero_dynamics(&link_rows(&model, &qq), &diag).unwrap();
            let fastest = zd.iter().map(|l| l.norm()).fold(0.0, f64::max);
            assert!(fastest * ts <= fjm_control::DEFAULT_POLE_LIMIT * (1.0 + 1e-9), "{rate} Hz at {qq:?}: |λ| Ts = {}", fastest * ts);
            assert!(zd.iter().all(|l| l.re < 0.0), "{rate} Hz at {qq:?}: {zd:?}");
        }
    }
    // Without a period there is no limit: κ ω_i itself.
    let d = design_surface(&SurfaceSpec::default(), &model, &q, None, &[]).unwrap();
    assert!(d.limited.iter().all(|&l| !l));
    for (p, w) in d.poles.iter().zip(&d.joint_frequency) {
        assert!((p[0].norm() - 2.5 * w).abs() <= 1e-12 * w);
    }
}

fn check(ctrl: &mut dyn Controller, model: &FjmModel, q: &[f64], ts: f64) -> Verdict {
    let mut ws = PlantWorkspace::new(model);
    let (x_eq, _) = model.equilibrium(&mut ws, q);
    let zeros = vec![0.0; x_eq.len()];
    let law = ctrl.linear_law(&x_eq, &ReferenceSample { x_des: &x_eq, xdot_des: &zeros });
    sampled_loop_check(model, &law, &x_eq, ts).unwrap().verdict
}

#[test]
fn sampled_check_separates_rates_and_matches_the_numerical_law() {
    let model = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let q = [0.3, -0.2];
    // κ = 25 without a limit: zero-dynamics poles near 4000 rad/s; fine at 100 kHz, not at 2 kHz.
    let fast = RafsmcConfig { surface: SurfaceSpec::Scaled { kappa: 25.0, pole_limit: f64::INFINITY }, ..Default::default() };
    let mut at_100k = Rafsmc::for_period(fast.clone(), model.clone(), &q, 1e-5, &[]).unwrap();
    assert_eq!(check(&mut at_100k, &model, &q, 1e-5), Verdict::Stable);
    let mut at_2k = Rafsmc::for_period(fast, model.clone(), &q, 5e-4, &[]).unwrap();
    assert_ne!(check(&mut at_2k, &model, &q, 5e-4), Verdict::Stable);
    // The default design at 2 kHz respects the rate.
    let mut default = Rafsmc::for_period(RafsmcConfig::default(), model.clone(), &q, 5e-4, &[]).unwrap();
    assert_eq!(check(&mut default, &model, &q, 5e-4), Verdict::Stable);
    // A stateless baseline through the numerical default of `linear_law`: PD at a sane rate.
    let mut pd = PdGravity::new(PdConfig::default(), model.clone(), &q).unwrap();
    assert_eq!(check(&mut pd, &model, &q, 1e-4), Verdict::Stable);
    let mut ws = PlantWorkspace::new(&model);
    let (x_eq, _) = model.equilibrium(&mut ws, &q);
    let zeros = vec![0.0; x_eq.len()];
    let law = numerical_law(&mut pd, &x_eq, &ReferenceSample { x_des: &x_eq, xdot_des: &zeros });
    assert_eq!(law.du_dx.shape(), (2, 8));
    assert!(law.du_dx.iter().all(|v| v.is_finite()) && law.du_dx.norm() > 0.0);
}
