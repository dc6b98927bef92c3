//! Tolerances with one stated origin: `k ε (1 + ‖x‖)`, with ε the f64 machine epsilon, `‖x‖`
//! the size of the compared quantity and `k` a stated multiple (Drake's `k ε ‖M‖` rule;
//! the `1 +` keeps the bound meaningful for quantities near zero).
//!
//! Pick `k` from the number of floating-point operations the compared paths take and the
//! conditioning of the problem, and say why next to the call.

/// The f64 machine epsilon (2.2e-16).
pub const EPS: f64 = f64::EPSILON;

/// `k ε (1 + scale)`: the bound for a quantity of size `scale` computed two ways whose
/// rounding errors differ by at most `k` units in the last place (relative to `1 + scale`).
pub fn ulps(k: f64, scale: f64) -> f64 {
    k * EPS * (1.0 + scale)
}
