//! Linearization (finite differences and dual numbers) against closed forms, modes, and the
//! RK4 step rule.

mod common;

use common::{joint, planar2, rotflex_rigid, G, H, JARM, M};
use fjm_dynamics::random::SplitMix64;
use fjm_dynamics::{LinkInertia, ModelBuilder};
use fjm_plant::{
    linearize, linearize_exact, modal_analysis, rk4_stability_step, Drive, Eigenvalue, FjmModel, MotorTorqueDrive, PlantWorkspace, Rk4,
};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// The rotflex link with a geared motor drive (so that r ≠ 1 shows up in A).
fn geared_link() -> FjmModel {
    FjmModel::new(
        rotflex_rigid(),
        vec![Drive::motor_torque(MotorTorqueDrive {
            rotor_inertia: 2e-6,
            gear_ratio: 50.0,
            stiffness: 3.0,
            motor_damping: 1e-5,
            link_damping: 0.004,
        })],
    )
    .unwrap()
}

/// ∂f/∂x of the 1-link plant by hand: A (7) plus the link row of ∂Φ/∂x with
/// q̈ = (Ks(rθm − q) − b_l q̇ + m g h sin q)/Jarm.
fn analytic_jacobian(p: &FjmModel, x: &[f64]) -> DMatrix<f64> {
    let d = &p.drives()[0];
    let (r, ks, bl) = (d.reduction, d.stiffness, d.link_damping);
    let mut a = p.a_matrix();
    a[(2, 0)] = (-ks + M * G * H * x[0].cos()) / JARM;
    a[(2, 1)] = ks * r / JARM;
    a[(2, 2)] = -bl / JARM;
    a
}

#[test]
fn a_matrix_has_r_squared() {
    let p = geared_link();
    let a = p.a_matrix();
    let (r, ks, j) = (0.02, 3.0, 2e-6);
    assert!((a[(3, 0)] - r * ks / j).abs() < 1e-9);
    assert!((a[(3, 1)] + r * r * ks / j).abs() < 1e-9);
    assert!((a[(3, 3)] + 1e-5 / j).abs() < 1e-9);
    assert_eq!((a[(0, 2)], a[(1, 3)]), (1.0, 1.0));
    let b = p.b_matrix();
    assert_eq!(b.shape(), (4, 1));
    assert!((b[(3, 0)] - 1.0 / j).abs() < 1e-6);
    // f_nom = A x + Φ
    let mut ws = PlantWorkspace::new(&p);
    let x = [0.3, 14.0, -0.2, 5.0];
    let (mut f, mut ax, mut phi) = ([0.0; 4], [0.0; 4], [0.0; 4]);
    p.drift(&mut ws, &x, &mut f);
    p.linear_part(&x, &mut ax);
    p.phi(&mut ws, &x, &mut phi);
    for i in 0..4 {
        assert!((f[i] - ax[i] - phi[i]).abs() < 1e-9 * f[i].abs().max(1.0));
    }
    let ax2 = &a * nalgebra::DVector::from_row_slice(&x);
    for i in 0..4 {
        assert!((ax2[i] - ax[i]).abs() < 1e-9 * ax[i].abs().max(1.0));
    }
}

#[test]
fn finite_difference_jacobian_matches_analytic_one_link() {
    let p = geared_link();
    let mut rng = SplitMix64::new(11);
    for _ in 0..5 {
        let x = [rng.range(-1.0, 1.0), rng.range(-50.0, 50.0), rng.range(-2.0, 2.0), rng.range(-100.0, 100.0)];
        let u = [rng.range(-0.01, 0.01)];
        let exact = analytic_jacobian(&p, &x);
        let fd = linearize(&p, &x, &u);
        let dual = linearize_exact(&p, &x, &u);
        let scale = exact.abs().max();
        // Central differences: O(h²) truncation + O(ε/h) rounding with h ≈ ε^{1/3}|x|.
        assert!((&fd.a - &exact).abs().max() < 1e-6 * scale, "FD:\n{}\nanalytic:\n{exact}", fd.a);
        assert!((&dual.a - &exact).abs().max() < 1e-12 * scale, "dual:\n{}\nanalytic:\n{exact}", dual.a);
        assert!((&fd.b - p.b_matrix()).abs().max() < 1e-6 * p.b_matrix().abs().max());
        assert_eq!(dual.b, p.b_matrix());
    }
}

#[test]
fn finite_differences_agree_with_dual_numbers_on_two_links() {
    let p = planar2();
    let x = [0.3, -0.7, 30.5, -69.8, 0.4, -0.3, 35.0, -20.0];
    let u = [0.02, -0.01];
    let fd = linearize(&p, &x, &u);
    let ex = linearize_exact(&p, &x, &u);
    assert!((&fd.a - &ex.a).abs().max() < 1e-6 * ex.a.abs().max());
    assert!((&fd.b - &ex.b).abs().max() < 1e-6 * ex.b.abs().max());
    let mut f = [0.0; 8];
    let mut ws = PlantWorkspace::new(&p);
    p.derivatives(&mut ws, 0.0, &x, &u, &fjm_plant::DisturbanceInputs::NONE, &mut f);
    for (a, b) in ex.f.iter().zip(&f) {
        assert!((a - b).abs() < 1e-12 * b.abs().max(1.0));
    }
}

