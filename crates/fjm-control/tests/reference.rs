//! The consistent motor reference: its derivatives against finite differences, and its
//! consistency with the plant (zero residual of the link equation and the plant's own
//! acceleration along the reference).

mod common;

use common::{drives, planar2, trajectory};
use fjm_control::{ConsistentReference, ExplicitReference, LinkTrajectory, Reference, Signal, Waypoint};
use fjm_plant::{FjmModel, PlantWorkspace};

fn sample(r: &mut dyn Reference, t: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut x, mut xd) = (vec![0.0; 4 * n], vec![0.0; 4 * n]);
    r.sample(t, &mut x, &mut xd);
    (x, xd)
}

fn check_derivative_by_fd(r: &mut dyn Reference, n: usize) {
    let h = 1e-5;
    for &t in &[0.3, 1.7, 4.2] {
        let (_, xdot) = sample(r, t, n);
        let (xp, _) = sample(r, t + h, n);
        let (xm, _) = sample(r, t - h, n);
        for k in 0..4 * n {
            let fd = (xp[k] - xm[k]) / (2.0 * h);
            assert!((fd - xdot[k]).abs() < 1e-6 * (1.0 + xdot[k].abs()), "t = {t}, component {k}: ẋ_des = {} vs FD {fd}", xdot[k]);
        }
    }
}

#[test]
fn consistent_reference_derivatives_match_finite_differences() {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let mut r = ConsistentReference::new(trajectory(), nominal.rigid(), nominal.reduction(), nominal.stiffness(), nominal.link_damping());
    check_derivative_by_fd(&mut r, 2);
}

#[test]
fn minimum_jerk_reference_derivatives_match_finite_differences() {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let traj = LinkTrajectory::MinimumJerk {
        waypoints: vec![
            Waypoint { t: 0.0, q: vec![0.0, 0.0] },
            Waypoint { t: 2.5, q: vec![0.8, -0.4] },
            Waypoint { t: 5.0, q: vec![-0.2, 0.6] },
        ],
    };
    traj.validate().unwrap();
    let mut r = ConsistentReference::new(traj, nominal.rigid(), nominal.reduction(), nominal.stiffness(), nominal.link_damping());
    check_derivative_by_fd(&mut r, 2);
}

#[test]
fn consistent_reference_is_a_solution_of_the_plant() {
    // Along x_des the plant's link acceleration (one ABA call) equals q̈_d: no input is needed
    // on the link side beyond what the spring delivers.
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    let mut r = ConsistentReference::new(trajectory(), nominal.rigid(), nominal.reduction(), nominal.stiffness(), nominal.link_damping());
    let mut ws = PlantWorkspace::new(&nominal);
    let mut f = vec![0.0; 8];
    for &t in &[0.0, 1.1, 3.3, 7.9] {
        let (x, xdot) = sample(&mut r, t, 2);
        nominal.drift(&mut ws, &x, &mut f);
        for i in 0..2 {
            assert!(
                (f[4 + i] - xdot[4 + i]).abs() < 1e-9 * (1.0 + xdot[4 + i].abs()),
                "t = {t}: link acceleration {} vs q̈_d {}",
                f[4 + i],
                xdot[4 + i]
            );
        }
    }
}

#[test]
fn waypoint_validation() {
    let bad = LinkTrajectory::MinimumJerk { waypoints: vec![Waypoint { t: 1.0, q: vec![0.0] }, Waypoint { t: 1.0, q: vec![1.0] }] };
    assert!(bad.validate().unwrap_err().contains("increase"));
    let bad = LinkTrajectory::MinimumJerk { waypoints: vec![Waypoint { t: 0.0, q: vec![0.0, 1.0] }, Waypoint { t: 1.0, q: vec![1.0] }] };
    assert!(bad.validate().is_err());
}

#[test]
fn explicit_reference_derivatives() {
    // The paper's (59) read as θm_d = 5 sin(0.3 t), α_d = 0 (docs/deviations.md §4): q_d = θm_d.
    let s = Signal::Sine { amplitude: 5.0, omega: 0.3, phase: 0.0, offset: 0.0 };
    let c = Signal::Cosine { amplitude: 1.5, omega: 0.3, phase: 0.0, offset: 0.0 };
    let mut r = ExplicitReference::new(vec![s.clone(), s, c.clone(), c]).unwrap();
    check_derivative_by_fd(&mut r, 1);
    assert!(ExplicitReference::new(vec![Signal::Constant { value: 0.0 }; 3]).is_err());
}

