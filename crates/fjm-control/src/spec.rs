//! Controllers described as data (scenario files) and built by name.

use fjm_plant::FjmModel;
use serde::de::{self, Unexpected};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::baselines::{BlSmcConfig, CompositeConfig, PdConfig};
use crate::config::{ControllerConfig, CustomSpec, DesignContext};
use crate::controller::Controller;
use crate::error::ControlError;
pub use crate::kind::{preset_names, ControllerKind};
use crate::rafsmc::RafsmcConfig;

/// A controller and its gains, as a scenario's `[controller]` table
/// (`kind = "rafsmc" | "bl_smc" | "pd" | "composite"`, or a kind a registry adds).
///
/// Reading is strict for the built-in kinds; any other kind is kept as its table
/// ([`ControllerSpec::Custom`]) for the registry that knows it to check and build
/// (`fjm_sim::Registry`; without one, an unknown kind is refused when the scenario is
/// validated).
#[derive(Clone, Debug, PartialEq)]
pub enum ControllerSpec {
    /// The RAFSMC.
    Rafsmc(RafsmcConfig),
    /// Boundary-layer SMC with a fixed known bound.
    BlSmc(BlSmcConfig),
    /// PD on motor position with gravity compensation / feedforward.
    Pd(PdConfig),
    /// Singular-perturbation composite control.
    Composite(CompositeConfig),
    /// A kind that is not built in, with its table as written.
    Custom(CustomSpec),
}

/// The serde form of the built-in kinds (internally tagged by `kind`).
#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum Builtin {
    Rafsmc(RafsmcConfig),
    BlSmc(BlSmcConfig),
    Pd(PdConfig),
    Composite(CompositeConfig),
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum BuiltinRef<'a> {
    Rafsmc(&'a RafsmcConfig),
    BlSmc(&'a BlSmcConfig),
    Pd(&'a PdConfig),
    Composite(&'a CompositeConfig),
}

impl Serialize for ControllerSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            ControllerSpec::Rafsmc(c) => BuiltinRef::Rafsmc(c).serialize(s),
            ControllerSpec::BlSmc(c) => BuiltinRef::BlSmc(c).serialize(s),
            ControllerSpec::Pd(c) => BuiltinRef::Pd(c).serialize(s),
            ControllerSpec::Composite(c) => BuiltinRef::Composite(c).serialize(s),
            ControllerSpec::Custom(c) => c.to_table().serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for ControllerSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut table = toml::Table::deserialize(d)?;
        let kind = match table.get("kind") {
            None => return Err(de::Error::missing_field("kind")),
            Some(toml::Value::String(k)) => k.clone(),
            Some(other) => return Err(de::Error::invalid_type(Unexpected::Other(other.type_str()), &"a controller kind name")),
        };
        if ControllerKind::from_name(&kind).is_none() {
            table.remove("kind");
            return Ok(ControllerSpec::Custom(CustomSpec { kind, table }));
        }
        let b = Builtin::deserialize(fjm_toml::ValueDeserializer::<D::Error>::new(&toml::Value::Table(table)))?;
        Ok(match b {
            Builtin::Rafsmc(c) => ControllerSpec::Rafsmc(c),
            Builtin::BlSmc(c) => ControllerSpec::BlSmc(c),
            Builtin::Pd(c) => ControllerSpec::Pd(c),
            Builtin::Composite(c) => ControllerSpec::Composite(c),
        })
    }
}

impl ControllerKind {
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

    /// Its built-in kind (`None` for [`ControllerSpec::Custom`]).
    pub fn kind(&self) -> Option<ControllerKind> {
        Some(match self {
            ControllerSpec::Rafsmc(_) => ControllerKind::Rafsmc,
            ControllerSpec::BlSmc(_) => ControllerKind::BlSmc,
            ControllerSpec::Pd(_) => ControllerKind::Pd,
            ControllerSpec::Composite(_) => ControllerKind::Composite,
            ControllerSpec::Custom(_) => return None,
        })
    }

    /// The controller's kind name (`rafsmc`, …, or the custom kind's).
    pub fn name(&self) -> &str {
        match self {
            ControllerSpec::Custom(c) => &c.kind,
            builtin => builtin.kind().map_or("", ControllerKind::name),
        }
    }

    /// Validates the gains that do not need a model (each config's `validate`); a custom
    /// kind is the registry's to check (`Ok` here).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the gain.
    pub fn validate(&self) -> Result<(), ControlError> {
        match self {
            ControllerSpec::Rafsmc(c) => c.validate(),
            ControllerSpec::BlSmc(c) => c.validate(),
            ControllerSpec::Pd(c) => c.validate(),
            ControllerSpec::Composite(c) => c.validate(),
            ControllerSpec::Custom(_) => Ok(()),
        }
    }
}

/// Builds a built-in controller on the nominal model, designing model-based gains at `q_design` for a
/// digital loop of period `ts` (`None`: a design that ignores the sampling, e.g. for analysis),
/// with `along` further configurations the design must also suit (samples of the reference).
///
/// # Errors
/// The design's; [`ControlError::UnknownController`] for a [`ControllerSpec::Custom`] (a
/// registry builds those).
pub fn build_controller(
    spec: &ControllerSpec,
    nominal: &FjmModel,
    q_design: &[f64],
    ts: Option<f64>,
    along: &[Vec<f64>],
) -> Result<Box<dyn Controller>, ControlError> {
    let ctx = DesignContext { nominal, q_design, ts, along };
    match spec {
        ControllerSpec::Rafsmc(c) => c.build(&ctx),
        ControllerSpec::BlSmc(c) => c.build(&ctx),
        ControllerSpec::Pd(c) => c.build(&ctx),
        ControllerSpec::Composite(c) => c.build(&ctx),
        ControllerSpec::Custom(c) => Err(ControlError::UnknownController { name: c.kind.clone() }),
    }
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
            assert_eq!(ControllerSpec::default_for(k.name()).unwrap().kind(), Some(k));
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

#[cfg(test)]
mod serde_tests {
    use super::*;

    #[test]
    fn built_in_kinds_read_strictly_and_other_kinds_keep_their_table() {
        let spec: ControllerSpec = fjm_toml::from_str("kind = \"pd\"\nbandwidth_factor = 0.3\n").unwrap();
        assert_eq!(spec, ControllerSpec::Pd(PdConfig { bandwidth_factor: 0.3, ..Default::default() }));
        #[derive(Deserialize, Debug)]
        #[allow(dead_code)]
        struct Doc {
            controller: ControllerSpec,
        }
        let e = fjm_toml::from_str::<Doc>("[controller]\nkind = \"pd\"\nbandwidth_factr = 0.3\n").unwrap_err();
        assert_eq!((e.path.as_str(), e.location.map(|l| l.line)), ("controller.bandwidth_factr", Some(3)), "{e}");
        let spec: ControllerSpec = fjm_toml::from_str("kind = \"my_smc\"\nmy_gain = 2.0\n").unwrap();
        let ControllerSpec::Custom(c) = &spec else { panic!("{spec:?}") };
        assert_eq!((c.kind.as_str(), c.table["my_gain"].as_float()), ("my_smc", Some(2.0)));
        assert_eq!(spec.name(), "my_smc");
        // Round trip through a table (sweeps, summary.json).
        let t = toml::Table::try_from(&spec).unwrap();
        assert_eq!(t["kind"].as_str(), Some("my_smc"));
        assert_eq!(t.try_into::<ControllerSpec>().unwrap(), spec);
        assert!(fjm_toml::from_str::<ControllerSpec>("bandwidth_factor = 0.3\n").unwrap_err().to_string().contains("kind"));
    }
}
