//! [`SpringImex`]: an implicit–explicit Runge–Kutta step that treats the joint springs, the
//! viscous damping and the kinematics implicitly (linear, with the mass matrix frozen at the
//! start of the step) and everything else explicitly. Why this split and this method:
//! docs/integrators.md.
//!
//! With `x = [q, θm, q̇, θ̇m]` and `D̄ = D(q_n)`, `δ = r θm − q`, the right-hand side (6) is
//! split as `f = f_I + f_E`:
//!
//! ```text
//! f_I(x) = [ q̇ ;  θ̇m ;  D̄⁻¹ (Ks δ − b_l q̇) ;  J⁻¹ (−(B + b_emf) θ̇m − r Ks δ) ]   (linear in x)
//! f_E(x) = f(x) − f_I(x)        (C q̇, g, the change of D(q) over the step, k_u U, H)
//! ```
//!
//! `f_I` holds every stiff term (the spring modes `√(Ks/D)` and the rotor mode
//! `√(r² Ks / J)`); what is left in `f_E` varies on the time scale of the motion. The
//! tableau is ARS(4,4,3) of Ascher, Ruuth and Spiteri (1997): third order, the implicit
//! part L-stable and stiffly accurate (`x_{n+1}` is the last stage), the same diagonal
//! `γ = ½` in every implicit stage, and a zero first column, so one step costs
//!
//! - 4 evaluations of `f` (one ABA each) at the stages 1–4,
//! - 1 CRBA for `D̄` and two n × n Cholesky factorizations (`D̄`, and the stage matrix
//!   `S = D̄ + h γ b_l + (h γ)² Ks (J + h γ B)/(J + h γ B + (h γ)² r² Ks)`),
//! - per implicit stage one pair of n × n triangular solves (the motor side is diagonal and
//!   is eliminated per joint; derivation in docs/integrators.md).
//!
//! The step does not allocate.

use fjm_dynamics::linalg::{cholesky_in_place, cholesky_solve};
use fjm_dynamics::{crba, Workspace};
use nalgebra::DMatrix;

use crate::fjm_model::FjmModel;
use crate::integrate::IntegrationError;
use crate::state::{StateMut, StateRef};

/// Most stages of a tableau here.
const MAX_STAGES: usize = 6;

/// An IMEX Runge–Kutta pair with an explicit first stage and the same diagonal `γ` in every
/// implicit stage (rows padded with zeros to six stages).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImexTableau {
    /// Name and reference.
    pub name: &'static str,
    /// Stages `s`.
    pub stages: usize,
    /// Order of the pair.
    pub order: usize,
    /// Stage times `c`.
    pub c: [f64; MAX_STAGES],
    /// Explicit tableau `Â` (row i: coefficients of `f_E(Y_j)`, j < i).
    pub a_e: [[f64; MAX_STAGES]; MAX_STAGES],
    /// Implicit tableau `A` (row i: coefficients of `f_I(Y_j)`, j ≤ i).
    pub a_i: [[f64; MAX_STAGES]; MAX_STAGES],
    /// Weights of `f_E`.
    pub b_e: [f64; MAX_STAGES],
    /// Weights of `f_I`.
    pub b_i: [f64; MAX_STAGES],
}

impl ImexTableau {
    /// `γ`, the diagonal of the implicit tableau.
    pub fn gamma(&self) -> f64 {
        self.a_i[1][1]
    }

    /// Evaluations of `f` per step: every stage whose `f_E` is used later.
    pub fn evaluations(&self) -> usize {
        let last = self.stages - 1;
        if self.b_e[last] != 0.0 {
            self.stages
        } else {
            last
        }
    }
}

