//! Cross-checks between the algorithms and physics identities on seeded random trees and
//! chains (n = 1…12), with and without prismatic joints and merged fixed links.

use fjm_dynamics::random::{random_model, random_state, SplitMix64, Topology};
use fjm_dynamics::{aba, bias, coriolis_matrix, crba, gravity, kinetic_energy, potential_energy, rnea, Model, Workspace};
use fjm_testkit::tol::ulps;
use nalgebra::{DMatrix, DVector};
use num_dual::{Dual64, DualStruct};

fn models() -> Vec<(String, Model<f64>)> {
    let mut out = Vec::new();
    for n in 1..=12 {
        for (topo, name) in [(Topology::Chain, "chain"), (Topology::Tree, "tree"), (Topology::Forest, "forest")] {
            out.push((format!("{name}{n}"), random_model(n, 1000 + n as u64, topo, n % 3 == 0)));
        }
    }
    out.push(("forest".to_string(), forest()));
    out
}

/// Three branches on the fixed base (several root bodies: crba and aba treat a root body's
/// row of D and U apart), one with a revolute joint about a general axis, one prismatic.
fn forest() -> Model<f64> {
    use fjm_dynamics::random::random_link_inertia;
    use fjm_dynamics::spatial::rpy;
    use fjm_dynamics::{JointSpec, JointType, ModelBuilder};
    use nalgebra::Vector3;
    let mut rng = SplitMix64::new(77);
    let mut b = ModelBuilder::new();
    b.add_link("base", None).unwrap();
    let joints: [(&str, &str, JointType, Vector3<f64>); 7] = [
        ("base", "a0", JointType::Revolute, Vector3::z()),
        ("a0", "a1", JointType::Revolute, Vector3::y()),
        ("base", "b0", JointType::Revolute, Vector3::new(1.0, 2.0, -0.5)),
        ("b0", "b1", JointType::Prismatic, Vector3::x()),
        ("b0", "b2", JointType::Revolute, Vector3::z()),
        ("base", "c0", JointType::Prismatic, Vector3::z()),
        ("c0", "c1", JointType::Revolute, Vector3::x()),
    ];
    for (k, (parent, child, kind, axis)) in joints.into_iter().enumerate() {
        b.add_link(child, Some(random_link_inertia(&mut rng))).unwrap();
        let (r, p, y) = (rng.range(-3.0, 3.0), rng.range(-1.5, 1.5), rng.range(-3.0, 3.0));
        b.add_joint(JointSpec {
            name: format!("j{k}"),
            kind,
            parent: parent.into(),
            child: child.into(),
            origin_rotation: rpy(r, p, y),
            origin_position: Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)),
            axis,
            limits: None,
        })
        .unwrap();
    }
    let m = b.build().unwrap();
    assert_eq!((0..m.nb()).filter(|&i| m.parent(i).is_none()).count(), 3);
    m
}

fn mat(model: &Model<f64>) -> DMatrix<f64> {
    DMatrix::zeros(model.nv(), model.nv())
}

/// Rounding budget of two computations of one quantity, in ulps of its size: `K ε (1 + ‖x‖)`
/// (Drake's `k ε ‖M‖`, `fjm_testkit::tol::ulps`). The worst measured on these models and
/// states: 18 ulps (RNEA vs D q̈ + C q̇ + g), 25 (CRBA columns vs RNEA), 12 (Ḋ vs C + Cᵀ), 24
/// (skew part), 10 for ABA relative to κ(D) ‖q̈‖; K = 1024 leaves a factor 40 for other
/// platforms' libm and summation orders.
const K: f64 = 1024.0;

/// `K ε (1 + scale)`.
fn tol(scale: f64) -> f64 {
    ulps(K, scale)
}

#[test]
fn rnea_equals_mass_matrix_times_qdd_plus_bias() {
    for (name, m) in models() {
        let n = m.nv();
        let mut ws = Workspace::new(&m);
        let mut rng = SplitMix64::new(7);
        for _ in 0..5 {
            let (q, qd, qdd) = random_state(n, &mut rng);
            let mut tau = vec![0.0; n];
            rnea(&m, &mut ws, &q, &qd, &qdd, &mut tau);
            let mut d = mat(&m);
            crba(&m, &mut ws, &q, &mut d);
            let mut c = mat(&m);
            coriolis_matrix(&m, &mut ws, &q, &qd, &mut c);
            let mut g = vec![0.0; n];
            gravity(&m, &mut ws, &q, &mut g);
            let expect = &d * DVector::from_column_slice(&qdd) + &c * DVector::from_column_slice(&qd) + DVector::from_column_slice(&g);
            let err = (DVector::from_column_slice(&tau) - &expect).norm();
            assert!(err < tol(expect.norm()), "{name}: |rnea − (D q̈ + C q̇ + g)| = {err:e}");
            // D symmetric positive definite
            assert!((&d - d.transpose()).norm() < 1e-12 * d.norm(), "{name}: D not symmetric");
            assert!(d.clone().cholesky().is_some(), "{name}: D not positive definite");
        }
    }
}

