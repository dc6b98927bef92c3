//! Mimic joints: the reduced dynamics `q = G q_r + b` against a closed form (a two-link chain
//! whose elbow mimics the shoulder is a one-DoF system) and against the full tree projected by
//! hand (`Gᵀ D G`, `Gᵀ C G`, `Gᵀ g`, `Gᵀ RNEA`), on seeded random trees with chains of mimics.

use fjm_dynamics::random::{random_mimic_model, random_state, SplitMix64, Topology};
use fjm_dynamics::{
    aba, bias, coriolis_matrix, crba, gravity, kinetic_energy, potential_energy, rnea, JointSpec, JointType, LinkInertia, Model,
    ModelBuilder, ModelError, Workspace,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

const L1: f64 = 0.7;
const LC1: f64 = 0.3;
const LC2: f64 = 0.25;
const M1: f64 = 1.3;
const M2: f64 = 0.8;
const I1: f64 = 0.02;
const I2: f64 = 0.011;

fn link(mass: f64, lc: f64, iyy: f64) -> LinkInertia {
    LinkInertia { mass, com: Vector3::new(lc, 0.0, 0.0), inertia: Matrix3::from_diagonal(&Vector3::new(1e-3, iyy, iyy)) }
}

fn joint(name: &str, parent: &str, child: &str, x: f64) -> JointSpec {
    JointSpec {
        name: name.into(),
        kind: JointType::Revolute,
        parent: parent.into(),
        child: child.into(),
        origin_rotation: Matrix3::identity(),
        origin_position: Vector3::new(x, 0.0, 0.0),
        axis: Vector3::y(),
        limits: None,
    }
}

/// Planar 2R chain about y (gravity −z); `elbow` mimics `shoulder` when `mimic` is given.
fn two_link(mimic: Option<(f64, f64)>) -> Model<f64> {
    let mut b = ModelBuilder::new();
    b.add_link("base", None).unwrap();
    b.add_link("upper", Some(link(M1, LC1, I1))).unwrap();
    b.add_link("fore", Some(link(M2, LC2, I2))).unwrap();
    b.add_joint(joint("shoulder", "base", "upper", 0.0)).unwrap();
    b.add_joint(joint("elbow", "upper", "fore", L1)).unwrap();
    if let Some((m, o)) = mimic {
        b.add_mimic("elbow", "shoulder", m, o).unwrap();
    }
    b.build().unwrap()
}

/// The textbook planar 2R mass matrix (rotation about y, so the y moments enter).
fn d_full(q2: f64) -> [[f64; 2]; 2] {
    let d11 = I1 + I2 + M1 * LC1 * LC1 + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * q2.cos());
    let d12 = I2 + M2 * (LC2 * LC2 + L1 * LC2 * q2.cos());
    let d22 = I2 + M2 * LC2 * LC2;
    [[d11, d12], [d12, d22]]
}

#[test]
fn elbow_mimicking_the_shoulder_is_a_one_dof_system_in_closed_form() {
    for (m, o) in [(1.0, 0.0), (-0.5, 0.2), (2.0, -0.4)] {
        let model = two_link(Some((m, o)));
        assert_eq!((model.nv(), model.nb()), (1, 2));
        assert_eq!(model.joint_names(), ["shoulder"]);
        assert_eq!(model.body_joint_names(), ["shoulder", "elbow"]);
        let mut ws = Workspace::new(&model);
        for &(q, qd, qdd) in &[(0.3, 0.7, -1.1), (-1.2, -2.0, 0.5), (2.5, 1.5, 3.0)] {
            let q2 = m * q + o;
            let dd = d_full(q2);
            // D_r = [1 m] D [1 m]ᵀ;  dD_r/dq = −2 M2 L1 LC2 sin(q2) m (1 + m)
            let dr = dd[0][0] + 2.0 * m * dd[0][1] + m * m * dd[1][1];
            let ddr = -2.0 * M2 * L1 * LC2 * q2.sin() * m * (1.0 + m);
            let mut d = DMatrix::zeros(1, 1);
            crba(&model, &mut ws, &[q], &mut d);
            assert!((d[(0, 0)] - dr).abs() < 1e-12, "m = {m}: D_r {} vs {dr}", d[(0, 0)]);
            // one DoF: C_r = ½ Ḋ_r = ½ D_r' q̇
            let mut c = DMatrix::zeros(1, 1);
            coriolis_matrix(&model, &mut ws, &[q], &[qd], &mut c);
            assert!((c[(0, 0)] - 0.5 * ddr * qd).abs() < 1e-12, "m = {m}: C_r {} vs {}", c[(0, 0)], 0.5 * ddr * qd);
            // g_r = dV/dq (central difference)
            let h = 1e-6;
            let dv = (potential_energy(&model, &mut ws, &[q + h]) - potential_energy(&model, &mut ws, &[q - h])) / (2.0 * h);
            let mut g = [0.0];
            gravity(&model, &mut ws, &[q], &mut g);
            assert!((g[0] - dv).abs() < 1e-7, "m = {m}: g_r {} vs dV/dq {dv}", g[0]);
            // KE = ½ D_r q̇²
            let ke = kinetic_energy(&model, &mut ws, &[q], &[qd]);
            assert!((ke - 0.5 * dr * qd * qd).abs() < 1e-12);
            // τ = D_r q̈ + ½ D_r' q̇² + g_r, and ABA inverts it
            let mut tau = [0.0];
            rnea(&model, &mut ws, &[q], &[qd], &[qdd], &mut tau);
            let expect = dr * qdd + 0.5 * ddr * qd * qd + g[0];
            assert!((tau[0] - expect).abs() < 1e-9, "m = {m}: τ {} vs {expect}", tau[0]);
            let mut acc = [0.0];
            aba(&model, &mut ws, &[q], &[qd], &tau, &mut acc);
            assert!((acc[0] - qdd).abs() < 1e-9, "m = {m}: q̈ {} vs {qdd}", acc[0]);
        }
    }
}

