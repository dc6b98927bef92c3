//! Physics checks of the FJM plant: energy conservation, static equilibrium, the rotor
//! inertia kept out of D(q), and the stiff-spring limit (MuJoCo's armature equivalence).

mod common;

use common::{planar2, planar2_rigid};
use fjm_dynamics::random::SplitMix64;
use fjm_dynamics::{bias, crba, Workspace};
use fjm_plant::{DisturbanceInputs, Drive, FjmModel, MotorTorqueDrive, PlantWorkspace, Rk4};
use nalgebra::{DMatrix, DVector};

fn undamped_2link() -> FjmModel {
    // N = 5, J = 1e-3, Ks = 200: fastest mode ω ≈ √(Ks (1/D + 1/(N²J))) ≈ 100 rad/s.
    let d = Drive::motor_torque(MotorTorqueDrive {
        rotor_inertia: 1e-3,
        gear_ratio: 5.0,
        stiffness: 200.0,
        motor_damping: 0.0,
        link_damping: 0.0,
    });
    FjmModel::new(planar2_rigid(), vec![d.clone(), d]).unwrap()
}

#[test]
fn energy_is_conserved_without_damping_input_or_disturbance() {
    let p = undamped_2link();
    let mut ws = PlantWorkspace::new(&p);
    let mut x = vec![0.3, -0.5, 1.5 + 0.02, -2.5 - 0.01, 0.5, -0.3, 2.0, 1.0];
    let u = [0.0, 0.0];
    let e0 = p.energy(&mut ws, &x);
    let mut rk = Rk4::new(p.nx());
    let h = 1e-4;
    let mut worst: f64 = 0.0;
    let mut f = |t: f64, x: &[f64], xd: &mut [f64]| p.derivatives(&mut ws, t, x, &u, &DisturbanceInputs::NONE, xd);
    for k in 0..100_000 {
        rk.step(&mut f, k as f64 * h, h, &mut x).unwrap();
        if k % 100 == 99 {
            let mut ws2 = PlantWorkspace::new(&p);
            worst = worst.max(((p.energy(&mut ws2, &x) - e0) / e0.abs()).abs());
        }
    }
    assert!(worst < 1e-8, "relative energy drift {worst:e} over 10 s");
}

#[test]
fn energy_rate_equals_power_of_input_and_dampings() {
    // dE/dt = U·θ̇m (torque input) − B θ̇m² − b_l q̇²: checked by a central difference along ẋ.
    let p = planar2();
    let (nn, b, bl) = (1.0 / p.reduction()[0], p.motor_damping(), p.link_damping());
    let mut ws = PlantWorkspace::new(&p);
    let mut rng = SplitMix64::new(7);
    for _ in 0..5 {
        let x: Vec<f64> = (0..8).map(|k| if k < 4 { rng.range(-1.0, 1.0) } else { rng.range(-2.0, 2.0) }).collect();
        let mut x = x;
        // θm = N (q + δ) with a small deflection δ (keeps the central difference accurate).
        x[2] = nn * (x[0] + 0.01 * x[2]);
        x[3] = nn * (x[1] + 0.01 * x[3]);
        let u = [rng.range(-0.2, 0.2), rng.range(-0.2, 0.2)];
        let mut xd = vec![0.0; 8];
        p.derivatives(&mut ws, 0.0, &x, &u, &DisturbanceInputs::NONE, &mut xd);
        let eps = 1e-6;
        let xp: Vec<f64> = x.iter().zip(&xd).map(|(a, b)| a + eps * b).collect();
        let xm: Vec<f64> = x.iter().zip(&xd).map(|(a, b)| a - eps * b).collect();
        let de = (p.energy(&mut ws, &xp) - p.energy(&mut ws, &xm)) / (2.0 * eps);
        let power: f64 = (0..2).map(|i| u[i] * x[6 + i] - b[i] * x[6 + i] * x[6 + i] - bl[i] * x[4 + i] * x[4 + i]).sum();
        assert!((de - power).abs() < 1e-5 * (1.0 + power.abs()), "dE/dt {de} vs power {power}");
    }
}

#[test]
fn static_equilibrium_stays_put() {
    let p = planar2();
    let mut ws = PlantWorkspace::new(&p);
    let (x_star, u_star) = p.equilibrium(&mut ws, &[0.4, -0.7]);
    // θm* = N (q + g/Ks), U* = g/N for torque input (N, Ks read from the plant).
    let mut g = [0.0; 2];
    fjm_dynamics::gravity(p.rigid(), &mut Workspace::new(p.rigid()), &[0.4, -0.7], &mut g);
    for i in 0..2 {
        let (nn, ks) = (1.0 / p.reduction()[i], p.stiffness()[i]);
        assert!((x_star[2 + i] - nn * (x_star[i] + g[i] / ks)).abs() < 1e-10);
        assert!((u_star[i] - g[i] / nn).abs() < 1e-14);
    }
    let mut x = x_star.clone();
    let mut rk = Rk4::new(8);
    let mut f = |t: f64, x: &[f64], xd: &mut [f64]| p.derivatives(&mut ws, t, x, &u_star, &DisturbanceInputs::NONE, xd);
    let h = 1e-4;
    for k in 0..20_000 {
        rk.step(&mut f, k as f64 * h, h, &mut x).unwrap();
    }
    let err = x.iter().zip(&x_star).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    assert!(err < 1e-9, "‖x(2 s) − x*‖ = {err:e}");
}

