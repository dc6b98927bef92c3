//! The sampled-data check of a controller before a run: the linearized closed loop under a
//! zero-order hold at the control period, at a static equilibrium of the nominal model.
//!
//! A controller's smooth part linearized at the hold point `(x*, U*)` (switching terms at
//! `s = 0` replaced by their slope, `sig(·)^γ` dropped) is a [`LinearLaw`]:
//!
//! ```text
//! δU = Kx δx + Kz δζ,      δζ̇ = Ax δx + Az δζ
//! ```
//!
//! (ζ: the internal states that feed back; RAFSMC uses `ζ = C z`, n of them). The plant
//! `δẋ = A δx + B δU` (exact Jacobians) is discretized with the hold,
//! `Φ = e^{A Ts}`, `Γ = ∫₀^Ts e^{A τ} dτ B` (one exponential of `[[A, B], [0, 0]] Ts`), and the
//! controller's internal states advance as the loop does (`ζ ← ζ + Ts ζ̇`):
//!
//! ```text
//! [δx; δζ]⁺ = [[Φ + Γ Kx, Γ Kz], [Ts Ax, I + Ts Az]] [δx; δζ]
//! ```
//!
//! **Verdict.** `unstable` when the spectral radius of that matrix exceeds 1; `marginal` when it
//! is within 1e-9 of 1, or when the continuous closed loop has a mode with `|λ| Ts >`
//! [`MARGINAL_POLE_TS`] (the sampled loop cannot resolve it, and on vendor arms the nonlinear
//! loop diverges beyond it even where the linear sampled loop is still stable); `stable`
//! otherwise. The mode's joint is the largest link-or-motor component of its eigenvector.

use fjm_plant::{eigenvalues, linearize_exact, FjmModel, PlantWorkspace};
use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

pub use crate::controller::{numerical_law, LinearLaw};
use crate::error::ControlError;

/// Above this `|λ| · Ts` a continuous closed-loop mode is "marginal" under sampling.
pub const MARGINAL_POLE_TS: f64 = 1.0;

/// The verdict of the check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every sampled mode decays and no continuous mode is too fast for the rate.
    Stable,
    /// On the edge (module docs).
    Marginal,
    /// A sampled mode grows.
    Unstable,
}

/// What the check found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SampledLoopReport {
    /// Control period Ts \[s\].
    pub ts: f64,
    /// Spectral radius of the sampled closed loop.
    pub spectral_radius: f64,
    /// Largest `|λ|` of the continuous closed loop \[1/s\].
    pub fastest_continuous: f64,
    /// `fastest_continuous · Ts`.
    pub fastest_continuous_ts: f64,
    /// The joint (index) the critical mode lives on: the worst sampled mode when unstable or
    /// on the unit circle, else the fastest continuous mode.
    pub joint: usize,
    /// The verdict.
    pub verdict: Verdict,
}

impl SampledLoopReport {
    /// The smallest control rate \[Hz\] at which the fastest continuous mode meets
    /// `|λ| Ts ≤ target`.
    pub fn rate_for(&self, target: f64) -> f64 {
        self.fastest_continuous / target
    }
}