fn models() -> Vec<(String, Model<f64>)> {
    let mut out = Vec::new();
    for n in [3, 4, 6, 9, 12] {
        for (topo, name) in [(Topology::Chain, "chain"), (Topology::Tree, "tree"), (Topology::Forest, "forest")] {
            out.push((format!("{name}{n}"), random_mimic_model(n, 300 + n as u64, topo, n % 2 == 0)));
        }
    }
    out
}

fn v(x: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(x)
}

#[test]
fn reduced_algorithms_are_the_projected_tree() {
    for (name, m) in models() {
        let c = m.coupling().expect("mimics").clone();
        let (nv, nb) = (m.nv(), m.nb());
        assert!(nv < nb, "{name}");
        let full = m.without_mimic();
        let g = c.matrix();
        let mut ws = Workspace::new(&m);
        let mut wf = Workspace::new(&full);
        let mut rng = SplitMix64::new(5);
        for _ in 0..4 {
            let (qr, qdr, qddr) = random_state(nv, &mut rng);
            let (mut q, mut qd, mut qdd) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
            c.expand_positions(&qr, &mut q);
            c.expand_velocities(&qdr, &mut qd);
            c.expand_velocities(&qddr, &mut qdd);
            // full tree
            let mut df = DMatrix::zeros(nb, nb);
            crba(&full, &mut wf, &q, &mut df);
            let mut cf = DMatrix::zeros(nb, nb);
            coriolis_matrix(&full, &mut wf, &q, &qd, &mut cf);
            let mut gf = vec![0.0; nb];
            gravity(&full, &mut wf, &q, &mut gf);
            let mut tf = vec![0.0; nb];
            rnea(&full, &mut wf, &q, &qd, &qdd, &mut tf);
            // reduced
            let mut d = DMatrix::zeros(nv, nv);
            crba(&m, &mut ws, &qr, &mut d);
            let mut cm = DMatrix::zeros(nv, nv);
            coriolis_matrix(&m, &mut ws, &qr, &qdr, &mut cm);
            let mut gr = vec![0.0; nv];
            gravity(&m, &mut ws, &qr, &mut gr);
            let mut tau = vec![0.0; nv];
            rnea(&m, &mut ws, &qr, &qdr, &qddr, &mut tau);
            let mut b = vec![0.0; nv];
            bias(&m, &mut ws, &qr, &qdr, &mut b);
            let scale = 1.0 + df.abs().max() + tf.iter().fold(0.0f64, |s, x| s.max(x.abs()));
            let close = |a: f64, what: &str| assert!(a < 1e-10 * scale, "{name}: {what} off by {a:e}");
            close((&d - g.transpose() * &df * &g).abs().max(), "D_r − GᵀDG");
            close((&cm - g.transpose() * &cf * &g).abs().max(), "C_r − GᵀCG");
            close((v(&gr) - g.transpose() * v(&gf)).abs().max(), "g_r − Gᵀg");
            close((v(&tau) - g.transpose() * v(&tf)).abs().max(), "τ_r − Gᵀτ");
            // τ_r = D_r q̈_r + C_r q̇_r + g_r, bias = C_r q̇_r + g_r
            close((v(&tau) - (&d * v(&qddr) + &cm * v(&qdr) + v(&gr))).abs().max(), "τ_r − (D_r q̈ + C_r q̇ + g_r)");
            close((v(&b) - (&cm * v(&qdr) + v(&gr))).abs().max(), "bias − (C_r q̇ + g_r)");
            // ABA (Cholesky of D_r) inverts RNEA
            let mut acc = vec![0.0; nv];
            aba(&m, &mut ws, &qr, &qdr, &tau, &mut acc);
            for k in 0..nv {
                assert!((acc[k] - qddr[k]).abs() < 1e-7 * (1.0 + qddr[k].abs()), "{name}: aba(rnea) ≠ q̈ at {k}");
            }
            // energies: KE = ½ q̇_rᵀ D_r q̇_r, V(q) of the expanded state
            let ke = kinetic_energy(&m, &mut ws, &qr, &qdr);
            close((ke - 0.5 * v(&qdr).dot(&(&d * v(&qdr)))).abs(), "KE");
            close((potential_energy(&m, &mut ws, &qr) - potential_energy(&full, &mut wf, &q)).abs(), "V");
        }
    }
}

