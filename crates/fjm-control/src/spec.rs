//! Controllers described as data (scenario files) and built by name.

use fjm_plant::FjmModel;
use serde::{Deserialize, Serialize};

use crate::baselines::{BlSmc, BlSmcConfig, Composite, CompositeConfig, PdConfig, PdGravity};
use crate::controller::Controller;
use crate::error::ControlError;
use crate::rafsmc::{Rafsmc, RafsmcConfig};

/// A controller and its gains, as a scenario's `[controller]` table
/// (`kind = "rafsmc" | "bl_smc" | "pd" | "composite"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// The RAFSMC.
    Rafsmc(RafsmcConfig),
    /// Boundary-layer SMC with a fixed known bound.
    BlSmc(BlSmcConfig),
    /// PD on motor position with gravity compensation / feedforward.
    Pd(PdConfig),
    /// Singular-perturbation composite control.
    Composite(CompositeConfig),
}

/// The built-in controller kinds: the one list that scenario files, presets, error messages
/// and the CLI's help are made from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ControllerKind {
    /// The RAFSMC ([`Rafsmc`]).
    Rafsmc,
    /// Boundary-layer SMC ([`BlSmc`]).
    BlSmc,
    /// PD + feedforward ([`PdGravity`]).
    Pd,
    /// Composite control ([`Composite`]).
    Composite,
}

impl ControllerKind {
    /// Every built-in kind.
    pub const ALL: [ControllerKind; 4] = [ControllerKind::Rafsmc, ControllerKind::BlSmc, ControllerKind::Pd, ControllerKind::Composite];

    /// Its `kind = "…"` name.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Rafsmc => "rafsmc",
            ControllerKind::BlSmc => "bl_smc",
            ControllerKind::Pd => "pd",
            ControllerKind::Composite => "composite",
        }
    }

    /// The kind of a name, if built in.
    pub fn from_name(name: &str) -> Option<ControllerKind> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The named presets of this kind besides its own name: `rafsmc_paper` (the paper's
    /// choices as printed) for RAFSMC.
    pub fn extra_presets(self) -> &'static [&'static str] {
        match self {
            ControllerKind::Rafsmc => &["rafsmc_paper"],
            _ => &[],
        }
    }

    /// The default gains of this kind.
    pub fn default_spec(self) -> ControllerSpec {
        match self {
            ControllerKind::Rafsmc => ControllerSpec::Rafsmc(RafsmcConfig::default()),
            ControllerKind::BlSmc => ControllerSpec::BlSmc(BlSmcConfig::default()),
            ControllerKind::Pd => ControllerSpec::Pd(PdConfig::default()),
            ControllerKind::Composite => ControllerSpec::Composite(CompositeConfig::default()),
        }
    }
}

/// The preset names, in order: each kind of [`ControllerKind::ALL`] followed by its
/// [`ControllerKind::extra_presets`] (`rafsmc, rafsmc_paper, bl_smc, pd, composite`).
pub fn preset_names() -> Vec<&'static str> {
    ControllerKind::ALL.iter().flat_map(|k| std::iter::once(k.name()).chain(k.extra_presets().iter().copied())).collect()
}

impl ControllerSpec {
    /// Default gains by preset name ([`preset_names`]): a kind's name gives its defaults,
    /// `rafsmc_paper` the paper's choices as printed.
    pub fn default_for(name: &str) -> Option<ControllerSpec> {
        if name == "rafsmc_paper" {
            return Some(ControllerSpec::Rafsmc(RafsmcConfig::paper_exact()));
        }
        ControllerKind::from_name(name).map(ControllerKind::default_spec)
    }

    /// [`ControllerSpec::default_for`] as a `Result`.
    ///
    /// # Errors
    /// [`ControlError::UnknownController`] listing the preset names.
    pub fn preset(name: &str) -> Result<ControllerSpec, ControlError> {
        Self::default_for(name).ok_or_else(|| ControlError::UnknownController { name: name.to_string() })
    }

    /// Its kind.
    pub fn kind(&self) -> ControllerKind {
        match self {
            ControllerSpec::Rafsmc(_) => ControllerKind::Rafsmc,
            ControllerSpec::BlSmc(_) => ControllerKind::BlSmc,
            ControllerSpec::Pd(_) => ControllerKind::Pd,
            ControllerSpec::Composite(_) => ControllerKind::Composite,
        }
    }

    /// The controller's short name (its kind's).
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// Validates the gains that do not need a model (each config's `validate`).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the gain.
    pub fn validate(&self) -> Result<(), ControlError> {
        match self {
            ControllerSpec::Rafsmc(c) => c.validate(),
            ControllerSpec::BlSmc(c) => c.validate(),
            ControllerSpec::Pd(c) => c.validate(),
            ControllerSpec::Composite(c) => c.validate(),
        }
    }
}

/// Builds a controller on the nominal model, designing model-based gains at `q_design` for a
/// digital loop of period `ts` (`None`: a design that ignores the sampling, e.g. for analysis),
/// with `along` further configurations the design must also suit (samples of the reference).
pub fn build_controller(
    spec: &ControllerSpec,
    nominal: &FjmModel,
    q_design: &[f64],
    ts: Option<f64>,
    along: &[Vec<f64>],
) -> Result<Box<dyn Controller>, ControlError> {
    let nominal = nominal.clone();
    Ok(match (spec, ts) {
        (ControllerSpec::Rafsmc(c), Some(ts)) => Box::new(Rafsmc::for_period(c.clone(), nominal, q_design, ts, along)?),
        (ControllerSpec::Rafsmc(c), None) => Box::new(Rafsmc::new(c.clone(), nominal, q_design)?),
        (ControllerSpec::BlSmc(c), Some(ts)) => Box::new(BlSmc::for_period(c.clone(), nominal, q_design, ts, along)?),
        (ControllerSpec::BlSmc(c), None) => Box::new(BlSmc::new(c.clone(), nominal, q_design)?),
        (ControllerSpec::Pd(c), _) => Box::new(PdGravity::new(c.clone(), nominal, q_design)?),
        (ControllerSpec::Composite(c), _) => Box::new(Composite::new(c.clone(), nominal, q_design)?),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_name_resolves_and_every_kind_is_a_preset() {
        let names = preset_names();
        assert_eq!(names, ["rafsmc", "rafsmc_paper", "bl_smc", "pd", "composite"]);
        for n in &names {
            let spec = ControllerSpec::preset(n).unwrap();
            assert!(n.starts_with(spec.name()), "{n}");
            spec.validate().unwrap();
        }
        for k in ControllerKind::ALL {
            assert_eq!(ControllerSpec::default_for(k.name()).unwrap().kind(), k);
        }
        let e = ControllerSpec::preset("lqr").unwrap_err().to_string();
        assert!(e.contains("lqr") && e.contains("rafsmc_paper, bl_smc, pd, composite"), "{e}");
    }

    #[test]
    fn validate_checks_every_kind_without_a_model() {
        let bad = [
            ControllerSpec::BlSmc(BlSmcConfig { phi: 0.0, ..Default::default() }),
            ControllerSpec::Pd(PdConfig { damping_ratio: f64::NAN, ..Default::default() }),
            ControllerSpec::Composite(CompositeConfig { fast_damping_ratio: -1.0, ..Default::default() }),
        ];
        for (spec, key) in bad.iter().zip(["phi", "damping_ratio", "fast_damping_ratio"]) {
            assert!(matches!(spec.validate(), Err(ControlError::InvalidParameter { ref name, .. }) if name == key), "{spec:?}");
        }
    }
}
