//! The hot calls do not allocate: a counting global allocator around each call, after the
//! workspace and the outputs are built (Pinocchio's `set_is_malloc_allowed(false)`, RBD.jl's
//! `@allocated == 0`).
//!
//! The counter is fjm-testkit's (this thread only; it checks that it counts before each
//! measurement).

use fjm_dynamics::random::{random_model, random_state, SplitMix64, Topology};
use fjm_dynamics::{
    aba, bias, coriolis_matrix, crba, forward_kinematics, gravity, kinetic_energy, rnea_time_derivatives, Model, TaylorWorkspace, Workspace,
};
use fjm_testkit::alloc::allocations;
use nalgebra::DMatrix;

fjm_testkit::counting_allocator!();

/// Everything a call needs, built before counting starts.
struct Bufs<'m> {
    m: &'m Model<f64>,
    ws: Workspace<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
    out: Vec<f64>,
    d: DMatrix<f64>,
    c: DMatrix<f64>,
    e: f64,
    tws: TaylorWorkspace,
    jets: Vec<[f64; 5]>,
    taus: Vec<[f64; 3]>,
}

type Call = (&'static str, fn(&mut Bufs));

const CALLS: [Call; 9] = [
    ("rnea", |b| fjm_dynamics::rnea(b.m, &mut b.ws, &b.q, &b.qd, &b.qdd, &mut b.tau)),
    ("crba", |b| crba(b.m, &mut b.ws, &b.q, &mut b.d)),
    ("aba", |b| aba(b.m, &mut b.ws, &b.q, &b.qd, &b.qdd, &mut b.out)),
    ("coriolis_matrix", |b| coriolis_matrix(b.m, &mut b.ws, &b.q, &b.qd, &mut b.c)),
    ("gravity", |b| gravity(b.m, &mut b.ws, &b.q, &mut b.out)),
    ("bias", |b| bias(b.m, &mut b.ws, &b.q, &b.qd, &mut b.out)),
    ("kinetic_energy", |b| b.e += kinetic_energy(b.m, &mut b.ws, &b.q, &b.qd)),
    ("forward_kinematics", |b| forward_kinematics(b.m, &mut b.ws, &b.q)),
    ("rnea_time_derivatives", |b| rnea_time_derivatives(b.m, &mut b.tws, &b.jets, &mut b.taus)),
];

fn check_model(name: &str, m: &Model<f64>) {
    let n = m.nv();
    let mut rng = SplitMix64::new(42);
    let (q, qd, qdd) = random_state(n, &mut rng);
    let mut b = Bufs {
        m,
        ws: Workspace::new(m),
        q,
        qd,
        qdd,
        tau: vec![0.0; n],
        out: vec![0.0; n],
        d: DMatrix::zeros(n, n),
        c: DMatrix::zeros(n, n),
        e: 0.0,
        tws: TaylorWorkspace::new(m),
        jets: (0..n).map(|k| [0.1 * k as f64, 0.5, -1.0, 2.0, -3.0]).collect(),
        taus: vec![[0.0; 3]; n],
    };
    // Warm-up: anything lazily initialised on first use happens here, outside the count.
    for (_, f) in CALLS {
        f(&mut b);
    }
    for (call, f) in CALLS {
        let k = allocations(|| {
            for _ in 0..3 {
                f(&mut b);
            }
        });
        assert_eq!(k, 0, "{name}: `{call}` allocated {k} times in 3 calls");
    }
    assert!(b.e.is_finite() && b.tau.iter().chain(&b.out).chain(b.taus.iter().flatten()).all(|x| x.is_finite()));
    assert!(b.d.iter().chain(b.c.iter()).all(|x| x.is_finite()));
}

#[test]
fn hot_calls_do_not_allocate_on_a_7_body_chain() {
    check_model("chain7", &random_model(7, 7, Topology::Chain, false));
}

#[test]
fn hot_calls_do_not_allocate_on_a_12_body_tree() {
    check_model("tree12", &random_model(12, 12, Topology::Tree, true));
}

#[test]
fn hot_calls_do_not_allocate_with_mimic_joints() {
    let m = fjm_dynamics::random::random_mimic_model(12, 21, Topology::Tree, true);
    assert!(m.nv() < m.nb());
    check_model("tree12 with mimics", &m);
}