#[test]
fn rotor_inertia_never_enters_the_mass_matrix() {
    let rigid = planar2_rigid();
    let q = [0.3, 1.1];
    let mut d0 = DMatrix::zeros(2, 2);
    crba(&rigid, &mut Workspace::new(&rigid), &q, &mut d0);
    let p = planar2();
    let mut d1 = DMatrix::zeros(2, 2);
    crba(p.rigid(), &mut Workspace::new(p.rigid()), &q, &mut d1);
    assert_eq!(d0, d1);
    // Link acceleration under a given spring torque does not depend on J.
    let heavy = p.with_drives(p.drives().iter().map(|d| Drive { rotor_inertia: 100.0 * d.rotor_inertia, ..d.clone() }).collect()).unwrap();
    let x = [0.3, 1.1, 30.2, 110.3, 0.5, -0.4, 50.0, -40.0];
    let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
    p.drift(&mut PlantWorkspace::new(&p), &x, &mut a);
    heavy.drift(&mut PlantWorkspace::new(&heavy), &x, &mut b);
    assert_eq!(a[4..6], b[4..6]);
    assert!((a[6] - 100.0 * b[6]).abs() < 1e-9 * a[6].abs());
}

/// Rigid robot with reflected rotor inertia and damping (the stiff limit of the FJM):
/// (D + N²J) q̈ + C q̇ + g = N U − (N² B + b_l) q̇.
fn rigid_reference(p: &FjmModel, q0: &[f64], u: &dyn Fn(f64, &mut [f64]), t_end: f64, h: f64) -> Vec<f64> {
    let n = p.n();
    let rigid = p.rigid();
    let mut ws = Workspace::new(rigid);
    let mut dm = DMatrix::zeros(n, n);
    let mut c = vec![0.0; n];
    let mut ub = vec![0.0; n];
    let mut f = |t: f64, y: &[f64], yd: &mut [f64]| {
        let (q, qd) = y.split_at(n);
        crba(rigid, &mut ws, q, &mut dm);
        bias(rigid, &mut ws, q, qd, &mut c);
        u(t, &mut ub);
        let mut rhs = DVector::zeros(n);
        for (i, d) in p.drives().iter().enumerate() {
            let nn = 1.0 / d.reduction;
            dm[(i, i)] += d.reflected_inertia();
            rhs[i] = nn * ub[i] - (nn * nn * d.motor_damping + d.link_damping) * qd[i] - c[i];
        }
        let qdd = dm.clone().lu().solve(&rhs).unwrap();
        yd[..n].copy_from_slice(qd);
        yd[n..].copy_from_slice(qdd.as_slice());
    };
    let mut y = [q0.to_vec(), vec![0.0; n]].concat();
    let mut rk = Rk4::new(2 * n);
    let steps = (t_end / h).round() as usize;
    for k in 0..steps {
        rk.step(&mut f, k as f64 * h, h, &mut y).unwrap();
    }
    y[..n].to_vec()
}

#[test]
fn stiff_limit_approaches_rigid_robot_with_reflected_inertia() {
    let q0 = [0.2, -0.3];
    let t_end = 0.4;
    let base = Drive::motor_torque(MotorTorqueDrive {
        rotor_inertia: 1e-3,
        gear_ratio: 10.0,
        stiffness: 1.0,
        motor_damping: 1e-3,
        link_damping: 0.05,
    });
    let rigid = planar2_rigid();
    // Torque input: hold the initial configuration's equilibrium torque plus a smooth push.
    let mut g0 = [0.0; 2];
    fjm_dynamics::gravity(&rigid, &mut Workspace::new(&rigid), &q0, &mut g0);
    let u = move |t: f64, out: &mut [f64]| {
        out[0] = g0[0] / 10.0 + 0.5 * (1.0 - (3.0 * t).cos());
        out[1] = g0[1] / 10.0 - 0.3 * (1.0 - (5.0 * t).cos());
    };
    let p0 = FjmModel::new(rigid.clone(), vec![base.clone(), base.clone()]).unwrap();
    let reference = rigid_reference(&p0, &q0, &u, t_end, 1e-5);
    let mut errors = Vec::new();
    for ks in [1e4, 1e6, 1e8] {
        let d = Drive { stiffness: ks, ..base.clone() };
        let p = FjmModel::new(rigid.clone(), vec![d.clone(), d]).unwrap();
        let mut ws = PlantWorkspace::new(&p);
        // Start at the flexible equilibrium of q0 (consistent motor angles, at rest).
        let (mut x, _) = p.equilibrium(&mut ws, &q0);
        // Fastest mode ω² ≈ Ks (1/D + 1/(N²J)): keep h ω ≈ 0.2.
        let omega = (ks * (1.0 / 0.05 + 1.0 / 0.1)).sqrt();
        let h = (0.2 / omega).min(1e-4);
        let steps = (t_end / h).ceil() as usize;
        let h = t_end / steps as f64;
        let mut rk = Rk4::new(8);
        let mut ub = [0.0; 2];
        let mut f = |t: f64, x: &[f64], xd: &mut [f64]| {
            u(t, &mut ub);
            p.derivatives(&mut ws, t, x, &ub, &DisturbanceInputs::NONE, xd);
        };
        for k in 0..steps {
            rk.step(&mut f, k as f64 * h, h, &mut x).unwrap();
        }
        let e = ((x[0] - reference[0]).powi(2) + (x[1] - reference[1]).powi(2)).sqrt();
        errors.push(e);
    }
    // Measured: 1.36e-4, 1.36e-6, 1.36e-8 — the error is O(1/Ks).
    assert!(errors[1] < 0.02 * errors[0] && errors[2] < 0.02 * errors[1], "errors do not decrease like 1/Ks: {errors:?}");
    assert!(errors[2] < 1e-7, "Ks = 1e8 still {:e} from the rigid robot", errors[2]);
}
