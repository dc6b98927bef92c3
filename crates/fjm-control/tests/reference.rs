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
