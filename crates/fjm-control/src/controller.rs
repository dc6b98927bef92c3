//! The one controller trait every controller implements, and the reference sample it reads.

use nalgebra::DMatrix;

use crate::signals::SignalLayout;

/// The desired state at one instant: `x_des` and `ẋ_des` (both 4n, order `[q, θm, q̇, θ̇m]`).
#[derive(Clone, Copy, Debug)]
pub struct ReferenceSample<'a> {
    /// Desired state x_des(t).
    pub x_des: &'a [f64],
    /// Its time derivative ẋ_des(t).
    pub xdot_des: &'a [f64],
}

/// A sampled-data controller for an n-joint flexible-joint manipulator.
///
/// The simulation loop calls [`Controller::compute`] once per control sample with the
/// measured state, the reference sample and the controller's internal states `z` (adaptive
/// estimates, integrals), holds `u` until the next sample (zero-order hold) and advances `z`
/// by `Ts · ż` (the update a digital controller performs). Every controller owns its
/// **nominal** model, separate from the plant's. `compute` does not allocate.
pub trait Controller: Send {
    /// Short identifier (`rafsmc`, `bl_smc`, `pd`, `composite`).
    fn name(&self) -> &str;
    /// Number of joints n.
    fn n(&self) -> usize;
    /// Number of internal states (default: none).
    fn n_internal(&self) -> usize {
        0
    }
    /// Names of the internal states (e.g. `alpha_hat`, `z_0` …), `n_internal` of them.
    fn internal_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// Initial internal states at `t0` for the initial state `x0` (default: nothing to set).
    fn init_internal(&mut self, _t0: f64, _x0: &[f64], _reference: &ReferenceSample<'_>, _z: &mut [f64]) {}
    /// Computes the input `u` (n) and the internal-state derivatives `zdot` (n_internal).
    /// Input limits of the nominal drives are applied here; a controller with anti-windup
    /// freezes its adaptation while an input saturates.
    fn compute(&mut self, t: f64, x: &[f64], reference: &ReferenceSample<'_>, z: &[f64], u: &mut [f64], zdot: &mut [f64]);
    /// Names of the per-sample diagnostics (e.g. `s_0 … s_{n-1}`, `K`).
    fn diagnostic_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// Diagnostics of the last `compute` call, `diagnostic_names().len()` values.
    fn diagnostics(&self) -> &[f64] {
        &[]
    }
    /// What the diagnostics and internal states mean (sliding variables, switching gain,
    /// adaptive estimates), so that metrics and plots find them without reading names.
    /// Default: nothing of the kind.
    fn layout(&self) -> SignalLayout {
        SignalLayout::default()
    }
    /// The linearized smooth part of the law at the hold point `x_eq` (a static equilibrium of
    /// the nominal model, `reference` holding it), for the sampled-data check
    /// ([`crate::sampled_check`]). The default differentiates [`Controller::compute`]
    /// numerically with every internal state; a controller whose internal states include pure
    /// integrators that do not feed back, or whose law is not differentiable at the hold point
    /// (`sig(·)^γ`), overrides it.
    fn linear_law(&mut self, x_eq: &[f64], reference: &ReferenceSample<'_>) -> LinearLaw {
        numerical_law(self, x_eq, reference)
    }
}

/// A controller's linearized smooth part ([`sampled_check`](crate::sampled_check) explains its use).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearLaw {
    /// `∂U/∂x` (n × 4n).
    pub du_dx: DMatrix<f64>,
    /// `∂U/∂ζ` (n × m).
    pub du_dz: DMatrix<f64>,
    /// `∂ζ̇/∂x` (m × 4n).
    pub dzdot_dx: DMatrix<f64>,
    /// `∂ζ̇/∂ζ` (m × m).
    pub dzdot_dz: DMatrix<f64>,
}

/// The linear law of any controller by central finite differences of
/// [`Controller::compute`] at `x_eq` with the internal states at their initial values (the
/// default of [`Controller::linear_law`]). Steps `1e-8 · max(1, |v|)`: small enough to stay
/// inside boundary layers.
pub fn numerical_law<C: Controller + ?Sized>(ctrl: &mut C, x_eq: &[f64], reference: &ReferenceSample<'_>) -> LinearLaw {
    let n = ctrl.n();
    let nx = x_eq.len();
    let m = ctrl.n_internal();
    let mut z0 = vec![0.0; m];
    ctrl.init_internal(0.0, x_eq, reference, &mut z0);
    let (mut up, mut um) = (vec![0.0; n], vec![0.0; n]);
    let (mut zp, mut zm) = (vec![0.0; m], vec![0.0; m]);
    let mut law = LinearLaw {
        du_dx: DMatrix::zeros(n, nx),
        du_dz: DMatrix::zeros(n, m),
        dzdot_dx: DMatrix::zeros(m, nx),
        dzdot_dz: DMatrix::zeros(m, m),
    };
    let mut x = x_eq.to_vec();
    for j in 0..nx {
        let h = 1e-8 * x_eq[j].abs().max(1.0);
        x[j] = x_eq[j] + h;
        ctrl.compute(0.0, &x, reference, &z0, &mut up, &mut zp);
        x[j] = x_eq[j] - h;
        ctrl.compute(0.0, &x, reference, &z0, &mut um, &mut zm);
        x[j] = x_eq[j];
        for i in 0..n {
            law.du_dx[(i, j)] = (up[i] - um[i]) / (2.0 * h);
        }
        for i in 0..m {
            law.dzdot_dx[(i, j)] = (zp[i] - zm[i]) / (2.0 * h);
        }
    }
    let mut z = z0.clone();
    for j in 0..m {
        let h = 1e-8 * z0[j].abs().max(1.0);
        z[j] = z0[j] + h;
        ctrl.compute(0.0, x_eq, reference, &z, &mut up, &mut zp);
        z[j] = z0[j] - h;
        ctrl.compute(0.0, x_eq, reference, &z, &mut um, &mut zm);
        z[j] = z0[j];
        for i in 0..n {
            law.du_dz[(i, j)] = (up[i] - um[i]) / (2.0 * h);
        }
        for i in 0..m {
            law.dzdot_dz[(i, j)] = (zp[i] - zm[i]) / (2.0 * h);
        }
    }
    law
}
