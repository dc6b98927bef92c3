//! Property checks any loaded model must pass.

use fjm_dynamics::{aba, bias, crba, rnea, Model, Workspace};
use nalgebra::{DMatrix, DVector};

/// D(q) symmetric positive definite, rnea(q, v, a) = D a + bias(q, v), and aba inverting rnea,
/// at three deterministic states; `what` names the model in a failure.
///
/// Tolerances: D symmetric to 1e-12 of its largest entry, rnea against D a + bias to 1e-9 of
/// the largest torque (two summation orders over up to ~50 bodies), aba to 1e-6 relative to
/// each acceleration (a solve with D, whose condition number reaches ~1e6 on vendor trees
/// with light fingers next to heavy arms).
pub fn consistent_dynamics(m: &Model<f64>, what: &str) {
    let n = m.nv();
    let mut ws = Workspace::new(m);
    let mut d = DMatrix::zeros(n, n);
    for k in 0..3 {
        let q: Vec<f64> = (0..n).map(|i| 0.3 * ((i * 7 + k * 3) as f64).sin()).collect();
        let v: Vec<f64> = (0..n).map(|i| 0.5 * ((i * 5 + k) as f64).cos()).collect();
        let a: Vec<f64> = (0..n).map(|i| ((i + 2 * k) as f64 * 0.37).sin()).collect();
        crba(m, &mut ws, &q, &mut d);
        assert!((&d - d.transpose()).abs().max() <= 1e-12 * d.abs().max(), "{what}: D not symmetric");
        assert!(d.clone().cholesky().is_some(), "{what}: D not positive definite at q = {q:?}");
        let mut tau = vec![0.0; n];
        let mut b = vec![0.0; n];
        rnea(m, &mut ws, &q, &v, &a, &mut tau);
        bias(m, &mut ws, &q, &v, &mut b);
        let da = &d * DVector::from_column_slice(&a);
        let scale = 1.0 + tau.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for i in 0..n {
            assert!((tau[i] - da[i] - b[i]).abs() < 1e-9 * scale, "{what}: rnea ≠ D a + bias at {i}");
        }
        let mut acc = vec![0.0; n];
        aba(m, &mut ws, &q, &v, &tau, &mut acc);
        for i in 0..n {
            assert!((acc[i] - a[i]).abs() < 1e-6 * (1.0 + a[i].abs()), "{what}: aba(rnea) ≠ a at {i}: {} vs {}", acc[i], a[i]);
        }
    }
}
