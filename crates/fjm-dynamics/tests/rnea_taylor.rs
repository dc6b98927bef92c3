//! `rnea_time_derivatives` (the f64 Taylor-mode RNEA) against the RNEA on second-order dual
//! numbers, and its `τ̇`, `τ̈` against finite differences in t of the f64 RNEA along a
//! trajectory, on seeded random chains and trees (revolute about coordinate and general
//! axes, prismatic joints, merged fixed links, mimic joints).

use fjm_dynamics::random::{random_mimic_model, random_model, SplitMix64, Topology};
use fjm_dynamics::{rnea, rnea_time_derivatives, Model, TaylorWorkspace, Workspace};
use num_dual::Dual2_64;

/// Random trajectory derivatives `[q, q̇, q̈, q⃛, q⁗]` per coordinate.
fn random_jets(n: usize, rng: &mut SplitMix64) -> Vec<[f64; 5]> {
    (0..n)
        .map(|_| [rng.range(-3.2, 3.2), rng.range(-2.0, 2.0), rng.range(-5.0, 5.0), rng.range(-20.0, 20.0), rng.range(-50.0, 50.0)])
        .collect()
}

/// `τ, τ̇, τ̈` by the RNEA on `Dual2_64` seeded `(q, q̇, q̈)`, `(q̇, q̈, q⃛)`, `(q̈, q⃛, q⁗)`.
fn dual_reference(model: &Model<f64>, jets: &[[f64; 5]]) -> Vec<[f64; 3]> {
    let md = model.cast::<Dual2_64>();
    let mut ws = Workspace::new(&md);
    let q: Vec<_> = jets.iter().map(|d| Dual2_64::new(d[0], d[1], d[2])).collect();
    let qd: Vec<_> = jets.iter().map(|d| Dual2_64::new(d[1], d[2], d[3])).collect();
    let qdd: Vec<_> = jets.iter().map(|d| Dual2_64::new(d[2], d[3], d[4])).collect();
    let mut tau = vec![Dual2_64::new(0.0, 0.0, 0.0); model.nv()];
    rnea(&md, &mut ws, &q, &qd, &qdd, &mut tau);
    tau.iter().map(|t| [t.re, t.v1, t.v2]).collect()
}

/// Largest error of each order relative to that order's largest entry.
fn relative_errors(got: &[[f64; 3]], want: &[[f64; 3]]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for k in 0..3 {
        let scale = want.iter().map(|t| t[k].abs()).fold(1e-300, f64::max);
        out[k] = got.iter().zip(want).map(|(g, w)| (g[k] - w[k]).abs()).fold(0.0, f64::max) / scale;
    }
    out
}

fn check_against_duals(name: &str, model: &Model<f64>, seed: u64) -> f64 {
    let mut ws = TaylorWorkspace::new(model);
    let mut rng = SplitMix64::new(seed);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        let jets = random_jets(model.nv(), &mut rng);
        let mut tau = vec![[f64::NAN; 3]; model.nv()];
        rnea_time_derivatives(model, &mut ws, &jets, &mut tau);
        let want = dual_reference(model, &jets);
        let e = relative_errors(&tau, &want);
        assert!(e.iter().all(|&x| x <= 1e-12), "{name}: relative errors (τ, τ̇, τ̈) = {e:?}\n got {tau:?}\nwant {want:?}");
        // The position order is the plain RNEA's τ.
        let mut plain = vec![0.0; model.nv()];
        let col = |k: usize| jets.iter().map(|d| d[k]).collect::<Vec<_>>();
        rnea(model, &mut Workspace::new(model), &col(0), &col(1), &col(2), &mut plain);
        let scale = plain.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
        assert!(tau.iter().zip(&plain).all(|(t, p)| (t[0] - p).abs() <= 1e-12 * scale), "{name}: τ differs from rnea");
        worst = worst.max(e[0]).max(e[1]).max(e[2]);
    }
    worst
}

#[test]
fn matches_the_dual_number_rnea_on_random_chains_and_trees() {
    let mut worst = 0.0f64;
    for n in 1..=12 {
        for (topo, name) in [(Topology::Chain, "chain"), (Topology::Tree, "tree"), (Topology::Forest, "forest")] {
            for prismatic in [false, true] {
                let m = random_model(n, 500 + n as u64, topo, prismatic);
                worst = worst.max(check_against_duals(&format!("{name}{n} prismatic={prismatic}"), &m, 9 + n as u64));
            }
        }
    }
    eprintln!("worst relative error against the dual numbers: {worst:e}");
    assert!(worst < 1e-12, "worst {worst:e}");
}

#[test]
fn matches_the_dual_number_rnea_with_mimic_joints() {
    for (n, topo) in [(6, Topology::Chain), (9, Topology::Tree), (12, Topology::Tree)] {
        let m = random_mimic_model(n, 70 + n as u64, topo, true);
        assert!(m.nv() < m.nb());
        check_against_duals(&format!("mimic {n} {topo:?}"), &m, n as u64);
    }
}

