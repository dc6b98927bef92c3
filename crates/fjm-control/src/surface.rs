//! Sliding-surface design (docs/controller.md, docs/deviations.md §3), with gravity, and aware of the
//! control period.
//!
//! Per joint, with link-side units (motor entries scaled by r: `e_m = r (θm − θm_d)`) and the
//! normalisation `c4 = 1` (s in link-side rad/s), the surface `s_i = c1 e_q + c2 e_m + c3 ė_q +
//! ė_m` constrains joint i of the nominal FJM linearized at the static equilibrium holding the
//! links at `q`, the other links free:
//!
//! ```text
//! ë_q = −(a + g) e_q + a e_m − β ė_q,   ė_m = −(c1 e_q + c2 e_m + c3 ė_q)   on s = 0
//! a = Ks (D⁻¹)_ii,   g = (D⁻¹ ∂g/∂q)_ii,   β = b_l (D⁻¹)_ii
//! ```
//!
//! whose characteristic polynomial is
//! `λ³ + (β + c2) λ² + (β c2 + a c3 + a + g) λ + (a + g) c2 + a c1`; matching it to the wanted
//! poles gives `c1, c2, c3` in closed form ([`place_joint`]). `(D⁻¹)_ii` rather than `1/D_ii`: a joint's spring sees the inertia with
//! the other links free to move, which on a chain with aligned axes is up to 10× smaller.
//!
//! **Pole limit.** A pole is only as fast as the controller's sampling allows. The default
//! [`SurfaceSpec::Scaled`] places joint i's poles at `w_i = min(κ ω_i, w_max)` in a
//! third-order Butterworth pattern (`ω_i = √(a_i)`, the joint's frequency), and with a control
//! period Ts lowers `w_max` from `pole_limit / Ts` until the **coupled** zero dynamics (all
//! joints, full D⁻¹ and ∂g/∂q, eigenvalues by faer) have `max |λ| · Ts ≤ pole_limit` (0.4 by
//! default), at `q` and at every configuration of `along` (samples of the reference: the
//! inertia a joint sees changes along a motion, by 4× on a light arm), and are stable there.
//! Measured on vendor arms, the sampled loop diverges once `max |λ| · Ts` exceeds about 1
//! (docs/controller.md).

use fjm_dynamics::crba;
use fjm_plant::{eigenvalues, linearize_exact, Block, FjmModel, PlantWorkspace};
use nalgebra::{Complex, DMatrix, DVectorView, DVectorViewMut};
use serde::{Deserialize, Serialize};

use crate::error::ControlError;

/// The diagonals of C1…C4.
type Diagonals = [Vec<f64>; 4];
/// Three poles of one joint.
type Poles = [Complex<f64>; 3];

/// The default pole limit `max |λ| · Ts` of [`SurfaceSpec::Scaled`].
pub const DEFAULT_POLE_LIMIT: f64 = 0.4;

fn default_pole_limit() -> f64 {
    DEFAULT_POLE_LIMIT
}

/// How the surface matrix C is chosen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SurfaceSpec {
    /// Zero-dynamics poles a multiple `kappa` of each joint's frequency `ω_i = √(Ks_i (D⁻¹)_ii)`
    /// in a third-order Butterworth pattern `w_i {−1, −½ ± j√3/2}`, `w_i = min(κ ω_i, w_max)`,
    /// `w_max` such that the coupled zero dynamics have `max |λ| Ts ≤ pole_limit` (the default:
    /// κ = 2.5, pole_limit = 0.4).
    Scaled {
        /// Multiple of the joint frequency.
        kappa: f64,
        /// Largest `|λ| · Ts` of a zero-dynamics pole (`inf`: no limit). Used only when the
        /// control period is known (always in a scenario).
        #[serde(default = "default_pole_limit")]
        pole_limit: f64,
    },
    /// The same three poles for every joint, given as `[re, im]` pairs (complex poles in
    /// conjugate pairs; e.g. `[[-20, 0], [-6, 16], [-6, -16]]`, the rotflex example). No pole
    /// limit: the pre-run check judges them.
    Poles {
        /// Three poles `[re, im]`.
        poles: Vec<[f64; 2]>,
    },
    /// C given directly as four diagonal blocks (link-side units when `consistent_units`).
    Explicit {
        /// Diagonal of C1 (n).
        c1: Vec<f64>,
        /// Diagonal of C2 (n).
        c2: Vec<f64>,
        /// Diagonal of C3 (n).
        c3: Vec<f64>,
        /// Diagonal of C4 (n).
        c4: Vec<f64>,
    },
}

