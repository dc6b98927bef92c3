//! Linearization of the nominal plant `ẋ = f(x, U)` (no disturbance, no saturation) and
//! its modes.
//!
//! - [`linearize`]: central finite differences, step `h_j = ε^{1/3} max(1, |z_j|)` per entry.
//! - [`linearize_exact`]: forward-mode dual numbers through the generic-scalar ABA (exact to
//!   rounding).
//! - [`modal_analysis`]: eigenvalues (faer), natural frequencies `ω_n = |λ|`, damping ratios
//!   `ζ = −Re λ / |λ|`, and a fixed RK4 step.
//!
//! **RK4 step rule.** For each eigenvalue λ with `Re λ ≤ 0`, `h_stab(λ)` is the largest `h`
//! with `|R(hλ)| ≤ 1` along the ray of λ, where `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24`
//! (computed by bisection: 2.785/|λ| on the negative real axis, 2√2/|λ| ≈ 2.83/|λ| on the
//! imaginary axis). Eigenvalues with `Re λ > 0` (physically unstable, e.g. an inverted
//! pendulum) use 2.83/|λ|, an accuracy bound; λ ≈ 0 is ignored. The stability limit is
//! `min_λ h_stab(λ)` and the **recommended step is half of it** (≈ 1.4/max|λ|). This is a
//! stability bound with a 2× margin; for accuracy on the fastest mode a smaller step may be
//! wanted.

use fjm_dynamics::{Model, Workspace};
use nalgebra::DMatrix;
use num_dual::Dual64;

use crate::fjm_model::{FjmModel, Input, PlantWorkspace};

/// A linearization `δẋ = A δx + B δU` at `(x, U)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// The operating state (4n).
    pub x: Vec<f64>,
    /// The operating input (n).
    pub u: Vec<f64>,
    /// `f(x, U)` at the operating point (zero at an equilibrium).
    pub f: Vec<f64>,
    /// `∂f/∂x` (4n × 4n).
    pub a: DMatrix<f64>,
    /// `∂f/∂U` (4n × n).
    pub b: DMatrix<f64>,
}

impl Linearization {
    /// Modes of `A`; see [`modal_analysis`].
    ///
    /// # Errors
    /// As [`modal_analysis`].
    pub fn modes(&self) -> Result<ModalAnalysis, LinearizeError> {
        modal_analysis(&self.a)
    }
}

/// Why the modes could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LinearizeError {
    /// The matrix has NaN or infinite entries.
    #[error("matrix entry ({row}, {col}) is not finite")]
    NonFinite {
        /// Row.
        row: usize,
        /// Column.
        col: usize,
    },
    /// The matrix is not square.
    #[error("expected a square matrix, got {rows} x {cols}")]
    NotSquare {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
    },
    /// The eigenvalue iteration did not converge.
    #[error("eigenvalue computation failed: {message}")]
    Eigen {
        /// faer's error.
        message: String,
    },
}

