//! `Rafsmc::compute` (slices, per-joint sums for a block-diagonal C, the batched
//! `exp(γ ln|e|)` of `sig_power`) against the straightforward formula of the module docs:
//! dense matrices, an explicit P and T, `powf` for `sig(e)^γ`, an explicit inverse of C P T B.
//! s = C (e + k z) and w = C [P T (f − ẋ_des) + k (e + sig(e)^γ)] are grouped as the
//! implementation groups them (the other grouping differs by the conditioning of s when its
//! terms cancel, not by an error). u and ż agree to 1e-12 (relative to the largest entry) for every coordinate choice,
//! switching function and bound, at errors from 0 through subnormal to huge.

mod common;

use common::{drives, planar2};
use fjm_control::{BoundFunction, Controller, Coordinates, Rafsmc, RafsmcConfig, ReferenceSample, Switching};
use fjm_plant::{link_side_scale, Block, FjmModel, PlantWorkspace};
use nalgebra::{DMatrix, DVector};

const TS: f64 = 1e-4;

/// u and ż of the module docs' formula, written out densely.
fn formula(c: &Rafsmc, nominal: &FjmModel, t: f64, x: &[f64], xd: &[f64], xdd: &[f64], z: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let cfg = c.config();
    let n = nominal.n();
    let nx = 4 * n;
    let r = nominal.reduction();
    let t_mat = DMatrix::from_fn(nx, nx, |i, j| {
        if i == j && cfg.consistent_units {
            link_side_scale(r, i)
        } else if i == j {
            1.0
        } else {
            0.0
        }
    });
    let mut p = DMatrix::<f64>::identity(nx, nx);
    if cfg.coordinates == Coordinates::Paper {
        for i in 0..n {
            p[(Block::Q.index(n, i), Block::Theta.index(n, i))] = -1.0;
            p[(Block::Qd.index(n, i), Block::Thetad.index(n, i))] = -1.0;
        }
    }
    let pt = &p * &t_mat;
    let cm = c.surface_matrix();
    let e = &pt * (DVector::from_column_slice(x) - DVector::from_column_slice(xd));
    let sig = e.map(|v| if v == 0.0 { 0.0 } else { v.abs().powf(cfg.gamma).copysign(v) });
    let zv = DVector::from_column_slice(&z[..nx]);
    let s = cm * (&e + &zv * cfg.k);
    let mut ws = PlantWorkspace::new(nominal);
    let mut f = vec![0.0; nx];
    nominal.drift(&mut ws, x, &mut f);
    let w = cm * (&pt * (DVector::from_column_slice(&f) - DVector::from_column_slice(xdd)) + (&e + &sig) * cfg.k);
    let h = match cfg.bound {
        BoundFunction::ErrorNorm => e.norm(),
        BoundFunction::OnePlusErrorNorm => 1.0 + e.norm(),
        // ‖P T x‖: the state in the controller's coordinates and units, as every other norm
        // (P = 1 in fjm's coordinates).
        BoundFunction::StateNorm => (&pt * DVector::from_column_slice(x)).norm(),
        BoundFunction::ErrorNormSquared => e.norm_squared(),
    };
    let (alpha, beta) = (z[nx], z[nx + 1]);
    let gain = cfg.rho + c.c_norm() * (beta + alpha * h);
    let sw = match cfg.switching {
        Switching::Sign => s.map(|v| {
            if v > 0.0 {
                1.0
            } else if v < 0.0 {
                -1.0
            } else {
                0.0
            }
        }),
        Switching::Tanh { epsilon } => s.map(|v| (v / epsilon).tanh()),
        Switching::Sat { epsilon } => s.map(|v| (v / epsilon).clamp(-1.0, 1.0)),
        Switching::Sampled { bandwidth } => s.map(|v| (v * (bandwidth / TS) / gain).tanh()),
        Switching::Paper { p, sigma_min } => {
            let sigma = (1.0 / (1.0 + t.max(0.0).powf(p))).max(sigma_min);
            &s * (gain / (gain * s.norm() + sigma))
        }
    };
    let mut b = DMatrix::zeros(nx, n);
    for (j, bj) in nominal.input_matrix_diag().iter().enumerate() {
        b[(Block::Thetad.index(n, j), j)] = *bj;
    }
    let ctb = cm * &pt * &b;
    let inv = if ctb.nrows() == n { ctb.try_inverse().expect("C P T B invertible") } else { ctb.pseudo_inverse(1e-12).unwrap() };
    let u_raw = inv * (-&s * cfg.mu - &sw * gain - &w);
    let limits = nominal.input_limits();
    let saturated = u_raw.iter().zip(limits).any(|(u, l)| u.abs() > *l);
    let u: Vec<f64> = u_raw.iter().zip(limits).map(|(u, l)| u.clamp(-l, *l)).collect();
    let ssw = s.dot(&sw);
    let a = &cfg.adaptation;
    let adapt = !(a.freeze_when_saturated && saturated) && s.norm() >= a.dead_zone;
    let (da, db) = if adapt { (a.k1 * c.c_norm() * ssw * h, a.k2 * c.c_norm() * ssw) } else { (0.0, 0.0) };
    let (da, db) = (da - a.leakage * alpha, db - a.leakage * beta);
    let project = |val: f64, d: f64| if (val <= 0.0 && d < 0.0) || a.max.is_some_and(|m| val >= m && d > 0.0) { 0.0 } else { d };
    let mut zdot: Vec<f64> = (&e + &sig).iter().copied().collect();
    zdot.push(project(alpha, da));
    zdot.push(project(beta, db));
    (u, zdot)
}