#[test]
fn aba_inverts_rnea() {
    for (name, m) in models() {
        let n = m.nv();
        let mut ws = Workspace::new(&m);
        let mut rng = SplitMix64::new(11);
        for _ in 0..5 {
            let (q, qd, qdd) = random_state(n, &mut rng);
            let mut tau = vec![0.0; n];
            rnea(&m, &mut ws, &q, &qd, &qdd, &mut tau);
            let mut back = vec![0.0; n];
            aba(&m, &mut ws, &q, &qd, &tau, &mut back);
            let err = DVector::from_column_slice(&back) - DVector::from_column_slice(&qdd);
            // Forward dynamics solves with D: its error scales with the condition number κ(D).
            let mut d = mat(&m);
            crba(&m, &mut ws, &q, &mut d);
            let ev = d.symmetric_eigenvalues();
            let kappa = ev.max() / ev.min();
            let scale = kappa * DVector::from_column_slice(&qdd).norm();
            assert!(err.norm() < tol(scale), "{name}: |aba(rnea(q̈)) − q̈| = {:e} (κ(D) = {kappa:.1e})", err.norm());
        }
    }
}

#[test]
fn crba_columns_come_from_rnea() {
    for (name, m) in models() {
        let n = m.nv();
        let mut ws = Workspace::new(&m);
        let mut rng = SplitMix64::new(13);
        let (q, _, _) = random_state(n, &mut rng);
        let zero = vec![0.0; n];
        let mut g = vec![0.0; n];
        rnea(&m, &mut ws, &q, &zero, &zero, &mut g);
        let mut d = mat(&m);
        crba(&m, &mut ws, &q, &mut d);
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            let mut col = vec![0.0; n];
            rnea(&m, &mut ws, &q, &zero, &e, &mut col);
            for i in 0..n {
                let dij = col[i] - g[i];
                assert!((dij - d[(i, j)]).abs() < tol(d.norm()), "{name}: D[{i},{j}] = {} but rnea column gives {dij}", d[(i, j)]);
            }
        }
    }
}