#[test]
fn damped_spring_mass_modes_match_closed_form() {
    // m ẍ + c ẋ + k x = 0: ω_n = √(k/m), ζ = c / (2√(km)).
    let (m, c, k) = (2.0, 0.8, 50.0);
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k / m, -c / m]);
    let modes = modal_analysis(&a).unwrap();
    assert_eq!(modes.modes.len(), 1);
    let mode = modes.modes[0];
    assert!(mode.oscillatory);
    assert!((mode.natural_frequency - (k / m).sqrt()).abs() < 1e-12);
    assert!((mode.damping_ratio.unwrap() - c / (2.0 * (k * m).sqrt())).abs() < 1e-12);
    let wd = (k / m).sqrt() * (1.0 - (c / (2.0 * (k * m).sqrt())).powi(2)).sqrt();
    assert!((mode.eigenvalue.im - wd).abs() < 1e-12 && (mode.eigenvalue.re + c / (2.0 * m)).abs() < 1e-12);
}

#[test]
fn two_inertia_spring_eigenvalues_match_closed_form() {
    // A link of inertia I about a vertical axis (no gravity torque), spring Ks to a rotor J
    // through r, no damping: eigenvalues {0, 0, ±iω}, ω² = Ks (1/I + r²/J).
    let inertia = 0.05;
    let mut b = ModelBuilder::new();
    b.add_link("base", None).unwrap();
    b.add_link(
        "disk",
        Some(LinkInertia { mass: 1.0, com: Vector3::zeros(), inertia: Matrix3::from_diagonal(&Vector3::new(0.03, 0.03, inertia)) }),
    )
    .unwrap();
    b.add_joint(joint("j", "base", "disk", Vector3::zeros(), Vector3::z())).unwrap();
    let (jr, n, ks) = (1e-4, 20.0, 300.0);
    let p = FjmModel::new(
        b.build().unwrap(),
        vec![Drive::motor_torque(MotorTorqueDrive {
            rotor_inertia: jr,
            gear_ratio: n,
            stiffness: ks,
            motor_damping: 0.0,
            link_damping: 0.0,
        })],
    )
    .unwrap();
    let lin = linearize_exact(&p, &[0.0; 4], &[0.0]);
    let modes = lin.modes().unwrap();
    let omega = (ks * (1.0 / inertia + 1.0 / (n * n * jr))).sqrt();
    let osc: Vec<_> = modes.modes.iter().filter(|m| m.oscillatory).collect();
    assert_eq!(osc.len(), 1);
    assert!((osc[0].natural_frequency - omega).abs() < 1e-9 * omega);
    assert!(osc[0].damping_ratio.unwrap().abs() < 1e-9);
    let zero: Vec<_> = modes.modes.iter().filter(|m| m.damping_ratio.is_none()).collect();
    assert_eq!(zero.len(), 2, "{:?}", modes.modes);
    assert!((modes.max_abs - omega).abs() < 1e-9 * omega);
    // Undamped: the limit is the imaginary-axis bound 2√2/ω.
    assert!((modes.rk4_stability_limit - 2.0 * 2f64.sqrt() / omega).abs() < 1e-9 / omega);
}

#[test]
fn rk4_stability_boundaries() {
    let real = rk4_stability_step(Eigenvalue { re: -10.0, im: 0.0 });
    assert!((real * 10.0 - 2.785293563405).abs() < 1e-9, "{}", real * 10.0);
    let imag = rk4_stability_step(Eigenvalue { re: 0.0, im: 10.0 });
    assert!((imag * 10.0 - 2.0 * 2f64.sqrt()).abs() < 1e-9, "{}", imag * 10.0);
}

#[test]
fn recommended_step_is_stable_and_the_limit_is_sharp() {
    // The linearized planar2 at its stable (hanging) equilibrium: RK4 on δẋ = A δx at the
    // recommended step decays; at 1.05 × the stability limit it grows.
    let p = planar2();
    let mut ws = PlantWorkspace::new(&p);
    let (x, u) = p.equilibrium(&mut ws, &[-std::f64::consts::FRAC_PI_2, 0.0]);
    let lin = linearize_exact(&p, &x, &u);
    let modes = lin.modes().unwrap();
    assert!((modes.recommended_rk4_step - 0.5 * modes.rk4_stability_limit).abs() < 1e-18);
    let a = lin.a.clone();
    let run = |h: f64| {
        let mut f = |_t: f64, y: &[f64], yd: &mut [f64]| {
            let v = &a * nalgebra::DVector::from_row_slice(y);
            yd.copy_from_slice(v.as_slice());
        };
        let mut y = vec![1e-3; 8];
        let mut rk = Rk4::new(8);
        for k in 0..20_000 {
            if rk.step(&mut f, k as f64 * h, h, &mut y).is_err() {
                return f64::INFINITY;
            }
        }
        y.iter().map(|v| v * v).sum::<f64>().sqrt()
    };
    assert!(modes.eigenvalues.iter().all(|l| l.re < 0.0));
    assert!(run(modes.recommended_rk4_step) < 1e-3);
    assert!(run(1.05 * modes.rk4_stability_limit) > 1.0);
}