fn close(what: &str, got: &[f64], want: &[f64]) {
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= 1e-12 * scale, "{what}[{i}]: {g:e} vs formula {w:e} (scale {scale:e})");
    }
}

fn configs() -> Vec<(&'static str, RafsmcConfig)> {
    let base = RafsmcConfig::default();
    vec![
        ("default", base.clone()),
        ("paper_exact", RafsmcConfig::paper_exact()),
        ("paper coordinates", RafsmcConfig { coordinates: Coordinates::Paper, ..base.clone() }),
        (
            "tanh, state norm",
            RafsmcConfig { switching: Switching::Tanh { epsilon: 0.05 }, bound: BoundFunction::StateNorm, ..base.clone() },
        ),
        (
            "sat, 1 + ‖e‖, γ = 0.3",
            RafsmcConfig {
                switching: Switching::Sat { epsilon: 0.02 },
                bound: BoundFunction::OnePlusErrorNorm,
                gamma: 0.3,
                ..base.clone()
            },
        ),
        (
            "paper smoothing, ‖e‖², γ = 0.95",
            RafsmcConfig {
                switching: Switching::Paper { p: 2.0, sigma_min: 0.01 },
                bound: BoundFunction::ErrorNormSquared,
                gamma: 0.95,
                ..base.clone()
            },
        ),
        ("literal 2n × 4n", RafsmcConfig { literal_2n: true, ..base }),
    ]
}

/// Errors added to the reference: zero entries, subnormal, tiny, order one and huge ones.
fn error_sets(nx: usize) -> Vec<Vec<f64>> {
    let pattern = [0.0, 5e-324, -1e-310, 1e-200, -3e-9, 2e-4, -0.05, 0.7, -3.0, 1e3, -1e150, 0.0];
    let mut sets: Vec<Vec<f64>> = (0..3).map(|shift| (0..nx).map(|k| pattern[(k * 5 + shift) % pattern.len()]).collect()).collect();
    sets.push((0..nx).map(|k| 0.01 * ((k as f64 * 1.37).sin())).collect());
    sets.push(vec![0.0; nx]);
    sets
}

fn check_model(label: &str, nominal: &FjmModel, q0: &[f64]) {
    let n = nominal.n();
    let nx = 4 * n;
    let mut ws = PlantWorkspace::new(nominal);
    let (xd, _) = nominal.equilibrium(&mut ws, q0);
    let xdd: Vec<f64> = (0..nx).map(|k| 0.1 * (k as f64 + 1.0).cos()).collect();
    for (name, cfg) in configs() {
        let mut c = Rafsmc::for_period(cfg, nominal.clone(), q0, TS, &[]).unwrap_or_else(|e| panic!("{label}/{name}: {e}"));
        for (j, err) in error_sets(nx).iter().enumerate() {
            let x: Vec<f64> = xd.iter().zip(err).map(|(a, b)| a + b).collect();
            let rs = ReferenceSample { x_des: &xd, xdot_des: &xdd };
            let mut z = vec![0.0; c.n_internal()];
            c.init_internal(0.0, &x, &rs, &mut z);
            for (k, zk) in z[..nx].iter_mut().enumerate() {
                *zk += 1e-3 * (k as f64 * 0.7).sin();
            }
            z[nx] = 0.3;
            z[nx + 1] = 0.2;
            let (mut u, mut zdot) = (vec![0.0; n], vec![0.0; nx + 2]);
            c.compute(0.5, &x, &rs, &z, &mut u, &mut zdot);
            let (u_ref, zdot_ref) = formula(&c, nominal, 0.5, &x, &xd, &xdd, &z);
            let what = format!("{label}/{name}/errors {j}");
            assert!(u.iter().chain(&zdot).all(|v| v.is_finite()) || err.iter().any(|v| v.abs() > 1e100), "{what}: non-finite");
            if u_ref.iter().chain(&zdot_ref).all(|v| v.is_finite()) {
                close(&format!("{what} u"), &u, &u_ref);
                close(&format!("{what} ż (e + sig(e)^γ)"), &zdot[..nx], &zdot_ref[..nx]);
                close(&format!("{what} α̂', β̂'"), &zdot[nx..], &zdot_ref[nx..]);
            }
        }
    }
}

#[test]
fn compute_matches_the_dense_formula_on_planar2() {
    let nominal = FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap();
    check_model("planar2", &nominal, &[0.3, -0.4]);
}

#[test]
fn compute_matches_the_dense_formula_on_a_seven_link_chain() {
    let rigid = fjm_testkit::models::rod_chain(7, 0.8, 0.15);
    let nominal = FjmModel::new(rigid, vec![fjm_testkit::models::planar2_drive(1.0, 1.0); 7]).unwrap();
    check_model("chain7", &nominal, &[0.2, -0.3, 0.4, -0.1, 0.5, -0.6, 0.1]);
}