/// `q_k(t) = c_k + A_k sin(ω_k t + φ_k) + B_k cos(2.3 ω_k t)` and its derivatives 0..4.
fn trajectory(n: usize, t: f64) -> Vec<[f64; 5]> {
    (0..n)
        .map(|k| {
            let kf = k as f64;
            let (c, a, b, w, phi) = (0.3 - 0.1 * kf, 0.8 + 0.05 * kf, 0.4, 1.1 + 0.37 * kf, 0.2 * kf);
            let w2 = 2.3 * w;
            let (s, co) = (w * t + phi).sin_cos();
            let (s2, c2) = (w2 * t).sin_cos();
            [
                c + a * s + b * c2,
                a * w * co - b * w2 * s2,
                -a * w * w * s - b * w2 * w2 * c2,
                -a * w.powi(3) * co + b * w2.powi(3) * s2,
                a * w.powi(4) * s + b * w2.powi(4) * c2,
            ]
        })
        .collect()
}

fn plain_tau(model: &Model<f64>, ws: &mut Workspace<f64>, jets: &[[f64; 5]]) -> Vec<f64> {
    let col = |k: usize| jets.iter().map(|d| d[k]).collect::<Vec<_>>();
    let mut tau = vec![0.0; model.nv()];
    rnea(model, ws, &col(0), &col(1), &col(2), &mut tau);
    tau
}

#[test]
fn derivatives_match_finite_differences_along_a_trajectory() {
    let models = [
        ("chain7", random_model(7, 3, Topology::Chain, false)),
        ("tree10 with prismatic", random_model(10, 4, Topology::Tree, true)),
        ("mimic tree9", random_mimic_model(9, 5, Topology::Tree, true)),
    ];
    for (name, m) in &models {
        let (n, mut ws, mut tws) = (m.nv(), Workspace::new(m), TaylorWorkspace::new(m));
        let h = 1e-4;
        for &t in &[0.0, 0.37, 1.9] {
            let mut tau = vec![[0.0; 3]; n];
            rnea_time_derivatives(m, &mut tws, &trajectory(n, t), &mut tau);
            let (tp, t0, tm) = (
                plain_tau(m, &mut ws, &trajectory(n, t + h)),
                plain_tau(m, &mut ws, &trajectory(n, t)),
                plain_tau(m, &mut ws, &trajectory(n, t - h)),
            );
            let scale1 = tau.iter().fold(1.0f64, |s, x| s.max(x[1].abs()));
            let scale2 = tau.iter().fold(1.0f64, |s, x| s.max(x[2].abs()));
            for k in 0..n {
                // Central differences, h = 1e-4: truncation O(h²) and rounding O(ε/h²) both below 1e-6 of the scale.
                let d1 = (tp[k] - tm[k]) / (2.0 * h);
                let d2 = (tp[k] - 2.0 * t0[k] + tm[k]) / (h * h);
                assert!((d1 - tau[k][1]).abs() <= 1e-5 * scale1, "{name} t = {t}: τ̇[{k}] = {} vs difference {d1}", tau[k][1]);
                assert!((d2 - tau[k][2]).abs() <= 1e-4 * scale2, "{name} t = {t}: τ̈[{k}] = {} vs difference {d2}", tau[k][2]);
            }
            // And τ̈ against the difference of the function's own τ̇ (tighter: one difference).
            let (mut up, mut dn) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
            rnea_time_derivatives(m, &mut tws, &trajectory(n, t + h), &mut up);
            rnea_time_derivatives(m, &mut tws, &trajectory(n, t - h), &mut dn);
            for k in 0..n {
                let d = (up[k][1] - dn[k][1]) / (2.0 * h);
                assert!((d - tau[k][2]).abs() <= 1e-5 * scale2, "{name} t = {t}: τ̈[{k}] = {} vs difference of τ̇ {d}", tau[k][2]);
            }
        }
    }
}

fn small() -> (Model<f64>, Vec<[f64; 5]>) {
    (random_model(4, 1, Topology::Chain, false), vec![[0.0; 5]; 4])
}

#[test]
#[should_panic(expected = "q: expected nv = 4, got 3")]
fn a_short_trajectory_panics_with_the_sizes() {
    let (m, jets) = small();
    rnea_time_derivatives(&m, &mut TaylorWorkspace::new(&m), &jets[..3], &mut [[0.0; 3]; 4]);
}

#[test]
#[should_panic(expected = "tau: expected nv = 4, got 5")]
fn a_long_output_panics_with_the_sizes() {
    let (m, jets) = small();
    rnea_time_derivatives(&m, &mut TaylorWorkspace::new(&m), &jets, &mut [[0.0; 3]; 5]);
}

#[test]
#[should_panic(expected = "Taylor workspace sized for nb = 5")]
fn another_models_workspace_panics_with_the_sizes() {
    let (m, jets) = small();
    let other = random_model(5, 1, Topology::Chain, false);
    rnea_time_derivatives(&m, &mut TaylorWorkspace::new(&other), &jets, &mut [[0.0; 3]; 4]);
}