#[test]
fn gravity_and_bias_agree_with_rnea() {
    for (name, m) in models() {
        let n = m.nv();
        let mut ws = Workspace::new(&m);
        let mut rng = SplitMix64::new(17);
        let (q, qd, _) = random_state(n, &mut rng);
        let zero = vec![0.0; n];
        let (mut g1, mut g2, mut b1, mut b2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        rnea(&m, &mut ws, &q, &zero, &zero, &mut g1);
        gravity(&m, &mut ws, &q, &mut g2);
        rnea(&m, &mut ws, &q, &qd, &zero, &mut b1);
        bias(&m, &mut ws, &q, &qd, &mut b2);
        for i in 0..n {
            assert!((g1[i] - g2[i]).abs() < 1e-12 * (1.0 + g1[i].abs()), "{name}: gravity");
            assert!((b1[i] - b2[i]).abs() < 1e-12 * (1.0 + b1[i].abs()), "{name}: bias");
        }
    }
}

#[test]
fn kinetic_energy_is_half_qd_d_qd() {
    for (name, m) in models() {
        let n = m.nv();
        let mut ws = Workspace::new(&m);
        let mut rng = SplitMix64::new(19);
        let (q, qd, _) = random_state(n, &mut rng);
        let mut d = mat(&m);
        crba(&m, &mut ws, &q, &mut d);
        let v = DVector::from_column_slice(&qd);
        let half = 0.5 * v.dot(&(&d * &v));
        let ke = kinetic_energy(&m, &mut ws, &q, &qd);
        assert!((ke - half).abs() < 1e-12 * (1.0 + ke), "{name}: Σ body KE = {ke}, ½q̇ᵀDq̇ = {half}");
    }
}

/// Runs `f` on `q + t q̇` with t a dual number: the derivative part is d/dt along q̇.
fn along<F>(q: &[f64], qd: &[f64], f: F) -> Vec<Dual64>
where
    F: FnOnce(&[Dual64]) -> Vec<Dual64>,
{
    let qq: Vec<Dual64> = q.iter().zip(qd).map(|(&a, &b)| Dual64::new(a, b)).collect();
    f(&qq)
}

#[test]
fn mass_matrix_derivative_is_c_plus_c_transpose() {
    // Ḋ = C + Cᵀ, with Ḋ exact by forward-mode dual numbers through the generic CRBA.
    for (name, m) in models() {
        let n = m.nv();
        let md = m.cast::<Dual64>();
        let mut wsd = Workspace::new(&md);
        let mut ws = Workspace::new(&m);
        let mut rng = SplitMix64::new(23);
        let (q, qd, _) = random_state(n, &mut rng);
        let ddot = along(&q, &qd, |qq| {
            let mut d = DMatrix::from_element(n, n, Dual64::from_re(0.0));
            crba(&md, &mut wsd, qq, &mut d);
            d.iter().copied().collect()
        });
        let ddot = DMatrix::from_iterator(n, n, ddot.iter().map(|x| x.eps));
        let mut c = mat(&m);
        coriolis_matrix(&m, &mut ws, &q, &qd, &mut c);
        let err = (&ddot - (&c + c.transpose())).norm();
        assert!(err < tol(ddot.norm()), "{name}: |Ḋ − (C + Cᵀ)| = {err:e}");
        // Hence Ḋ − 2C is skew-symmetric.
        let s = &ddot - &c * 2.0;
        assert!((&s + s.transpose()).norm() < tol(ddot.norm()), "{name}: Ḋ − 2C not skew");
    }
}

#[test]
fn gravity_is_gradient_of_potential_energy() {
    for (name, m) in models() {
        let n = m.nv();
        let md = m.cast::<Dual64>();
        let mut wsd = Workspace::new(&md);
        let mut ws = Workspace::new(&m);
        let mut rng = SplitMix64::new(29);
        let (q, _, _) = random_state(n, &mut rng);
        let mut g = vec![0.0; n];
        gravity(&m, &mut ws, &q, &mut g);
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            let v = along(&q, &e, |qq| vec![potential_energy(&md, &mut wsd, qq)]);
            assert!((v[0].eps - g[j]).abs() < 1e-10 * (1.0 + g[j].abs()), "{name}: ∂V/∂q{j} = {} but g = {}", v[0].eps, g[j]);
        }
    }
}

#[test]
fn dual_and_f64_paths_agree() {
    let m = random_model(7, 5, Topology::Tree, true);
    let md = m.cast::<Dual64>();
    let mut ws = Workspace::new(&m);
    let mut wsd = Workspace::new(&md);
    let mut rng = SplitMix64::new(31);
    let (q, qd, tau) = random_state(7, &mut rng);
    let mut a = vec![0.0; 7];
    aba(&m, &mut ws, &q, &qd, &tau, &mut a);
    let lift = |v: &[f64]| v.iter().map(|&x| Dual64::from_re(x)).collect::<Vec<_>>();
    let mut ad = vec![Dual64::from_re(0.0); 7];
    aba(&md, &mut wsd, &lift(&q), &lift(&qd), &lift(&tau), &mut ad);
    for i in 0..7 {
        assert!((a[i] - ad[i].re()).abs() <= 1e-13 * (1.0 + a[i].abs()), "f64 {} vs dual {}", a[i], ad[i].re());
    }
}

