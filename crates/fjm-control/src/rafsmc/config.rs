//! The RAFSMC configuration: gains, surface, switching, adaptation and the bound function, as
//! the scenario's `[controller]` table gives them, and their checks ([`RafsmcConfig::validate`]).

use serde::{Deserialize, Serialize};

use crate::coordinates::Coordinates;
use crate::error::ControlError;
use crate::surface::SurfaceSpec;

/// The function `h(x)` of the disturbance bound `‖H‖ ≤ α h(x) + β` (14).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BoundFunction {
    /// `‖e‖₂` (default).
    #[default]
    ErrorNorm,
    /// `1 + ‖e‖₂`.
    OnePlusErrorNorm,
    /// `‖P T x‖₂`: the state in the controller's coordinates, motor entries scaled to the
    /// link side with `consistent_units` (as the error e = P T x̂).
    StateNorm,
    /// `‖e‖₂²`.
    ErrorNormSquared,
}

/// The switching function `sw(s)` that multiplies K.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Switching {
    /// `sign(s)` componentwise (paper eq. 33): exact, chatters.
    Sign,
    /// The paper's smoothing (50)–(51): `K sw(s) = K² s / (K‖s‖ + σ(t))`,
    /// `σ(t) = max(1/(1 + t^p), sigma_min)`.
    Paper {
        /// Exponent p ≥ 2.
        p: f64,
        /// Floor of σ (0: the paper, smoothing vanishes as t → ∞).
        #[serde(default)]
        sigma_min: f64,
    },
    /// `tanh(s/ε)` with the boundary layer sized for the adapted gain and the control period,
    /// `ε = K Ts / bandwidth`: the switching term `K tanh(s/ε)` has the slope `bandwidth / Ts`
    /// at s = 0 whatever K has adapted to (the default, bandwidth = 0.1: a reaching mode at
    /// `|λ| Ts = 0.1`), and saturates at K. Needs the control period ([`Rafsmc::for_period`]).
    Sampled {
        /// Slope of `K sw(s)` at s = 0 times Ts, in (0, 1].
        bandwidth: f64,
    },
    /// `tanh(s/ε)`.
    Tanh {
        /// Boundary-layer width ε > 0 (link-side rad/s).
        epsilon: f64,
    },
    /// `sat(s/ε)`.
    Sat {
        /// Boundary-layer width ε > 0.
        epsilon: f64,
    },
}

/// Options of the adaptive laws (34).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Adaptation {
    /// Gain k1 of α̂.
    pub k1: f64,
    /// Gain k2 of β̂.
    pub k2: f64,
    /// Initial α̂.
    pub alpha0: f64,
    /// Initial β̂.
    pub beta0: f64,
    /// σ-modification leakage λ ≥ 0 (docs/deviations.md §3, docs/controller.md).
    pub leakage: f64,
    /// No adaptation while ‖s‖ < dead_zone.
    pub dead_zone: f64,
    /// Projection: α̂, β̂ kept in [0, max] (None: no upper bound).
    pub max: Option<f64>,
    /// Freeze adaptation while an input saturates (anti-windup).
    pub freeze_when_saturated: bool,
}

impl Default for Adaptation {
    fn default() -> Self {
        Self { k1: 0.1, k2: 0.1, alpha0: 0.0, beta0: 0.0, leakage: 0.05, dead_zone: 0.0, max: None, freeze_when_saturated: true }
    }
}

