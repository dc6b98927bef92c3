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

impl ControllerSpec {
    /// Default gains by name: `rafsmc`, `rafsmc_paper` (the paper's choices as printed),
    /// `bl_smc`, `pd`, `composite`.
    pub fn default_for(name: &str) -> Option<ControllerSpec> {
        Some(match name {
            "rafsmc" => ControllerSpec::Rafsmc(RafsmcConfig::default()),
            "rafsmc_paper" => ControllerSpec::Rafsmc(RafsmcConfig::paper_exact()),
            "bl_smc" => ControllerSpec::BlSmc(BlSmcConfig::default()),
            "pd" => ControllerSpec::Pd(PdConfig::default()),
            "composite" => ControllerSpec::Composite(CompositeConfig::default()),
            _ => return None,
        })
    }

    /// The controller's short name.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerSpec::Rafsmc(_) => "rafsmc",
            ControllerSpec::BlSmc(_) => "bl_smc",
            ControllerSpec::Pd(_) => "pd",
            ControllerSpec::Composite(_) => "composite",
        }
    }

    /// Validates the gains that do not need a model.
    pub fn validate(&self) -> Result<(), ControlError> {
        match self {
            ControllerSpec::Rafsmc(c) => c.validate(),
            _ => Ok(()),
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