impl Default for SurfaceSpec {
    fn default() -> Self {
        SurfaceSpec::Scaled { kappa: 2.5, pole_limit: DEFAULT_POLE_LIMIT }
    }
}

/// The designed surface and what the design saw.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceDesign {
    /// C = [C1 C2 C3 C4] (n × 4n, block-diagonal), acting on the link-side-scaled error
    /// `e = T x̂`.
    pub c: DMatrix<f64>,
    /// Joint frequencies `ω_i = √(Ks_i (D⁻¹)_ii)` at the design configuration.
    pub joint_frequency: Vec<f64>,
    /// The three wanted poles per joint (empty for an explicit C).
    pub poles: Vec<[Complex<f64>; 3]>,
    /// Per joint: its poles were lowered to the pole limit.
    pub limited: Vec<bool>,
    /// The pole limit in rad/s (`pole_limit / Ts`), when one applied.
    pub pole_limit_rad_s: Option<f64>,
}

impl SurfaceDesign {
    /// Block `k` (0…3) of C, n × n.
    pub fn block(&self, k: usize) -> DMatrix<f64> {
        let n = self.c.nrows();
        self.c.columns(k * n, n).into_owned()
    }

    /// C is block-diagonal (every block diagonal).
    pub fn is_block_diagonal(&self) -> bool {
        is_block_diagonal(&self.c)
    }
}

/// Whether every n × n block of an n × 4n matrix is diagonal.
pub fn is_block_diagonal(c: &DMatrix<f64>) -> bool {
    let n = c.nrows();
    (0..n).all(|i| (0..c.ncols()).all(|j| j % n == i || c[(i, j)] == 0.0))
}

/// The four diagonals of an n × 4n `C` whose every n × n block is diagonal, one block after
/// the other (4n entries, for [`apply_c`]); empty if a block is not diagonal.
pub(crate) fn block_diagonals(c: &DMatrix<f64>) -> Vec<f64> {
    let n = c.nrows();
    if c.ncols() != 4 * n || !is_block_diagonal(c) {
        return Vec::new();
    }
    (0..4).flat_map(|blk| (0..n).map(move |i| (blk, i))).map(|(blk, i)| c[(i, blk * n + i)]).collect()
}

/// `out = C v`: per-joint sums when C is block-diagonal (`c_diag`: its four diagonals one
/// after the other, in the order of v's blocks), else a dense product. Does not allocate.
#[inline]
pub(crate) fn apply_c(c_diag: &[f64], c: &DMatrix<f64>, v: &[f64], out: &mut [f64]) {
    let n = c_diag.len() / 4;
    if n > 0 && out.len() == n {
        let (d0, rest) = c_diag.split_at(n);
        let (d1, rest) = rest.split_at(n);
        let (d2, d3) = rest.split_at(n);
        let (v0, rest) = v[..4 * n].split_at(n);
        let (v1, rest) = rest.split_at(n);
        let (v2, v3) = rest.split_at(n);
        for i in 0..n {
            out[i] = d0[i] * v0[i] + d1[i] * v1[i] + d2[i] * v2[i] + d3[i] * v3[i];
        }
    } else {
        let mut o = DVectorViewMut::from_slice(out, c.nrows());
        o.gemv(1.0, c, &DVectorView::from_slice(v, c.ncols()), 0.0);
    }
}

/// The coefficients `(c1, c2, c3)` placing the three poles of one isolated joint (c4 = 1):
/// `D ë_q = Ks (e_m − e_q) − G e_q − b_l ė_q` with `a = Ks/D`, `g = G/D` (gravity stiffness),
/// `beta = b_l/D`; characteristic polynomial `λ³ + (β + c2) λ² + (β c2 + a c3 + a + g) λ +
/// (a + g) c2 + a c1`.
pub fn place_joint(a: f64, g: f64, beta: f64, poles: &[Complex<f64>; 3]) -> (f64, f64, f64) {
    let [s1, s2, s3] = poly3(poles);
    let c2 = s1 - beta;
    let c3 = (s2 - beta * c2 - a - g) / a;
    let c1 = (s3 - (a + g) * c2) / a;
    (c1, c2, c3)
}