#[test]
fn reduced_mass_matrix_derivative_is_c_plus_c_transpose() {
    // Ḋ_r = C_r + C_rᵀ along q(t) = q0 + t q̇ (central difference).
    for (name, m) in models() {
        let nv = m.nv();
        let mut ws = Workspace::new(&m);
        let mut rng = SplitMix64::new(9);
        let (q, qd, _) = random_state(nv, &mut rng);
        let h = 1e-6;
        let at = |t: f64, ws: &mut Workspace<f64>| {
            let qt: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + t * b).collect();
            let mut d = DMatrix::zeros(nv, nv);
            crba(&m, ws, &qt, &mut d);
            d
        };
        let ddot = (at(h, &mut ws) - at(-h, &mut ws)) / (2.0 * h);
        let mut c = DMatrix::zeros(nv, nv);
        coriolis_matrix(&m, &mut ws, &q, &qd, &mut c);
        let err = (&ddot - (&c + c.transpose())).abs().max();
        assert!(err < 1e-6 * (1.0 + ddot.abs().max()), "{name}: |Ḋ_r − C_r − C_rᵀ| = {err:e}");
    }
}

#[test]
fn chains_of_mimics_resolve_to_the_root_leader() {
    // c follows b (×3, +0.1), b follows a (×−2, +0.5): q_c = 3(−2 q_a + 0.5) + 0.1 = −6 q_a + 1.6
    let mut b = ModelBuilder::new();
    b.add_link("base", None).unwrap();
    for (i, l) in ["la", "lb", "lc"].iter().enumerate() {
        b.add_link(l, Some(link(1.0, 0.2, 0.01))).unwrap();
        let parent = if i == 0 { "base" } else { ["la", "lb"][i - 1] };
        b.add_joint(joint(["a", "b", "c"][i], parent, l, 0.4)).unwrap();
    }
    b.add_mimic("c", "b", 3.0, 0.1).unwrap();
    b.add_mimic("b", "a", -2.0, 0.5).unwrap();
    let m = b.build().unwrap();
    let c = m.coupling().unwrap();
    assert_eq!(m.joint_names(), ["a"]);
    assert_eq!((c.dof_of_body(2), c.multiplier(2)), (0, -6.0));
    assert!((c.offset(2) - 1.6).abs() < 1e-15);
    let mut q = [0.0; 3];
    c.expand_positions(&[0.25], &mut q);
    assert!((q[1] - 0.0).abs() < 1e-15 && (q[2] - 0.1).abs() < 1e-15, "{q:?}");
}

#[test]
fn bad_mimics_are_refused_with_the_joint_named() {
    let mut b = ModelBuilder::new();
    b.add_link("base", None).unwrap();
    b.add_link("la", Some(link(1.0, 0.2, 0.01))).unwrap();
    b.add_link("lb", Some(link(1.0, 0.2, 0.01))).unwrap();
    b.add_joint(joint("a", "base", "la", 0.0)).unwrap();
    b.add_joint(joint("b", "la", "lb", 0.4)).unwrap();
    assert!(matches!(b.clone().add_mimic("a", "a", 1.0, 0.0), Err(ModelError::BadMimic { joint, .. }) if joint == "a"));
    let mut cyc = b.clone();
    cyc.add_mimic("a", "b", 1.0, 0.0).unwrap();
    cyc.add_mimic("b", "a", 1.0, 0.0).unwrap();
    let e = cyc.build().unwrap_err();
    assert!(matches!(&e, ModelError::BadMimic { reason, .. } if reason.contains("cycle")), "{e}");
    let mut unknown = b.clone();
    unknown.add_mimic("b", "nope", 1.0, 0.0).unwrap();
    let e = unknown.build().unwrap_err();
    assert!(e.to_string().contains("`nope`") && e.to_string().contains("`b`"), "{e}");
    assert!(matches!(b.clone().add_mimic("b", "a", f64::NAN, 0.0), Err(ModelError::NonFinite { .. })));
}

#[test]
fn without_mimic_models_are_unchanged() {
    let m = two_link(None);
    assert!(m.coupling().is_none());
    assert_eq!((m.nv(), m.nb()), (2, 2));
    let mut ws = Workspace::new(&m);
    let mut d = DMatrix::zeros(2, 2);
    crba(&m, &mut ws, &[0.1, 0.4], &mut d);
    let dd = d_full(0.4);
    for i in 0..2 {
        for j in 0..2 {
            assert!((d[(i, j)] - dd[i][j]).abs() < 1e-12);
        }
    }
}