/// The consistent reference as it was computed before the f64 Taylor-mode RNEA: the RNEA on
/// second-order dual numbers in t, then the same drive formulas.
fn dual_number_reference(
    traj: &LinkTrajectory,
    rigid: &fjm_dynamics::Model<f64>,
    r: &[f64],
    ks: &[f64],
    bl: &[f64],
    t: f64,
) -> (Vec<f64>, Vec<f64>, Vec<[f64; 3]>) {
    use num_dual::Dual2_64;
    let n = rigid.nv();
    let model = rigid.cast::<Dual2_64>();
    let mut ws = fjm_dynamics::Workspace::new(&model);
    let d: Vec<[f64; 5]> = (0..n).map(|i| traj.eval_joint(i, t)).collect();
    let q: Vec<_> = d.iter().map(|d| Dual2_64::new(d[0], d[1], d[2])).collect();
    let qd: Vec<_> = d.iter().map(|d| Dual2_64::new(d[1], d[2], d[3])).collect();
    let qdd: Vec<_> = d.iter().map(|d| Dual2_64::new(d[2], d[3], d[4])).collect();
    let mut tau = vec![Dual2_64::new(0.0, 0.0, 0.0); n];
    fjm_dynamics::rnea(&model, &mut ws, &q, &qd, &qdd, &mut tau);
    let (mut x, mut xd, mut torque) = (vec![0.0; 4 * n], vec![0.0; 4 * n], vec![[0.0; 3]; n]);
    for i in 0..n {
        let tau = tau[i] + qd[i] * bl[i];
        torque[i] = [tau.re, tau.v1, tau.v2];
        let q = q[i];
        x[i] = q.re;
        x[n + i] = (q.re + tau.re / ks[i]) / r[i];
        x[2 * n + i] = q.v1;
        x[3 * n + i] = (q.v1 + tau.v1 / ks[i]) / r[i];
        xd[i] = q.v1;
        xd[n + i] = x[3 * n + i];
        xd[2 * n + i] = q.v2;
        xd[3 * n + i] = (q.v2 + tau.v2 / ks[i]) / r[i];
    }
    (x, xd, torque)
}

fn check_against_dual_numbers(name: &str, traj: LinkTrajectory, rigid: &fjm_dynamics::Model<f64>, r: &[f64], ks: &[f64], bl: &[f64]) {
    let n = rigid.nv();
    let mut reference = ConsistentReference::new(traj.clone(), rigid, r, ks, bl);
    for &t in &[0.0, 0.31, 1.7, 2.6, 4.2, 9.0] {
        let (x, xd) = sample(&mut reference, t, n);
        let (x0, xd0, torque0) = dual_number_reference(&traj, rigid, r, ks, bl, t);
        // `torque(i)`: τ_d + B_l q̇_d and its two derivatives, each order to 1e-12 of its largest entry.
        for order in 0..3 {
            let scale = torque0.iter().fold(1e-300f64, |m, v| m.max(v[order].abs()));
            for (i, want) in torque0.iter().enumerate() {
                let got = reference.torque(i)[order];
                assert!(
                    (got - want[order]).abs() <= 1e-12 * scale,
                    "{name} t = {t}: torque({i})[{order}] = {got} vs dual numbers {}",
                    want[order]
                );
            }
        }
        // Relative to the largest entry of each block ([q, θm, q̇, θ̇m] of x_des and ẋ_des).
        for (what, got, want) in [("x_des", &x, &x0), ("xdot_des", &xd, &xd0)] {
            for block in 0..4 {
                let (g, w) = (&got[block * n..(block + 1) * n], &want[block * n..(block + 1) * n]);
                let scale = w.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
                for k in 0..n {
                    assert!(
                        (g[k] - w[k]).abs() <= 1e-12 * scale,
                        "{name} t = {t}: {what}[{}] = {} vs dual numbers {}",
                        block * n + k,
                        g[k],
                        w[k]
                    );
                }
            }
        }
    }
}

#[test]
fn consistent_reference_equals_the_dual_number_rnea() {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    check_against_dual_numbers("planar2", trajectory(), nominal.rigid(), nominal.reduction(), nominal.stiffness(), nominal.link_damping());
    use fjm_dynamics::random::{random_mimic_model, random_model, Topology};
    let sines = |n: usize| LinkTrajectory::Signals {
        joints: (0..n)
            .map(|k| Signal::Sine { amplitude: 0.3 + 0.1 * k as f64, omega: 0.9 + 0.4 * k as f64, phase: 0.3 * k as f64, offset: 0.1 })
            .collect(),
    };
    let jerk = |n: usize| LinkTrajectory::MinimumJerk {
        waypoints: vec![
            Waypoint { t: 0.0, q: vec![0.0; n] },
            Waypoint { t: 2.0, q: (0..n).map(|k| 0.5 - 0.2 * k as f64).collect() },
            Waypoint { t: 5.0, q: (0..n).map(|k| -0.3 + 0.1 * k as f64).collect() },
        ],
    };
    for (name, m) in [
        ("chain7", random_model(7, 11, Topology::Chain, false)),
        ("tree9 with prismatic", random_model(9, 12, Topology::Tree, true)),
        ("mimic tree10", random_mimic_model(10, 13, Topology::Tree, true)),
    ] {
        let n = m.nv();
        let (r, ks, bl): (Vec<f64>, Vec<f64>, Vec<f64>) =
            ((0..n).map(|k| 0.01 + 0.002 * k as f64).collect(), (0..n).map(|k| 800.0 + 100.0 * k as f64).collect(), vec![0.07; n]);
        check_against_dual_numbers(&format!("{name}, sines"), sines(n), &m, &r, &ks, &bl);
        check_against_dual_numbers(&format!("{name}, minimum jerk"), jerk(n), &m, &r, &ks, &bl);
    }
}