/// ARS(4,4,3), Ascher, Ruuth and Spiteri (1997): third order, implicit part L-stable and
/// stiffly accurate, `γ = ½`, 4 evaluations per step.
pub const ARS443: ImexTableau = ImexTableau {
    name: "ARS(4,4,3)",
    stages: 5,
    order: 3,
    c: [0.0, 0.5, 2.0 / 3.0, 0.5, 1.0, 0.0],
    a_e: [
        [0.0; MAX_STAGES],
        [0.5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [11.0 / 18.0, 1.0 / 18.0, 0.0, 0.0, 0.0, 0.0],
        [5.0 / 6.0, -5.0 / 6.0, 0.5, 0.0, 0.0, 0.0],
        [0.25, 1.75, 0.75, -1.75, 0.0, 0.0],
        [0.0; MAX_STAGES],
    ],
    a_i: [
        [0.0; MAX_STAGES],
        [0.0, 0.5, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0 / 6.0, 0.5, 0.0, 0.0, 0.0],
        [0.0, -0.5, 0.5, 0.5, 0.0, 0.0],
        [0.0, 1.5, -1.5, 0.5, 0.5, 0.0],
        [0.0; MAX_STAGES],
    ],
    b_e: [0.25, 1.75, 0.75, -1.75, 0.0, 0.0],
    b_i: [0.0, 1.5, -1.5, 0.5, 0.5, 0.0],
};

/// ARK4(3)6L\[2\]SA, Kennedy and Carpenter (2003, *Appl. Numer. Math.* 44, Table 5/6):
/// fourth order, implicit part (ESDIRK) L-stable and stiffly accurate, `γ = ¼`, shared
/// weights `b`, 6 evaluations per step.
pub const ARK436: ImexTableau = ImexTableau {
    name: "ARK4(3)6L[2]SA",
    stages: 6,
    order: 4,
    c: [0.0, 0.5, 83.0 / 250.0, 31.0 / 50.0, 17.0 / 20.0, 1.0],
    a_e: [
        [0.0; MAX_STAGES],
        [0.5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [13861.0 / 62500.0, 6889.0 / 62500.0, 0.0, 0.0, 0.0, 0.0],
        [-116923316275.0 / 2393684061468.0, -2731218467317.0 / 15368042101831.0, 9408046702089.0 / 11113171139209.0, 0.0, 0.0, 0.0],
        [
            -451086348788.0 / 2902428689909.0,
            -2682348792572.0 / 7519795681897.0,
            12662868775082.0 / 11960479115383.0,
            3355817975965.0 / 11060851509271.0,
            0.0,
            0.0,
        ],
        [
            647845179188.0 / 3216320057751.0,
            73281519250.0 / 8382639484533.0,
            552539513391.0 / 3454668386233.0,
            3354512671639.0 / 8306763924573.0,
            4040.0 / 17871.0,
            0.0,
        ],
    ],
    a_i: [
        [0.0; MAX_STAGES],
        [0.25, 0.25, 0.0, 0.0, 0.0, 0.0],
        [8611.0 / 62500.0, -1743.0 / 31250.0, 0.25, 0.0, 0.0, 0.0],
        [5012029.0 / 34652500.0, -654441.0 / 2922500.0, 174375.0 / 388108.0, 0.25, 0.0, 0.0],
        [15267082809.0 / 155376265600.0, -71443401.0 / 120774400.0, 730878875.0 / 902184768.0, 2285395.0 / 8070912.0, 0.25, 0.0],
        [82889.0 / 524892.0, 0.0, 15625.0 / 83664.0, 69875.0 / 102672.0, -2260.0 / 8211.0, 0.25],
    ],
    b_e: [82889.0 / 524892.0, 0.0, 15625.0 / 83664.0, 69875.0 / 102672.0, -2260.0 / 8211.0, 0.25],
    b_i: [82889.0 / 524892.0, 0.0, 15625.0 / 83664.0, 69875.0 / 102672.0, -2260.0 / 8211.0, 0.25],
};

/// The IMEX step with its preallocated stages and factorizations.
#[derive(Clone, Debug)]
pub struct SpringImex {
    n: usize,
    rigid: Workspace<f64>,
    /// `D̄`, then its Cholesky factor (lower triangle).
    d: DMatrix<f64>,
    /// Cholesky factor of the stage matrix `S` (lower triangle).
    s: DMatrix<f64>,
    /// Per joint: `β_i`, `1/den_i` of the motor elimination (module docs).
    beta: Vec<f64>,
    inv_den: Vec<f64>,
    /// The pair.
    tableau: ImexTableau,
    /// `f_E(Y_j)` and `f_I(Y_j)` per stage (4n each).
    ke: [Vec<f64>; MAX_STAGES],
    ki: [Vec<f64>; MAX_STAGES],
    /// Stage state and right-hand side.
    y: Vec<f64>,
    rhs: Vec<f64>,
    /// n-vector scratch.
    tmp: Vec<f64>,
}

impl SpringImex {
    /// Stages and factorizations sized for `plant`, with the pair `tableau` ([`ARK436`] or
    /// [`ARS443`]).
    pub fn new(plant: &FjmModel, tableau: ImexTableau) -> Self {
        let (n, nx) = (plant.n(), plant.nx());
        Self {
            n,
            tableau,
            rigid: Workspace::new(plant.rigid()),
            d: DMatrix::zeros(n, n),
            s: DMatrix::zeros(n, n),
            beta: vec![0.0; n],
            inv_den: vec![0.0; n],
            ke: std::array::from_fn(|_| vec![0.0; nx]),
            ki: std::array::from_fn(|_| vec![0.0; nx]),
            y: vec![0.0; nx],
            rhs: vec![0.0; nx],
            tmp: vec![0.0; n],
        }
    }

    /// State dimension.
    pub fn nx(&self) -> usize {
        4 * self.n
    }

    /// The pair.
    pub fn tableau(&self) -> &ImexTableau {
        &self.tableau
    }

    /// One step of size `h` from `(t, x)` of `ẋ = f(t, x)`, where `f` is `plant`'s full
    /// right-hand side (e.g. [`FjmModel::derivatives`] with the input held); on success `x`
    /// holds `x(t + h)`. Calls `f` [`ImexTableau::evaluations`] times and CRBA once. Does
    /// not allocate.
    ///
    /// # Errors
    /// [`IntegrationError::NonFinite`] with `t + h` and the first bad index (also when the
    /// mass matrix is not positive definite at `q`); `x` is unchanged.
    ///
    /// # Panics
    /// If `x.len() != nx` or `plant` has another size than the one this was built for.
    // The stage sums index several stage vectors at once: a range loop reads as the formula.
    #[allow(clippy::needless_range_loop)]
    pub fn step<F>(&mut self, plant: &FjmModel, f: &mut F, t: f64, h: f64, x: &mut [f64]) -> Result<(), IntegrationError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let (n, nx) = (self.n, self.nx());
        assert_eq!(plant.n(), n, "IMEX: built for n = {n}, plant has n = {}", plant.n());
        assert_eq!(x.len(), nx, "IMEX: expected nx = {nx}, got {}", x.len());
        let tb = self.tableau;
        let a = tb.gamma() * h;
        let bad = || IntegrationError::NonFinite { t: t + h, index: 0 };
        // D̄ = D(q_n) and its factor; the stage matrix S and its factor.
        crba(plant.rigid(), &mut self.rigid, StateRef::split(x, n).q, &mut self.d);
        let (r, ks, bl, bm, j) = (plant.reduction(), plant.stiffness(), plant.link_damping(), plant.motor_damping(), plant.rotor_inertia());
        self.s.copy_from(&self.d);
        for i in 0..n {
            let den = j[i] + a * bm[i] + a * a * r[i] * r[i] * ks[i];
            self.inv_den[i] = 1.0 / den;
            self.beta[i] = a * r[i] * ks[i] / den;
            self.s[(i, i)] += a * bl[i] + a * a * ks[i] * (j[i] + a * bm[i]) / den;
        }
        if cholesky_in_place(&mut self.d).is_err() || cholesky_in_place(&mut self.s).is_err() {
            return Err(bad());
        }
        // Stage 0: Y_0 = x_n, f_I(Y_0), f_E(Y_0) = f(Y_0) − f_I(Y_0).
        f(t, x, &mut self.ke[0]);
        self.implicit_part(plant, x);
        for k in 0..nx {
            self.ke[0][k] -= self.ki[0][k];
        }
        let last = tb.stages - 1;
        for st in 1..tb.stages {
            // R = x_n + h Σ_{j<i} (Â_ij f_E(Y_j) + A_ij f_I(Y_j))
            for k in 0..nx {
                let mut acc = 0.0;
                for jj in 0..st {
                    acc += tb.a_e[st][jj] * self.ke[jj][k] + tb.a_i[st][jj] * self.ki[jj][k];
                }
                self.rhs[k] = x[k] + h * acc;
            }
            // Y = R + h γ f_I(Y), and f_I(Y) = (Y − R)/(h γ).
            self.solve_stage(plant, a);
            for k in 0..nx {
                self.ki[st][k] = (self.y[k] - self.rhs[k]) / a;
            }
            if st < last || tb.b_e[last] != 0.0 {
                f(t + tb.c[st] * h, &self.y, &mut self.ke[st]);
                for k in 0..nx {
                    self.ke[st][k] -= self.ki[st][k];
                }
            }
        }
        // x_{n+1} = x_n + h Σ_j (b̂_j f_E(Y_j) + b_j f_I(Y_j))  (the last stage for ARS(4,4,3))
        for k in 0..nx {
            let mut acc = 0.0;
            for jj in 0..tb.stages {
                if tb.b_e[jj] != 0.0 {
                    acc += tb.b_e[jj] * self.ke[jj][k];
                }
                acc += tb.b_i[jj] * self.ki[jj][k];
            }
            self.y[k] = x[k] + h * acc;
        }
        if let Some(index) = self.y.iter().position(|v| !v.is_finite()) {
            return Err(IntegrationError::NonFinite { t: t + h, index });
        }
        x.copy_from_slice(&self.y);
        Ok(())
    }

    /// `ki[0] = f_I(x)` (uses the factor of `D̄`).
    fn implicit_part(&mut self, plant: &FjmModel, x: &[f64]) {
        let n = self.n;
        let (r, ks, bl, bm, j) = (plant.reduction(), plant.stiffness(), plant.link_damping(), plant.motor_damping(), plant.rotor_inertia());
        let xs = StateRef::split(x, n);
        let out = StateMut::split(&mut self.ki[0], n);
        out.q.copy_from_slice(xs.qd);
        out.theta.copy_from_slice(xs.thetad);
        for i in 0..n {
            let delta = r[i] * xs.theta[i] - xs.q[i];
            out.qd[i] = ks[i] * delta - bl[i] * xs.qd[i];
            out.thetad[i] = (-bm[i] * xs.thetad[i] - r[i] * ks[i] * delta) / j[i];
        }
        cholesky_solve(&self.d, out.qd);
    }

    /// `y` from `(I − a L) y = rhs` (module docs): the motor side per joint, the link rates
    /// by the factor of `S`.
    fn solve_stage(&mut self, plant: &FjmModel, a: f64) {
        let n = self.n;
        let (r, ks, j) = (plant.reduction(), plant.stiffness(), plant.rotor_inertia());
        let rr = StateRef::split(&self.rhs, n);
        // w = α + β q with α = (J R_w − a r² Ks R_θ)/den; δ = δ0 + (a r β − 1) a v,
        // δ0 = r R_θ + a r α + (a r β − 1) R_q;  S v = D̄ R_v + a Ks δ0.
        for i in 0..n {
            let alpha = (j[i] * rr.thetad[i] - a * r[i] * r[i] * ks[i] * rr.theta[i]) * self.inv_den[i];
            let g = a * r[i] * self.beta[i] - 1.0;
            let delta0 = r[i] * rr.theta[i] + a * r[i] * alpha + g * rr.q[i];
            self.tmp[i] = a * ks[i] * delta0;
        }
        // + D̄ R_v: D̄ = L Lᵀ from the factor.
        lower_times_lower_t(&self.d, rr.qd, &mut self.tmp);
        cholesky_solve(&self.s, &mut self.tmp);
        let y = StateMut::split(&mut self.y, n);
        for i in 0..n {
            let v = self.tmp[i];
            let q = rr.q[i] + a * v;
            let alpha = (j[i] * rr.thetad[i] - a * r[i] * r[i] * ks[i] * rr.theta[i]) * self.inv_den[i];
            let w = alpha + self.beta[i] * q;
            y.q[i] = q;
            y.qd[i] = v;
            y.thetad[i] = w;
            y.theta[i] = rr.theta[i] + a * w;
        }
    }
}

/// `out += L Lᵀ v` with the factor in the lower triangle (the original matrix times `v`).
fn lower_times_lower_t(l: &DMatrix<f64>, v: &[f64], out: &mut [f64]) {
    let n = l.nrows();
    // u = Lᵀ v, then out += L u; column by column without a buffer: out_i += Σ_c L_ic (Σ_k≥c L_kc v_k)
    for c in 0..n {
        let mut u = 0.0;
        for k in c..n {
            u += l[(k, c)] * v[k];
        }
        for i in c..n {
            out[i] += l[(i, c)] * u;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order conditions of each tableau and of the pair (every mix of Â and A in each
    /// tree), up to the order claimed.
    #[test]
    fn tableaux_have_their_order() {
        for tb in [ARS443, ARK436] {
            let s = tb.stages;
            let dot = |x: &[f64], y: &[f64]| (0..s).map(|i| x[i] * y[i]).sum::<f64>();
            let times = |a: &[[f64; MAX_STAGES]; MAX_STAGES], v: &[f64]| -> Vec<f64> { (0..s).map(|i| dot(&a[i], v)).collect() };
            let c = &tb.c[..s];
            let pow = |k: i32| -> Vec<f64> { c.iter().map(|x| x.powi(k)).collect() };
            let mul = |x: &[f64], y: &[f64]| -> Vec<f64> { (0..s).map(|i| x[i] * y[i]).collect() };
            let tol = 1e-12;
            for (name, a) in [("explicit", &tb.a_e), ("implicit", &tb.a_i)] {
                for i in 0..s {
                    assert!((a[i][..s].iter().sum::<f64>() - c[i]).abs() < tol, "{} {name}: row {i}", tb.name);
                }
            }
            let both = [&tb.a_e, &tb.a_i];
            for b in [&tb.b_e[..s], &tb.b_i[..s]] {
                assert!((b.iter().sum::<f64>() - 1.0).abs() < tol);
                assert!((dot(b, c) - 0.5).abs() < tol);
                assert!((dot(b, &pow(2)) - 1.0 / 3.0).abs() < tol, "{}", tb.name);
                for a in both {
                    assert!((dot(b, &times(a, c)) - 1.0 / 6.0).abs() < tol, "{}", tb.name);
                }
                if tb.order >= 4 {
                    assert!((dot(b, &pow(3)) - 0.25).abs() < tol, "{}", tb.name);
                    for a in both {
                        assert!((dot(b, &mul(c, &times(a, c))) - 1.0 / 8.0).abs() < tol, "{}", tb.name);
                        assert!((dot(b, &times(a, &pow(2))) - 1.0 / 12.0).abs() < tol, "{}", tb.name);
                        for a2 in both {
                            assert!((dot(b, &times(a, &times(a2, c))) - 1.0 / 24.0).abs() < tol, "{}", tb.name);
                        }
                    }
                }
            }
            assert!(tb.a_i.iter().skip(1).take(s - 1).enumerate().all(|(i, row)| row[i + 1] == tb.gamma()), "{}: one γ", tb.name);
        }
        assert_eq!((ARS443.evaluations(), ARK436.evaluations()), (4, 6));
    }

    #[test]
    fn lower_times_lower_t_is_the_factored_matrix() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 0.4, 2.0, 3.0, 0.5, 0.4, 0.5, 2.0]);
        let mut l = a.clone();
        assert_eq!(cholesky_in_place(&mut l), Ok(()));
        let v = [1.0, -2.0, 0.5];
        let mut out = [0.0; 3];
        lower_times_lower_t(&l, &v, &mut out);
        let want = &a * nalgebra::DVector::from_column_slice(&v);
        for i in 0..3 {
            assert!((out[i] - want[i]).abs() < 1e-14);
        }
        cholesky_solve(&l, &mut out);
        for i in 0..3 {
            assert!((out[i] - v[i]).abs() < 1e-14);
        }
    }
}