/// `(λ − p1)(λ − p2)(λ − p3) = λ³ + s1 λ² + s2 λ + s3`.
fn poly3(p: &[Complex<f64>; 3]) -> [f64; 3] {
    let (p1, p2, p3) = (p[0], p[1], p[2]);
    [-(p1 + p2 + p3).re, (p1 * p2 + p1 * p3 + p2 * p3).re, -(p1 * p2 * p3).re]
}

fn to_poles(spec: &[[f64; 2]]) -> Result<[Complex<f64>; 3], ControlError> {
    if spec.len() != 3 {
        return Err(ControlError::InvalidParameter {
            name: "surface.poles".into(),
            reason: format!("expected 3 poles, got {}", spec.len()),
        });
    }
    let p: Vec<Complex<f64>> = spec.iter().map(|p| Complex::new(p[0], p[1])).collect();
    if p.iter().any(|p| p.re >= 0.0 || !p.re.is_finite() || !p.im.is_finite()) {
        return Err(ControlError::InvalidParameter {
            name: "surface.poles".into(),
            reason: "every pole needs a finite, negative real part".into(),
        });
    }
    let sum = p[0] + p[1] + p[2];
    let prod = p[0] * p[1] * p[2];
    if sum.im.abs() > 1e-9 * (1.0 + sum.norm()) || prod.im.abs() > 1e-9 * (1.0 + prod.norm()) {
        return Err(ControlError::InvalidParameter {
            name: "surface.poles".into(),
            reason: "complex poles must come in conjugate pairs".into(),
        });
    }
    Ok([p[0], p[1], p[2]])
}

/// The diagonal of the nominal mass matrix at the design configuration `q`.
pub(crate) fn inertia_diagonal(nominal: &FjmModel, q: &[f64]) -> Result<Vec<f64>, ControlError> {
    let n = nominal.n();
    if q.len() != n {
        return Err(ControlError::Dimension { what: "design configuration q".into(), expected: n, got: q.len() });
    }
    if q.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::InvalidParameter { name: "design configuration q".into(), reason: "non-finite entry".into() });
    }
    let mut ws = PlantWorkspace::new(nominal);
    let mut d = DMatrix::zeros(n, n);
    crba(nominal.rigid(), ws.rigid(), q, &mut d);
    Ok(d.diagonal().iter().copied().collect())
}

/// The link rows of the nominal linearization at the static equilibrium for `q`, in
/// link-side units: `(A_qq, A_qm, A_qv)` (n × n each; `A_qq = −D⁻¹(Ks + ∂g/∂q)`,
/// `A_qm = D⁻¹ Ks`, `A_qv = −D⁻¹ B_l`).
pub fn link_rows(nominal: &FjmModel, q: &[f64]) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let n = nominal.n();
    let mut ws = PlantWorkspace::new(nominal);
    let (x_eq, u_eq) = nominal.equilibrium(&mut ws, q);
    let lin = linearize_exact(nominal, &x_eq, &u_eq);
    let r = nominal.reduction();
    let a = &lin.a;
    let row = |i| Block::Qd.index(n, i);
    let aqq = DMatrix::from_fn(n, n, |i, j| a[(row(i), Block::Q.index(n, j))]);
    let aqm = DMatrix::from_fn(n, n, |i, j| a[(row(i), Block::Theta.index(n, j))] / r[j]);
    let aqv = DMatrix::from_fn(n, n, |i, j| a[(row(i), Block::Qd.index(n, j))]);
    (aqq, aqm, aqv)
}

/// The Butterworth poles `w {−1, −½ ± j√3/2}`.
fn butterworth(w: f64) -> [Complex<f64>; 3] {
    let h = 3f64.sqrt() / 2.0;
    [Complex::new(-w, 0.0), Complex::new(-0.5 * w, h * w), Complex::new(-0.5 * w, -h * w)]
}

