//! Controller configurations as a trait: what a scenario's `[controller]` table deserializes
//! into, how it is checked without a model and how it builds its controller. The built-in
//! configurations implement it, and so can a user's (registered under a kind name with
//! `fjm_sim::Registry`).

use fjm_plant::FjmModel;
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::baselines::{BlSmc, BlSmcConfig, Composite, CompositeConfig, PdConfig, PdGravity};
use crate::controller::Controller;
use crate::error::ControlError;
use crate::rafsmc::{Rafsmc, RafsmcConfig};

/// What a controller is designed on: the **nominal** model (the controller keeps its own
/// copy), the configuration of the design (the reference at t = 0), the control period, and
/// further configurations the design must also suit (samples of the reference).
#[derive(Clone, Copy, Debug)]
pub struct DesignContext<'a> {
    /// The nominal model.
    pub nominal: &'a FjmModel,
    /// The design configuration q (n).
    pub q_design: &'a [f64],
    /// The control period Ts \[s\] (`None`: a design that ignores the sampling).
    pub ts: Option<f64>,
    /// Further configurations along the reference (each n).
    pub along: &'a [Vec<f64>],
}

/// A controller's configuration: the table of `[controller]` (without `kind`), read strictly
/// by serde (use `#[serde(deny_unknown_fields)]`, and `default` for optional keys).
pub trait ControllerConfig: Serialize + DeserializeOwned + Clone + Send + Sync + 'static {
    /// Checks what needs no model (signs and ranges of gains), naming the key in
    /// [`ControlError::InvalidParameter`]. Default: nothing to check.
    ///
    /// # Errors
    /// The first gain out of range.
    fn validate(&self) -> Result<(), ControlError> {
        Ok(())
    }

    /// Builds the controller on the design context.
    ///
    /// # Errors
    /// A design that fails (e.g. a singular input matrix) or a gain out of range.
    fn build(&self, ctx: &DesignContext<'_>) -> Result<Box<dyn Controller>, ControlError>;
}

impl ControllerConfig for RafsmcConfig {
    fn validate(&self) -> Result<(), ControlError> {
        RafsmcConfig::validate(self)
    }
    fn build(&self, ctx: &DesignContext<'_>) -> Result<Box<dyn Controller>, ControlError> {
        let nominal = ctx.nominal.clone();
        Ok(match ctx.ts {
            Some(ts) => Box::new(Rafsmc::for_period(self.clone(), nominal, ctx.q_design, ts, ctx.along)?),
            None => Box::new(Rafsmc::new(self.clone(), nominal, ctx.q_design)?),
        })
    }
}

impl ControllerConfig for BlSmcConfig {
    fn validate(&self) -> Result<(), ControlError> {
        BlSmcConfig::validate(self)
    }
    fn build(&self, ctx: &DesignContext<'_>) -> Result<Box<dyn Controller>, ControlError> {
        let nominal = ctx.nominal.clone();
        Ok(match ctx.ts {
            Some(ts) => Box::new(BlSmc::for_period(self.clone(), nominal, ctx.q_design, ts, ctx.along)?),
            None => Box::new(BlSmc::new(self.clone(), nominal, ctx.q_design)?),
        })
    }
}

impl ControllerConfig for PdConfig {
    fn validate(&self) -> Result<(), ControlError> {
        PdConfig::validate(self)
    }
    fn build(&self, ctx: &DesignContext<'_>) -> Result<Box<dyn Controller>, ControlError> {
        Ok(Box::new(PdGravity::new(self.clone(), ctx.nominal.clone(), ctx.q_design)?))
    }
}

impl ControllerConfig for CompositeConfig {
    fn validate(&self) -> Result<(), ControlError> {
        CompositeConfig::validate(self)
    }
    fn build(&self, ctx: &DesignContext<'_>) -> Result<Box<dyn Controller>, ControlError> {
        Ok(Box::new(Composite::new(self.clone(), ctx.nominal.clone(), ctx.q_design)?))
    }
}

/// A table of a kind that is not built in (`kind = "my_smc"`): kept as written, checked and
/// built by the registry that knows the kind (`fjm_sim::Registry`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CustomSpec {
    /// The kind name.
    pub kind: String,
    /// The other keys of the table, as written.
    pub table: toml::Table,
}

impl CustomSpec {
    /// A kind with an empty table (its configuration's defaults).
    pub fn new(kind: impl Into<String>) -> Self {
        Self { kind: kind.into(), table: toml::Table::new() }
    }

    /// The table with `kind` (what a scenario file says).
    pub fn to_table(&self) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("kind".into(), toml::Value::String(self.kind.clone()));
        t.extend(self.table.iter().map(|(k, v)| (k.clone(), v.clone())));
        t
    }

    /// Reads the table strictly into the configuration type `C`: an error names the key
    /// relative to the table (`my_gain`, `inner.k`) with what is wrong (unknown key with a
    /// suggestion, wrong type, missing key); the caller prefixes and locates it.
    ///
    /// # Errors
    /// The strict reader's error.
    #[allow(clippy::result_large_err)] // read once per run; the error carries the key path
    pub fn parse<C: serde::de::DeserializeOwned>(&self) -> Result<C, fjm_toml::Error> {
        // Through text, so that the strict reader knows every key's path.
        let text = toml::to_string(&self.table).unwrap_or_default();
        fjm_toml::from_str(&text)
    }
}
