//! The one controller trait every controller implements, and the reference sample it reads.

use crate::sampled_check::{numerical_law, LinearLaw};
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