fn eig(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ControlError> {
    eigenvalues(a).map_err(|e| ControlError::InvalidParameter { name: "sampled-data check".into(), reason: e.to_string() })
}

/// The component with the largest magnitude of an eigenvector of `a` for the eigenvalue
/// `lambda` (two steps of inverse iteration), mapped to a joint (`index % n`, state part only).
fn eigen_joint(a: &DMatrix<f64>, lambda: Complex<f64>, n: usize) -> usize {
    let dim = a.nrows();
    let shift = lambda + Complex::new(1e-9 * (1.0 + lambda.norm()), 1e-9 * (1.0 + lambda.norm()));
    let m = DMatrix::from_fn(dim, dim, |i, j| Complex::new(a[(i, j)], 0.0) - if i == j { shift } else { Complex::new(0.0, 0.0) });
    let lu = m.lu();
    let mut v = DVector::from_fn(dim, |i, _| Complex::new(1.0 + 0.01 * i as f64, 0.0));
    for _ in 0..3 {
        match lu.solve(&v) {
            Some(w) => {
                let norm = w.norm();
                if !(norm.is_finite() && norm > 0.0) {
                    break;
                }
                v = w / Complex::new(norm, 0.0);
            }
            None => break,
        }
    }
    (0..(4 * n).min(dim)).max_by(|&i, &j| v[i].norm().total_cmp(&v[j].norm())).map_or(0, |k| k % n)
}

/// Checks the sampled closed loop of `law` on the nominal model at the static equilibrium
/// `x_eq` (module docs).
///
/// # Errors
/// A non-finite law or period, or a failed eigenvalue iteration.
pub fn sampled_loop_check(nominal: &FjmModel, law: &LinearLaw, x_eq: &[f64], ts: f64) -> Result<SampledLoopReport, ControlError> {
    let n = nominal.n();
    let nx = 4 * n;
    let m = law.du_dz.ncols();
    if !(ts.is_finite() && ts > 0.0) {
        return Err(ControlError::InvalidParameter { name: "control period".into(), reason: format!("must be > 0, got {ts}") });
    }
    let finite = |a: &DMatrix<f64>| a.iter().all(|v| v.is_finite());
    if !(finite(&law.du_dx) && finite(&law.du_dz) && finite(&law.dzdot_dx) && finite(&law.dzdot_dz)) {
        return Err(ControlError::InvalidParameter {
            name: "sampled-data check".into(),
            reason: "the controller's linearization at the start of the reference is not finite".into(),
        });
    }
    let mut ws = PlantWorkspace::new(nominal);
    let q = &x_eq[..n];
    let (xe, ue) = nominal.equilibrium(&mut ws, q);
    let lin = linearize_exact(nominal, &xe, &ue);
    let (a, b) = (&lin.a, &lin.b);
    // Continuous closed loop.
    let dim = nx + m;
    let mut acl = DMatrix::zeros(dim, dim);
    acl.view_mut((0, 0), (nx, nx)).copy_from(&(a + b * &law.du_dx));
    acl.view_mut((0, nx), (nx, m)).copy_from(&(b * &law.du_dz));
    acl.view_mut((nx, 0), (m, nx)).copy_from(&law.dzdot_dx);
    acl.view_mut((nx, nx), (m, m)).copy_from(&law.dzdot_dz);
    let cont = eig(&acl)?;
    let (fast_idx, fastest) =
        cont.iter().enumerate().map(|(k, l)| (k, l.norm())).fold((0, 0.0), |acc, v| if v.1 > acc.1 { v } else { acc });
    // Zero-order hold.
    let mut big = DMatrix::zeros(nx + n, nx + n);
    big.view_mut((0, 0), (nx, nx)).copy_from(&(a * ts));
    big.view_mut((0, nx), (nx, n)).copy_from(&(b * ts));
    let ex = big.exp();
    let phi = ex.view((0, 0), (nx, nx)).into_owned();
    let gam = ex.view((0, nx), (nx, n)).into_owned();
    let mut ad = DMatrix::zeros(dim, dim);
    ad.view_mut((0, 0), (nx, nx)).copy_from(&(&phi + &gam * &law.du_dx));
    ad.view_mut((0, nx), (nx, m)).copy_from(&(&gam * &law.du_dz));
    ad.view_mut((nx, 0), (m, nx)).copy_from(&(&law.dzdot_dx * ts));
    ad.view_mut((nx, nx), (m, m)).copy_from(&(DMatrix::identity(m, m) + &law.dzdot_dz * ts));
    let disc = eig(&ad)?;
    let (worst_idx, rho) = disc.iter().enumerate().map(|(k, l)| (k, l.norm())).fold((0, 0.0), |acc, v| if v.1 > acc.1 { v } else { acc });
    let verdict = if rho > 1.0 + 1e-9 {
        Verdict::Unstable
    } else if rho >= 1.0 - 1e-9 || fastest * ts > MARGINAL_POLE_TS {
        Verdict::Marginal
    } else {
        Verdict::Stable
    };
    let joint = if verdict == Verdict::Unstable || rho >= 1.0 - 1e-9 {
        eigen_joint(&ad, disc[worst_idx], n)
    } else {
        cont.get(fast_idx).map_or(0, |&l| eigen_joint(&acl, l, n))
    };
    Ok(SampledLoopReport { ts, spectral_radius: rho, fastest_continuous: fastest, fastest_continuous_ts: fastest * ts, joint, verdict })
}