/// The 2R planar arm in a vertical plane, closed form (Spong, Hutchinson & Vidyasagar §7.3).
#[test]
fn two_link_planar_closed_form() {
    use fjm_dynamics::{JointSpec, JointType, LinkInertia, ModelBuilder};
    use nalgebra::{Matrix3, Vector3};
    let (l1, m1, m2) = (0.5, 2.0, 1.5);
    let (lc1, lc2) = (0.25, 0.2);
    let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * 0.4 * 0.4 / 12.0);
    // Links along local +x, joints about +y... use z-up plane x–z: rotate about −y so that
    // positive q lifts the link (x → z).
    let mut b = ModelBuilder::new();
    b.add_link("base", None).unwrap();
    b.add_link(
        "l1",
        Some(LinkInertia { mass: m1, com: Vector3::new(lc1, 0.0, 0.0), inertia: Matrix3::from_diagonal(&Vector3::new(1e-6, i1, i1)) }),
    )
    .unwrap();
    b.add_link(
        "l2",
        Some(LinkInertia { mass: m2, com: Vector3::new(lc2, 0.0, 0.0), inertia: Matrix3::from_diagonal(&Vector3::new(1e-6, i2, i2)) }),
    )
    .unwrap();
    let joint = |name: &str, p: &str, c: &str, x: f64| JointSpec {
        name: name.into(),
        kind: JointType::Revolute,
        parent: p.into(),
        child: c.into(),
        origin_rotation: Matrix3::identity(),
        origin_position: Vector3::new(x, 0.0, 0.0),
        axis: -Vector3::y(),
        limits: None,
    };
    b.add_joint(joint("j1", "base", "l1", 0.0)).unwrap();
    b.add_joint(joint("j2", "l1", "l2", l1)).unwrap();
    let m = b.build().unwrap();
    let mut ws = Workspace::new(&m);
    let g0 = 9.81;
    let mut rng = SplitMix64::new(37);
    for _ in 0..10 {
        let (q, qd, qdd) = random_state(2, &mut rng);
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let d11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let d12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let d22 = m2 * lc2 * lc2 + i2;
        let h = -m2 * l1 * lc2 * s2;
        let g1 = (m1 * lc1 + m2 * l1) * g0 * q[0].cos() + m2 * lc2 * g0 * (q[0] + q[1]).cos();
        let g2 = m2 * lc2 * g0 * (q[0] + q[1]).cos();
        let tau1 = d11 * qdd[0] + d12 * qdd[1] + h * qd[1] * qd[0] + h * (qd[0] + qd[1]) * qd[1] + g1;
        let tau2 = d12 * qdd[0] + d22 * qdd[1] - h * qd[0] * qd[0] + g2;
        let mut tau = [0.0; 2];
        rnea(&m, &mut ws, &q, &qd, &qdd, &mut tau);
        assert!((tau[0] - tau1).abs() < 1e-12 && (tau[1] - tau2).abs() < 1e-12, "rnea {tau:?} vs closed form [{tau1}, {tau2}]");
        let mut d = DMatrix::zeros(2, 2);
        crba(&m, &mut ws, &q, &mut d);
        assert!((d[(0, 0)] - d11).abs() < 1e-12 && (d[(0, 1)] - d12).abs() < 1e-12 && (d[(1, 1)] - d22).abs() < 1e-12);
        let mut c = DMatrix::zeros(2, 2);
        coriolis_matrix(&m, &mut ws, &q, &qd, &mut c);
        // Christoffel C of the 2R arm.
        let c_expect = [[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((c[(i, j)] - c_expect[i][j]).abs() < 1e-12, "C[{i},{j}] = {} vs {}", c[(i, j)], c_expect[i][j]);
            }
        }
    }
}

#[test]
fn degenerate_but_physical_inertias_load_and_base_links_are_not_checked() {
    use fjm_dynamics::{JointSpec, JointType, LinkInertia, ModelBuilder, ModelError};
    use nalgebra::{Matrix3, Vector3};
    let joint = |name: &str, p: &str, c: &str| JointSpec {
        name: name.into(),
        kind: JointType::Revolute,
        parent: p.into(),
        child: c.into(),
        origin_rotation: Matrix3::identity(),
        origin_position: Vector3::new(0.0, 0.0, 0.1),
        axis: Vector3::y(),
        limits: None,
    };
    let fixed = |name: &str, p: &str, c: &str| JointSpec { kind: JointType::Fixed, ..joint(name, p, c) };
    let bad = LinkInertia { mass: 1.0, com: Vector3::zeros(), inertia: Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 5.0)) };
    let rod = LinkInertia { mass: 1.0, com: Vector3::new(0.0, 0.0, 0.2), inertia: Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.0)) };
    let point = LinkInertia { mass: 0.1, com: Vector3::new(0.1, 0.0, 0.0), inertia: Matrix3::zeros() };
    // A thin rod and a point mass moving: valid. An impossible tensor welded to the base: a note.
    let mut b = ModelBuilder::new();
    b.add_link("world", None)
        .unwrap()
        .add_link("base", Some(bad))
        .unwrap()
        .add_link("rod", Some(rod))
        .unwrap()
        .add_link("tip", Some(point))
        .unwrap();
    b.add_joint(fixed("weld", "world", "base"))
        .unwrap()
        .add_joint(joint("j1", "base", "rod"))
        .unwrap()
        .add_joint(fixed("sensor", "rod", "tip"))
        .unwrap();
    let m = b.build().expect("degenerate inertias are physical limits");
    assert_eq!(m.notes().len(), 1);
    assert!(m.notes()[0].contains("`base`") && m.notes()[0].contains("triangle"), "{:?}", m.notes());
    // The same impossible tensor on a moving link is an error.
    let mut b = ModelBuilder::new();
    b.add_link("world", None).unwrap().add_link("arm", Some(bad)).unwrap();
    b.add_joint(joint("j1", "world", "arm")).unwrap();
    assert!(matches!(b.build(), Err(ModelError::BadInertia { link, .. }) if link == "arm"));
}
