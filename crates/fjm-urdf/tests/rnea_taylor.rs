//! The shipped robots (robots/planar2, robots/panda, robots/ur5): the f64 Taylor-mode RNEA
//! (`τ, τ̇, τ̈`) against the RNEA on second-order dual numbers in t, to 1e-12 relative.

use fjm_dynamics::random::SplitMix64;
use fjm_dynamics::{rnea, rnea_time_derivatives, Model, TaylorWorkspace, Workspace};
use fjm_testkit::fixtures::robot_urdf;
use num_dual::Dual2_64;

fn check(name: &str) {
    let robot = fjm_urdf::load_urdf(&robot_urdf(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let model: &Model<f64> = &robot.model;
    let n = model.nv();
    let md = model.cast::<Dual2_64>();
    let (mut ws, mut wsd) = (TaylorWorkspace::new(model), Workspace::new(&md));
    let mut rng = SplitMix64::new(n as u64);
    for _ in 0..50 {
        let jets: Vec<[f64; 5]> = (0..n)
            .map(|_| [rng.range(-3.0, 3.0), rng.range(-2.0, 2.0), rng.range(-5.0, 5.0), rng.range(-20.0, 20.0), rng.range(-50.0, 50.0)])
            .collect();
        let mut tau = vec![[0.0; 3]; n];
        rnea_time_derivatives(model, &mut ws, &jets, &mut tau);
        let q: Vec<_> = jets.iter().map(|d| Dual2_64::new(d[0], d[1], d[2])).collect();
        let qd: Vec<_> = jets.iter().map(|d| Dual2_64::new(d[1], d[2], d[3])).collect();
        let qdd: Vec<_> = jets.iter().map(|d| Dual2_64::new(d[2], d[3], d[4])).collect();
        let mut want = vec![Dual2_64::new(0.0, 0.0, 0.0); n];
        rnea(&md, &mut wsd, &q, &qd, &qdd, &mut want);
        let want: Vec<[f64; 3]> = want.iter().map(|t| [t.re, t.v1, t.v2]).collect();
        for k in 0..3 {
            let scale = want.iter().fold(1e-300f64, |m, t| m.max(t[k].abs()));
            for i in 0..n {
                assert!(
                    (tau[i][k] - want[i][k]).abs() <= 1e-12 * scale,
                    "{name}: joint {i}, derivative {k}: {} vs dual numbers {}",
                    tau[i][k],
                    want[i][k]
                );
            }
        }
    }
}

#[test]
fn planar2_matches_the_dual_number_rnea() {
    check("planar2");
}

#[test]
fn panda_matches_the_dual_number_rnea() {
    check("panda");
}

#[test]
fn ur5_matches_the_dual_number_rnea() {
    check("ur5");
}