/// Eigenvalues of the coupled zero dynamics on `s = 0` for a block-diagonal C given by its
/// diagonals (states `[e_q, ė_q, e_m]`, 3n).
pub fn coupled_zero_dynamics(
    link: &(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
    c: &[Vec<f64>; 4],
) -> Result<Vec<Complex<f64>>, ControlError> {
    let (aqq, aqm, aqv) = link;
    let n = aqq.nrows();
    let mut z = DMatrix::zeros(3 * n, 3 * n);
    for i in 0..n {
        z[(i, n + i)] = 1.0;
        for j in 0..n {
            z[(n + i, j)] = aqq[(i, j)];
            z[(n + i, n + j)] = aqv[(i, j)];
            z[(n + i, 2 * n + j)] = aqm[(i, j)];
        }
        // ė_m = −(c1 e_q + c3 ė_q + c2 e_m) / c4
        z[(2 * n + i, i)] = -c[0][i] / c[3][i];
        z[(2 * n + i, n + i)] = -c[2][i] / c[3][i];
        z[(2 * n + i, 2 * n + i)] = -c[1][i] / c[3][i];
    }
    eig(&z)
}

/// The largest κ of [`SurfaceSpec::Scaled`]: zero-dynamics poles a million times the joint's
/// own frequency are no design (the bound of `controller.surface.kappa` and `fjm analyze --kappa`).
pub const KAPPA_MAX: f64 = 1e6;

/// Designs C on the nominal model at configuration `q` (module docs); `ts` is the control
/// period (the pole limit of [`SurfaceSpec::Scaled`] applies only when it is given); `along`
/// are further configurations (e.g. samples of the reference) at which the coupled zero
/// dynamics of the same C must also meet the limit and be stable.
pub fn design_surface(
    spec: &SurfaceSpec,
    nominal: &FjmModel,
    q: &[f64],
    ts: Option<f64>,
    along: &[Vec<f64>],
) -> Result<SurfaceDesign, ControlError> {
    let n = nominal.n();
    inertia_diagonal(nominal, q)?;
    for qa in along {
        inertia_diagonal(nominal, qa)?;
    }
    let link = link_rows(nominal, q);
    let links: Vec<_> = std::iter::once(link.clone()).chain(along.iter().map(|qa| link_rows(nominal, qa))).collect();
    let (aqq, aqm, aqv) = &link;
    // Per joint, the other links free: a = Ks (D⁻¹)_ii, g = (D⁻¹ ∂g/∂q)_ii, β = b_l (D⁻¹)_ii.
    let a: Vec<f64> = (0..n).map(|i| aqm[(i, i)]).collect();
    let g: Vec<f64> = (0..n).map(|i| -aqq[(i, i)] - aqm[(i, i)]).collect();
    let beta: Vec<f64> = (0..n).map(|i| -aqv[(i, i)]).collect();
    let freq: Vec<f64> = a.iter().map(|v| v.sqrt()).collect();
    if freq.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(ControlError::InvalidParameter {
            name: "surface".into(),
            reason: "a joint frequency √(Ks (D⁻¹)_ii) is not finite and positive".into(),
        });
    }
    let place = |poles: &[[Complex<f64>; 3]]| -> [Vec<f64>; 4] {
        let mut c = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![1.0; n]];
        for i in 0..n {
            let (c1, c2, c3) = place_joint(a[i], g[i], beta[i], &poles[i]);
            c[0][i] = c1;
            c[1][i] = c2;
            c[2][i] = c3;
        }
        c
    };
    let mut limited = vec![false; n];
    let mut pole_limit_rad_s = None;
    let (c, poles) = match spec {
        SurfaceSpec::Explicit { c1, c2, c3, c4 } => {
            for (k, v) in [c1, c2, c3, c4].into_iter().enumerate() {
                if v.len() != n {
                    return Err(ControlError::Dimension { what: format!("surface.c{}", k + 1), expected: n, got: v.len() });
                }
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(ControlError::InvalidParameter { name: format!("surface.c{}", k + 1), reason: "non-finite entry".into() });
                }
            }
            ([c1.clone(), c2.clone(), c3.clone(), c4.clone()], Vec::new())
        }
        SurfaceSpec::Poles { poles: pp } => {
            let p = vec![to_poles(pp)?; n];
            (place(&p), p)
        }
        SurfaceSpec::Scaled { kappa, pole_limit } => {
            if !(kappa.is_finite() && *kappa > 0.0 && *kappa <= KAPPA_MAX) {
                return Err(ControlError::InvalidParameter {
                    name: "surface.kappa".into(),
                    reason: format!("must lie in (0, 1e6], got {kappa}"),
                });
            }
            if pole_limit.is_nan() || *pole_limit <= 0.0 {
                return Err(ControlError::InvalidParameter {
                    name: "surface.pole_limit".into(),
                    reason: format!("must be > 0 (inf: no limit), got {pole_limit}"),
                });
            }
            let target = match ts {
                Some(ts) if pole_limit.is_finite() => Some(pole_limit / ts),
                _ => None,
            };
            pole_limit_rad_s = target;
            let mut cap = target.unwrap_or(f64::INFINITY);
            let mut best: Option<(f64, Diagonals, Vec<Poles>)> = None;
            // Lower the cap until the coupled zero dynamics at every configuration are stable
            // and meet the limit; keep the least-bad design if none does.
            for _ in 0..40 {
                let p: Vec<[Complex<f64>; 3]> = freq.iter().map(|&w| butterworth((kappa * w).min(cap))).collect();
                let c = place(&p);
                let Some(t) = target else {
                    best = Some((0.0, c, p));
                    break;
                };
                let (mut fastest, mut growth) = (0.0f64, f64::NEG_INFINITY);
                for l in &links {
                    for e in coupled_zero_dynamics(l, &c)? {
                        fastest = fastest.max(e.norm());
                        growth = growth.max(e.re);
                    }
                }
                // Badness: how far over the limit, or unstable.
                let bad = (fastest / t - 1.0).max(0.0) + if growth >= 0.0 { 1.0 + growth * ts.unwrap_or(1.0) } else { 0.0 };
                if best.as_ref().is_none_or(|b| bad < b.0) {
                    best = Some((bad, c, p));
                }
                if bad == 0.0 {
                    break;
                }
                let current = cap.min(freq.iter().map(|&w| kappa * w).fold(0.0, f64::max));
                cap = if fastest > t { current * (t / fastest).min(0.95) } else { current * 0.8 };
            }
            let (_, c, p) = best.expect("at least one round");
            for i in 0..n {
                limited[i] = kappa * freq[i] > p[i][0].norm() * (1.0 + 1e-12);
            }
            (c, p)
        }
    };
    let mut cm = DMatrix::zeros(n, 4 * n);
    for i in 0..n {
        for k in 0..4 {
            cm[(i, k * n + i)] = c[k][i];
        }
    }
    Ok(SurfaceDesign { c: cm, joint_frequency: freq, poles, limited, pole_limit_rad_s })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_joint_sums_equal_the_dense_product_of_a_block_diagonal_surface() {
        let n = 3;
        let mut c = DMatrix::zeros(n, 4 * n);
        for i in 0..n {
            for blk in 0..4 {
                c[(i, blk * n + i)] = 1.0 + (i * 4 + blk) as f64 * 0.37 - 2.0;
            }
        }
        let v: Vec<f64> = (0..4 * n).map(|k| (k as f64 * 1.3).sin() * 10f64.powi(k as i32 % 5 - 2)).collect();
        let diag = block_diagonals(&c);
        assert_eq!(diag.len(), 4 * n);
        let (mut sums, mut dense) = (vec![0.0; n], vec![0.0; n]);
        apply_c(&diag, &c, &v, &mut sums);
        apply_c(&[], &c, &v, &mut dense);
        let want = &c * nalgebra::DVector::from_column_slice(&v);
        for i in 0..n {
            assert!((sums[i] - want[i]).abs() <= 1e-15 * want[i].abs().max(1.0), "row {i}: {} vs {}", sums[i], want[i]);
            assert_eq!(sums[i], dense[i], "row {i}");
        }
        // One off-diagonal entry: no diagonals, the dense product is used.
        c[(0, 1)] = 0.5;
        assert!(block_diagonals(&c).is_empty());
        assert!(block_diagonals(&DMatrix::zeros(2 * n, 4 * n)).is_empty());
    }

    #[test]
    fn placed_poles_are_the_roots_of_the_isolated_joint_with_gravity() {
        let (a, g, beta) = (5000.0, -40.0, 0.125);
        let poles = [Complex::new(-150.0, 0.0), Complex::new(-75.0, 130.0), Complex::new(-75.0, -130.0)];
        let (c1, c2, c3) = place_joint(a, g, beta, &poles);
        // State [e_q, ė_q, e_m] on s = 0.
        let m = nalgebra::Matrix3::new(0.0, 1.0, 0.0, -(a + g), -beta, a, -c1, -c3, -c2);
        let mut eig: Vec<Complex<f64>> = m.complex_eigenvalues().iter().copied().collect();
        eig.sort_by(|x, y| x.im.partial_cmp(&y.im).unwrap());
        let mut want = poles.to_vec();
        want.sort_by(|x, y| x.im.partial_cmp(&y.im).unwrap());
        for (e, w) in eig.iter().zip(&want) {
            assert!((e - w).norm() < 1e-6 * w.norm(), "eigenvalue {e} vs pole {w}");
        }
    }

    #[test]
    fn block_diagonal_detection() {
        let mut c = DMatrix::zeros(2, 8);
        for i in 0..2 {
            for k in 0..4 {
                c[(i, k * 2 + i)] = 1.0 + k as f64;
            }
        }
        assert!(is_block_diagonal(&c));
        c[(0, 3)] = 1e-3;
        assert!(!is_block_diagonal(&c));
    }
}

