//! What a controller's diagnostics and internal states *mean*, typed: which diagnostics are
//! the sliding variables, which one is the switching gain, which internal states are adaptive
//! estimates. The simulation's metrics, plots and report read this layout instead of parsing
//! the signal names.

use std::ops::Range;

use serde::Serialize;

/// An adaptive estimate a controller may carry among its internal states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimateKind {
    /// α̂, the estimate of the constant part of the disturbance bound.
    Alpha,
    /// β̂, the estimate of the state-proportional part of the bound.
    Beta,
}

impl EstimateKind {
    /// Every kind, in report order.
    pub const ALL: [EstimateKind; 2] = [EstimateKind::Alpha, EstimateKind::Beta];

    /// Its signal and metric name (`alpha_hat`, `beta_hat`).
    pub fn name(self) -> &'static str {
        match self {
            EstimateKind::Alpha => "alpha_hat",
            EstimateKind::Beta => "beta_hat",
        }
    }
}

/// The meaning of a controller's signals ([`crate::Controller::layout`]); indices are into
/// `diagnostics()` (sliding, gain) and into the internal states `z` (estimates). The default
/// says nothing: no sliding variable, no gain, no estimate (a PD, a user's controller).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SignalLayout {
    /// The diagnostics that are the sliding variables `s` (empty: none).
    pub sliding: Range<usize>,
    /// The diagnostic that is the switching gain `K`, if any.
    pub gain: Option<usize>,
    /// The internal states that are adaptive estimates, with their kind.
    pub estimates: Vec<(EstimateKind, usize)>,
}

impl SignalLayout {
    /// Checks every index against the numbers of diagnostics and internal states.
    ///
    /// # Errors
    /// One line naming the index that is out of range.
    pub fn check(&self, n_diagnostics: usize, n_internal: usize) -> Result<(), String> {
        if self.sliding.start > self.sliding.end || self.sliding.end > n_diagnostics {
            return Err(format!("sliding variables {:?} out of the {n_diagnostics} diagnostics", self.sliding));
        }
        if let Some(g) = self.gain.filter(|g| *g >= n_diagnostics) {
            return Err(format!("gain index {g} out of the {n_diagnostics} diagnostics"));
        }
        if let Some((k, j)) = self.estimates.iter().find(|(_, j)| *j >= n_internal) {
            return Err(format!("estimate `{}` at index {j} out of the {n_internal} internal states", k.name()));
        }
        Ok(())
    }

    /// The index of the estimate of `kind` in `z`, if the controller has one.
    pub fn estimate(&self, kind: EstimateKind) -> Option<usize> {
        self.estimates.iter().find(|(k, _)| *k == kind).map(|(_, j)| *j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_names_the_index_out_of_range() {
        let l = SignalLayout { sliding: 0..2, gain: Some(2), estimates: vec![(EstimateKind::Alpha, 4)] };
        assert!(l.check(3, 5).is_ok());
        assert!(l.check(2, 5).unwrap_err().contains("gain index 2"));
        assert!(l.check(3, 4).unwrap_err().contains("alpha_hat"));
        assert!(SignalLayout { sliding: 0..4, ..Default::default() }.check(3, 0).unwrap_err().contains("sliding"));
        assert_eq!(l.estimate(EstimateKind::Alpha), Some(4));
        assert_eq!(l.estimate(EstimateKind::Beta), None);
    }
}