/// Central finite-difference Jacobians of the nominal, unsaturated `f(x, U)` at `(x, u)`.
///
/// # Panics
/// If `x` is not 4n or `u` not n long.
pub fn linearize(model: &FjmModel, x: &[f64], u: &[f64]) -> Linearization {
    let (n, nx) = (model.n(), model.nx());
    assert_eq!(x.len(), nx, "x: expected nx = {nx}, got {}", x.len());
    assert_eq!(u.len(), n, "u: expected n = {n}, got {}", u.len());
    let mut ws = PlantWorkspace::new(model);
    let mut f0 = vec![0.0; nx];
    model.derivatives_unsaturated(&mut ws, x, u, &mut f0);
    let (mut xp, mut up) = (x.to_vec(), u.to_vec());
    let (mut fp, mut fm) = (vec![0.0; nx], vec![0.0; nx]);
    let eps3 = f64::EPSILON.cbrt();
    let mut a = DMatrix::zeros(nx, nx);
    for j in 0..nx {
        let h = eps3 * x[j].abs().max(1.0);
        xp[j] = x[j] + h;
        model.derivatives_unsaturated(&mut ws, &xp, u, &mut fp);
        xp[j] = x[j] - h;
        model.derivatives_unsaturated(&mut ws, &xp, u, &mut fm);
        xp[j] = x[j];
        for i in 0..nx {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let mut b = DMatrix::zeros(nx, n);
    for j in 0..n {
        let h = eps3 * u[j].abs().max(1.0);
        up[j] = u[j] + h;
        model.derivatives_unsaturated(&mut ws, x, &up, &mut fp);
        up[j] = u[j] - h;
        model.derivatives_unsaturated(&mut ws, x, &up, &mut fm);
        up[j] = u[j];
        for i in 0..nx {
            b[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    Linearization { x: x.to_vec(), u: u.to_vec(), f: f0, a, b }
}

/// Exact Jacobians by forward-mode dual numbers (one dual evaluation per column) of the
/// nominal, unsaturated `f(x, U)` at `(x, u)`.
///
/// # Panics
/// If `x` is not 4n or `u` not n long.
pub fn linearize_exact(model: &FjmModel, x: &[f64], u: &[f64]) -> Linearization {
    let (n, nx) = (model.n(), model.nx());
    assert_eq!(x.len(), nx, "x: expected nx = {nx}, got {}", x.len());
    assert_eq!(u.len(), n, "u: expected n = {n}, got {}", u.len());
    let rigid: Model<Dual64> = model.rigid().cast();
    let mut ws = Workspace::new(&rigid);
    let mut xd: Vec<Dual64> = x.iter().map(|&v| Dual64::from_re(v)).collect();
    let mut ud: Vec<Dual64> = u.iter().map(|&v| Dual64::from_re(v)).collect();
    let mut tau = vec![Dual64::from_re(0.0); n];
    let mut out = vec![Dual64::from_re(0.0); nx];
    let mut a = DMatrix::zeros(nx, nx);
    let mut b = DMatrix::zeros(nx, n);
    let mut f = vec![0.0; nx];
    for j in 0..nx + n {
        if j < nx {
            xd[j].eps = 1.0;
        } else {
            ud[j - nx].eps = 1.0;
        }
        model.rhs_generic(&rigid, &mut ws, &mut tau, &xd, Input::Raw(&ud), None, &mut out);
        for i in 0..nx {
            if j < nx {
                a[(i, j)] = out[i].eps;
            } else {
                b[(i, j - nx)] = out[i].eps;
            }
            f[i] = out[i].re;
        }
        if j < nx {
            xd[j].eps = 0.0;
        } else {
            ud[j - nx].eps = 0.0;
        }
    }
    Linearization { x: x.to_vec(), u: u.to_vec(), f, a, b }
}

/// An eigenvalue `re + i·im`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eigenvalue {
    /// Real part \[1/s\].
    pub re: f64,
    /// Imaginary part \[rad/s\].
    pub im: f64,
}

impl Eigenvalue {
    /// `|λ|`.
    pub fn abs(&self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// One mode: a complex pair (represented by its `Im > 0` member) or a real eigenvalue.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// The eigenvalue (`im > 0` for a pair).
    pub eigenvalue: Eigenvalue,
    /// True for a complex pair.
    pub oscillatory: bool,
    /// `ω_n = |λ|` \[rad/s\].
    pub natural_frequency: f64,
    /// `ζ = −Re λ / |λ|`; `None` for λ ≈ 0.
    pub damping_ratio: Option<f64>,
}

/// Eigenvalues of a linearization, its modes and a fixed RK4 step (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct ModalAnalysis {
    /// All eigenvalues, sorted by `|λ|` then `im`.
    pub eigenvalues: Vec<Eigenvalue>,
    /// Modes, sorted by natural frequency.
    pub modes: Vec<Mode>,
    /// `max |λ|`.
    pub max_abs: f64,
    /// `min_λ h_stab(λ)` \[s\] (+∞ if every eigenvalue is ≈ 0).
    pub rk4_stability_limit: f64,
    /// Half the stability limit \[s\].
    pub recommended_rk4_step: f64,
}

/// `|R(z)|` of classical RK4 for `z = s·(re + i·im)`.
fn rk4_amplification(re: f64, im: f64) -> f64 {
    // R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 by Horner: 1 + z(1 + z/2(1 + z/3(1 + z/4)))
    let (mut pr, mut pi) = (1.0, 0.0);
    for k in [4.0, 3.0, 2.0, 1.0] {
        // p ← 1 + (z / k) p
        let (zr, zi) = (re / k, im / k);
        let (nr, ni) = (zr * pr - zi * pi, zr * pi + zi * pr);
        pr = 1.0 + nr;
        pi = ni;
    }
    pr.hypot(pi)
}

/// Largest `h` with `|R(hλ)| ≤ 1` on `(0, h]` along the ray of λ (`Re λ ≤ 0`, `λ ≠ 0`).
pub fn rk4_stability_step(lambda: Eigenvalue) -> f64 {
    let m = lambda.abs();
    if m == 0.0 {
        return f64::INFINITY;
    }
    if lambda.re > 0.0 {
        return 2.0 * std::f64::consts::SQRT_2 / m;
    }
    let (dr, di) = (lambda.re / m, lambda.im / m);
    let stable = |rho: f64| rk4_amplification(rho * dr, rho * di) <= 1.0 + 1e-12;
    // Scan in |z| to the first unstable point, then bisect.
    let mut lo = 0.0;
    let mut hi = f64::NAN;
    let mut rho = 0.01;
    while rho <= 4.0 {
        if !stable(rho) {
            hi = rho;
            break;
        }
        lo = rho;
        rho += 0.01;
    }
    if hi.is_nan() {
        return lo / m;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo / m
}

/// Eigenvalues of a square real matrix (faer's real Schur form), unsorted.
///
/// # Errors
/// [`LinearizeError`] for a non-square or non-finite matrix or a failed iteration.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<nalgebra::Complex<f64>>, LinearizeError> {
    let (rows, cols) = a.shape();
    if rows != cols {
        return Err(LinearizeError::NotSquare { rows, cols });
    }
    if let Some(k) = a.iter().position(|v| !v.is_finite()) {
        return Err(LinearizeError::NonFinite { row: k % rows, col: k / rows });
    }
    if rows == 0 {
        return Ok(Vec::new());
    }
    let b = balance(a);
    let m = faer::Mat::<f64>::from_fn(rows, cols, |i, j| b[(i, j)]);
    let ev = m.eigenvalues().map_err(|e| LinearizeError::Eigen { message: format!("{e:?}") })?;
    Ok(ev.iter().map(|c| nalgebra::Complex::new(c.re, c.im)).collect())
}

/// A diagonal similarity `D⁻¹ A D` (powers of 2, so exact) that makes every row and column of
/// about the same norm (Parlett and Reinsch; LAPACK's `gebal` without permutations): the
/// eigenvalues are unchanged, and the QR iteration converges on matrices whose entries span
/// many orders of magnitude (a 44-DoF tree with light fingers), where it otherwise stalls.
fn balance(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut b = a.clone();
    let radix = 2.0f64;
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += b[(j, i)].abs();
                    r += b[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / radix {
                cc *= radix;
                rr /= radix;
                f *= radix;
            }
            while cc >= rr * radix {
                cc /= radix;
                rr *= radix;
                f /= radix;
            }
            if (cc + rr) < 0.95 * s {
                converged = false;
                for j in 0..n {
                    b[(i, j)] /= f;
                    b[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    b
}

/// Eigenvalues of `a` ([`eigenvalues`]: balanced, faer), modes and the RK4 step rule of the module docs.
///
/// # Errors
/// [`LinearizeError`] for a non-square or non-finite matrix or a failed iteration.
pub fn modal_analysis(a: &DMatrix<f64>) -> Result<ModalAnalysis, LinearizeError> {
    let mut eigenvalues: Vec<Eigenvalue> = self::eigenvalues(a)?.iter().map(|c| Eigenvalue { re: c.re, im: c.im }).collect();
    eigenvalues.sort_by(|x, y| x.abs().total_cmp(&y.abs()).then(x.im.total_cmp(&y.im)));
    let max_abs = eigenvalues.iter().map(Eigenvalue::abs).fold(0.0, f64::max);
    let tol = 1e-9 * max_abs.max(1e-300);
    let mut modes = Vec::new();
    let mut limit = f64::INFINITY;
    for &l in &eigenvalues {
        let w = l.abs();
        if w > tol {
            limit = limit.min(rk4_stability_step(l));
        }
        let oscillatory = l.im.abs() > tol;
        if oscillatory && l.im < 0.0 {
            continue;
        }
        modes.push(Mode { eigenvalue: l, oscillatory, natural_frequency: w, damping_ratio: (w > tol).then(|| -l.re / w) });
    }
    modes.sort_by(|x, y| x.natural_frequency.total_cmp(&y.natural_frequency));
    Ok(ModalAnalysis { eigenvalues, modes, max_abs, rk4_stability_limit: limit, recommended_rk4_step: 0.5 * limit })
}