/// Linear analysis of the closed loop's smooth part around an equilibrium (switching term and
/// `sig(·)^γ` dropped), in the scaled error coordinates `e = T x̂`.
#[derive(Clone, Debug)]
pub struct SmoothLoopReport {
    /// Eigenvalues of the coupled zero dynamics on `C e = 0` (the `m` eigenvalues that belong
    /// to `s` itself are removed: the 4n − m with the largest magnitude are kept).
    pub zero_dynamics: Vec<Complex<f64>>,
    /// Eigenvalues of the linearized closed loop `ė = Ā e + B̄ U` with
    /// `U = (C B̄)⁻¹(−μ C e − C Ā e)`: `{−μ} ∪ zero dynamics`.
    pub closed_loop: Vec<Complex<f64>>,
    /// Every closed-loop eigenvalue has a negative real part.
    pub stable: bool,
}

/// The exact Jacobian of the nominal drift at `x` (dual numbers through ABA).
pub fn drift_jacobian(nominal: &FjmModel, x: &[f64]) -> DMatrix<f64> {
    linearize_exact(nominal, x, &vec![0.0; nominal.n()]).a
}

fn eig(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ControlError> {
    eigenvalues(a).map_err(|e| ControlError::InvalidParameter { name: "linear analysis".into(), reason: e.to_string() })
}

/// Analyses the smooth part of the sliding-mode loop: `c` is m × 4n acting on `e = T x̂`,
/// `t_scale` the diagonal of T, `x_eq` an equilibrium of the nominal model, `mu` the linear
/// reaching gain.
pub fn smooth_loop_report(
    nominal: &FjmModel,
    c: &DMatrix<f64>,
    t_scale: &[f64],
    x_eq: &[f64],
    mu: f64,
) -> Result<SmoothLoopReport, ControlError> {
    let nx = x_eq.len();
    let n = nominal.n();
    let a = drift_jacobian(nominal, x_eq);
    let t = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(t_scale));
    let t_inv = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(nx, t_scale.iter().map(|v| 1.0 / v)));
    let abar = &t * &a * &t_inv;
    let mut bbar = DMatrix::zeros(nx, n);
    for (j, b) in nominal.input_matrix_diag().iter().enumerate() {
        let k = Block::Thetad.index(n, j);
        bbar[(k, j)] = t_scale[k] * b;
    }
    let cb = c * &bbar;
    let cb_pinv = cb.clone().pseudo_inverse(1e-12).map_err(|_| ControlError::SingularCb { sigma_min: 0.0 })?;
    let proj = DMatrix::identity(nx, nx) - &bbar * &cb_pinv * c;
    let zd = &proj * &abar;
    let mut zero = eig(&zd)?;
    zero.sort_by(|x, y| x.norm().partial_cmp(&y.norm()).unwrap_or(std::cmp::Ordering::Equal));
    let m = c.nrows();
    let zero_dynamics = zero.split_off(m.min(zero.len()));
    let acl = &abar - &bbar * &cb_pinv * (c * &abar + c * mu);
    let closed_loop = eig(&acl)?;
    let stable = closed_loop.iter().all(|l| l.re < 0.0);
    Ok(SmoothLoopReport { zero_dynamics, closed_loop, stable })
}