/// RAFSMC configuration; validated by [`Rafsmc::new`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RafsmcConfig {
    /// k > 0: weight of the integral term (paper: 4).
    pub k: f64,
    /// γ ∈ (0, 1) (paper: 0.7).
    pub gamma: f64,
    /// μ > 0: linear reaching gain (paper: 0.8).
    pub mu: f64,
    /// ρ > 0: constant switching gain (paper: 2).
    pub rho: f64,
    /// Surface design.
    pub surface: SurfaceSpec,
    /// h(x) of the bound.
    pub bound: BoundFunction,
    /// Switching function.
    pub switching: Switching,
    /// Adaptive laws.
    pub adaptation: Adaptation,
    /// Form h and sig(·)^γ on the error with motor entries scaled to the link side (§3.1 item 1).
    pub consistent_units: bool,
    /// Use ‖[C3 C4]‖ instead of ‖C‖ in K and the adaptive laws (§3.1 item 3).
    pub norm_c34: bool,
    /// Start on the surface, z(0) = −e(0)/k (§3.1 item 4).
    pub start_on_surface: bool,
    /// Paper-literal 2n × 4n surface with (CB)⁺ — an experiment, not convergent.
    pub literal_2n: bool,
    /// The coordinates in which C, ‖C‖, h, sig(·)^γ and the state norm are formed: fjm's
    /// `[q, θm, q̇, θ̇m]` (default) or the paper's `[α, θm, α̇, θ̇m]` ([`Coordinates`]).
    pub coordinates: Coordinates,
}

impl Default for RafsmcConfig {
    fn default() -> Self {
        Self {
            k: 4.0,
            gamma: 0.7,
            mu: 0.8,
            rho: 2.0,
            surface: SurfaceSpec::default(),
            bound: BoundFunction::ErrorNorm,
            switching: Switching::Sampled { bandwidth: 0.1 },
            adaptation: Adaptation::default(),
            consistent_units: true,
            norm_c34: true,
            start_on_surface: true,
            literal_2n: false,
            coordinates: Coordinates::Fjm,
        }
    }
}

impl RafsmcConfig {
    /// The paper's controller as printed (with the n×4n surface so that it is well-posed):
    /// the paper's coordinates (55), raw units, ‖C‖, sign switching, no leakage, no freezing
    /// while saturated, not started on the surface.
    pub fn paper_exact() -> Self {
        Self {
            coordinates: Coordinates::Paper,
            switching: Switching::Sign,
            adaptation: Adaptation { leakage: 0.0, freeze_when_saturated: false, ..Adaptation::default() },
            consistent_units: false,
            norm_c34: false,
            start_on_surface: false,
            ..Self::default()
        }
    }

    /// Checks every gain: γ ∈ (0,1), k, μ, ρ > 0, adaptive gains ≥ 0, switching widths > 0.
    pub fn validate(&self) -> Result<(), ControlError> {
        let bad = |name: &str, reason: String| Err(ControlError::InvalidParameter { name: name.into(), reason });
        if !(self.gamma > 0.0 && self.gamma < 1.0) {
            return bad("gamma", format!("must lie in (0, 1), got {}", self.gamma));
        }
        for (name, v) in [("k", self.k), ("mu", self.mu), ("rho", self.rho)] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, format!("must be > 0, got {v}"));
            }
        }
        let a = &self.adaptation;
        for (name, v) in [
            ("adaptation.k1", a.k1),
            ("adaptation.k2", a.k2),
            ("adaptation.alpha0", a.alpha0),
            ("adaptation.beta0", a.beta0),
            ("adaptation.leakage", a.leakage),
            ("adaptation.dead_zone", a.dead_zone),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, format!("must be ≥ 0, got {v}"));
            }
        }
        if let Some(m) = a.max {
            if !(m.is_finite() && m > 0.0) {
                return bad("adaptation.max", format!("must be > 0, got {m}"));
            }
        }
        match self.switching {
            Switching::Sign => {}
            Switching::Paper { p, sigma_min } => {
                if !(p >= 2.0 && p.is_finite()) {
                    return bad("switching.p", format!("must be ≥ 2, got {p}"));
                }
                if !(sigma_min >= 0.0 && sigma_min.is_finite()) {
                    return bad("switching.sigma_min", format!("must be ≥ 0, got {sigma_min}"));
                }
            }
            Switching::Tanh { epsilon } | Switching::Sat { epsilon } => {
                if !(epsilon.is_finite() && epsilon > 0.0) {
                    return bad("switching.epsilon", format!("must be > 0, got {epsilon}"));
                }
            }
            Switching::Sampled { bandwidth } => {
                if !(bandwidth > 0.0 && bandwidth <= 1.0) {
                    return bad("switching.bandwidth", format!("must lie in (0, 1], got {bandwidth}"));
                }
            }
        }
        Ok(())
    }
}
