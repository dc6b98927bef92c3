//! The test robots built in code are the shipped robots: planar2 against
//! `robots/planar2/planar2.urdf` and `planar2.drives.toml`, the rotflex link against
//! `robots/rotflex/rotflex.urdf`, at seeded random configurations.

use fjm_dynamics::random::SplitMix64;
use fjm_dynamics::{crba, gravity, Model, Workspace};
use fjm_plant::{load_drive_file, DriveHint};
use fjm_testkit::fixtures::{robot_drives, robot_urdf};
use fjm_testkit::models::{planar2, planar2_rigid, planar2_scaled, rod_chain, rotflex_rigid};
use fjm_testkit::tol::ulps;
use nalgebra::DMatrix;

/// D(q) and g(q) of `a` and `b` agree to 64 ulps of their size at 20 random configurations
/// (the same rods expressed through a URDF's origins and a merged fixed frame).
fn same_dynamics(a: &Model<f64>, b: &Model<f64>, what: &str) {
    let n = a.nv();
    assert_eq!(b.nv(), n, "{what}: nv");
    assert_eq!(a.joint_names(), b.joint_names(), "{what}: joint names");
    let (mut wa, mut wb) = (Workspace::new(a), Workspace::new(b));
    let mut rng = SplitMix64::new(3);
    for _ in 0..20 {
        let q: Vec<f64> = (0..n).map(|_| rng.range(-3.0, 3.0)).collect();
        let (mut da, mut db) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        crba(a, &mut wa, &q, &mut da);
        crba(b, &mut wb, &q, &mut db);
        assert!((&da - &db).norm() <= ulps(64.0, da.norm()), "{what}: D differs at {q:?}");
        let (mut ga, mut gb) = (vec![0.0; n], vec![0.0; n]);
        gravity(a, &mut wa, &q, &mut ga);
        gravity(b, &mut wb, &q, &mut gb);
        for i in 0..n {
            assert!((ga[i] - gb[i]).abs() <= ulps(64.0, ga[i].abs()), "{what}: g[{i}] {} vs {}", ga[i], gb[i]);
        }
    }
}

#[test]
fn planar2_is_the_shipped_robot() {
    let robot = fjm_urdf::load_urdf(&robot_urdf("planar2")).expect("planar2.urdf");
    same_dynamics(&planar2_rigid(), &robot.model, "planar2");
    let hints: Vec<DriveHint> = robot
        .drive_hints
        .iter()
        .map(|h| DriveHint { joint: h.joint.clone(), rotor_inertia: h.rotor_inertia, gear_ratio: h.gear_ratio, effort: h.effort })
        .collect();
    let shipped = load_drive_file(robot_drives("planar2"), robot.model.joint_names(), &hints).expect("planar2.drives.toml");
    let p = planar2();
    assert_eq!(p.drives().len(), shipped.len());
    for (ours, file) in p.drives().iter().zip(&shipped) {
        assert_eq!(ours.rotor_inertia, file.rotor_inertia);
        assert_eq!(ours.reduction, file.reduction);
        assert_eq!(ours.stiffness, file.stiffness);
        assert_eq!(ours.motor_damping, file.motor_damping);
        assert_eq!(ours.link_damping, file.link_damping);
        assert_eq!(ours.back_emf_damping, file.back_emf_damping);
        assert_eq!(ours.input_gain, file.input_gain);
        assert_eq!(ours.input_limit, file.input_limit);
    }
}

#[test]
fn rotflex_link_is_the_shipped_robot() {
    let robot = fjm_urdf::load_urdf(&robot_urdf("rotflex")).expect("rotflex.urdf");
    let ours = rotflex_rigid();
    // Joint names may differ between the code model and the URDF; compare the dynamics only.
    let mut w1 = Workspace::new(&ours);
    let mut w2 = Workspace::new(&robot.model);
    for q in [-2.0, -0.3, 0.0, 0.7, 2.5] {
        let (mut d1, mut d2) = (DMatrix::zeros(1, 1), DMatrix::zeros(1, 1));
        crba(&ours, &mut w1, &[q], &mut d1);
        crba(&robot.model, &mut w2, &[q], &mut d2);
        assert!((d1[(0, 0)] - d2[(0, 0)]).abs() <= ulps(64.0, d1[(0, 0)]), "D at {q}: {} vs {}", d1[(0, 0)], d2[(0, 0)]);
        let (mut g1, mut g2) = ([0.0], [0.0]);
        gravity(&ours, &mut w1, &[q], &mut g1);
        gravity(&robot.model, &mut w2, &[q], &mut g2);
        assert!((g1[0] - g2[0]).abs() <= ulps(64.0, g1[0].abs()), "g at {q}: {} vs {}", g1[0], g2[0]);
    }
}

#[test]
fn scaled_planar2_scales_what_it_says() {
    let (p, s) = (planar2(), planar2_scaled(1.2, 0.8, 1.5));
    let q = [0.3, -0.4];
    let (mut d, mut ds) = (DMatrix::zeros(2, 2), DMatrix::zeros(2, 2));
    crba(p.rigid(), &mut Workspace::new(p.rigid()), &q, &mut d);
    crba(s.rigid(), &mut Workspace::new(s.rigid()), &q, &mut ds);
    assert!((&d * 1.2 - &ds).norm() <= ulps(16.0, ds.norm()), "D scales with the masses");
    for (a, b) in p.drives().iter().zip(s.drives()) {
        assert_eq!(b.stiffness, a.stiffness * 0.8);
        assert_eq!(b.motor_damping, a.motor_damping * 1.5);
        assert_eq!(b.link_damping, a.link_damping * 1.5);
        assert_eq!((b.rotor_inertia, b.reduction), (a.rotor_inertia, a.reduction));
    }
}

#[test]
fn rod_chain_gravity_is_the_sum_of_the_rod_moments() {
    let c = rod_chain(3, 1.0, 0.3);
    assert_eq!(c.nv(), 3);
    let mut ws = Workspace::new(&c);
    let mut g = [0.0; 3];
    gravity(&c, &mut ws, &[0.0; 3], &mut g);
    // Horizontal chain (q = 0 along +y), gravity along −z: the joint k carries the rods k…n,
    // g_k = m g Σ_{j ≥ k} (COM of rod j along y − joint k's position).
    let expect = |k: usize| (k..3).map(|j| 9.81 * ((j as f64 + 0.5) * 0.3 - k as f64 * 0.3)).sum::<f64>();
    for (k, gk) in g.iter().enumerate() {
        assert!((gk.abs() - expect(k)).abs() <= ulps(64.0, expect(k)), "g[{k}] = {gk}, expected ±{}", expect(k));
    }
}
