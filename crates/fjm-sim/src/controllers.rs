//! The optional `[controllers.<name>]` tables of a scenario: the gains `fjm compare` uses for
//! the controllers other than the scenario's own `[controller]` (`fjm run` ignores them).
//!
//! ```toml
//! [controller]            # fjm run, and compare's `rafsmc`
//! kind = "rafsmc"
//! mu = 1.2
//! [controllers.pd]        # compare's `pd`
//! bandwidth_factor = 0.3
//! [controllers.rafsmc_paper]
//! adaptation = { k1 = 0.5 }
//! ```
//!
//! A table is named by a controller name of `fjm compare` ([`CONTROLLER_NAMES`], or a kind
//! of the scenario's [`Registry`]); its keys are those of `[controller]` for that name's
//! kind, checked as strictly (a registered kind's when the scenario is validated). `kind` is implied
//! by the name (`rafsmc_paper` is of kind `rafsmc`) and may only be given equal to it. The
//! keys given replace those of the name's preset (`ControllerSpec::default_for`, so
//! `[controllers.rafsmc_paper]` starts from the paper's choices); a sub-table is merged key
//! by key unless it names its own `kind`, then it replaces the preset's.

use std::collections::BTreeMap;
use std::fmt;

use fjm_control::{ControllerSpec, CustomSpec};
use serde::de::{self, DeserializeSeed, MapAccess, Unexpected, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

use crate::error::ScenarioError;
use crate::registry::Registry;

/// The controller names `fjm compare` knows, each a preset of one kind
/// ([`fjm_control::preset_names`], made from `ControllerKind::ALL`).
pub static CONTROLLER_NAMES: std::sync::LazyLock<Vec<&'static str>> = std::sync::LazyLock::new(fjm_control::preset_names);

/// `[controllers.<name>]`: gains by controller name, each a complete [`ControllerSpec`] (the
/// preset of that name with the table's keys applied).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[serde(transparent)]
pub struct ControllerTables(pub BTreeMap<String, ControllerSpec>);

impl ControllerTables {
    /// True without any table.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The gains given for `name`, if any.
    pub fn get(&self, name: &str) -> Option<&ControllerSpec> {
        self.0.get(name)
    }

    /// Validates every table's gains ([`Registry::validate_controller`]: a built-in kind's
    /// gains, a registered kind's table), that every name is known, and that none names the
    /// scenario's own controller kind `own_kind` (whose gains belong in `[controller]`).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `controllers.<name>[.<gain>]` (without file context).
    pub fn validate(&self, own_kind: &str, registry: &Registry) -> Result<(), ScenarioError> {
        let invalid = |key: String, message: String| ScenarioError::Invalid { origin: String::new(), key, message, location: None };
        for (name, spec) in &self.0 {
            if name == own_kind {
                return Err(invalid(
                    format!("controllers.{name}"),
                    format!(
                        "the scenario's `[controller]` is already `{own_kind}`; give its gains there (fjm compare uses them for `{name}`)"
                    ),
                ));
            }
            if let ControllerSpec::Custom(c) = spec {
                if !registry.has_controller(&c.kind) {
                    let known = registry.controller_names().join(", ");
                    return Err(invalid(format!("controllers.{name}"), format!("unknown controller `{name}` (known: {known})")));
                }
            }
            registry.validate_controller(spec, &format!("controllers.{name}"))?;
        }
        Ok(())
    }
}

/// Applies `over` onto `base`: keys replace, sub-tables merge key by key unless `over`'s
/// sub-table names its own `kind` (another variant), then it replaces.
fn overlay(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) if !o.contains_key("kind") => overlay(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Turns one table into the spec of controller `name`, on top of its preset. The errors are
/// the caller's (typed), so the scenario reader locates them under the table.
fn entry<E: de::Error>(name: &str, preset: &ControllerSpec, mut table: toml::Table) -> Result<ControllerSpec, E> {
    let kind = preset.name();
    match table.remove("kind") {
        None => {}
        Some(toml::Value::String(k)) if k == kind => {}
        Some(toml::Value::String(k)) => {
            let expected = format!("\"{kind}\" (the kind of `{name}`, implied by the table name `controllers.{name}`)");
            return Err(de::Error::invalid_value(Unexpected::Str(&k), &expected.as_str()));
        }
        Some(other) => {
            return Err(de::Error::invalid_type(Unexpected::Other(other.type_str()), &format!("the string \"{kind}\"").as_str()))
        }
    }
    let mut merged = toml::Table::try_from(preset).map_err(|e| de::Error::custom(format!("cannot write the preset of `{name}`: {e}")))?;
    overlay(&mut merged, table);
    ControllerSpec::deserialize(fjm_toml::ValueDeserializer::<E>::new(&toml::Value::Table(merged)))
}

struct Entry<'a> {
    name: &'a str,
    preset: ControllerSpec,
}

impl<'de> DeserializeSeed<'de> for Entry<'_> {
    type Value = ControllerSpec;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<ControllerSpec, D::Error> {
        let table = toml::Table::deserialize(d)?;
        entry(self.name, &self.preset, table)
    }
}

struct TablesVisitor;

impl<'de> Visitor<'de> for TablesVisitor {
    type Value = ControllerTables;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a table of controller tables (`[controllers.pd]`, …)")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ControllerTables, A::Error> {
        let mut out = BTreeMap::new();
        while let Some(name) = map.next_key::<String>()? {
            // A name that is no preset is a registered kind's (checked when validated), with
            // its table as written.
            let preset = ControllerSpec::default_for(&name).unwrap_or_else(|| ControllerSpec::Custom(CustomSpec::new(name.as_str())));
            let spec = map.next_value_seed(Entry { name: &name, preset })?;
            out.insert(name, spec);
        }
        Ok(ControllerTables(out))
    }
}

impl<'de> Deserialize<'de> for ControllerTables {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(TablesVisitor)
    }
}

#[cfg(test)]
mod tests {
    use fjm_control::{PdConfig, RafsmcConfig};

    use crate::scenario::{Scenario, ScenarioError};

    const BASE: &str = r#"name = "t"
[robot]
urdf = "a.urdf"
drives = "a.drives.toml"
[reference]
kind = "consistent"
trajectory = { kind = "signals", joints = [{ kind = "sine", amplitude = 0.5, omega = 1.0 }] }
[controller]
kind = "rafsmc"
[timing]
duration = 1.0
control_rate = 1000.0
"#;

    fn parse(extra: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str(&format!("{BASE}{extra}"), "t.toml")
    }

    use fjm_control::ControllerSpec;

    #[test]
    fn a_table_sets_the_gains_of_its_name_with_the_kind_implied() {
        let s = parse("[controllers.pd]\nbandwidth_factor = 0.3\n[controllers.bl_smc]\nkind = \"bl_smc\"\neta = 3\n").unwrap();
        assert_eq!(s.controllers.get("pd"), Some(&ControllerSpec::Pd(PdConfig { bandwidth_factor: 0.3, ..PdConfig::default() })));
        assert!(matches!(s.controllers.get("bl_smc"), Some(ControllerSpec::BlSmc(c)) if c.eta == 3.0));
        assert!(s.controllers.get("composite").is_none());
        // Round trip through a table (sweeps) and the serialized form (summary.json).
        assert_eq!(Scenario::from_table(s.to_table(), "t").unwrap(), s);
    }

    #[test]
    fn rafsmc_paper_starts_from_the_paper_preset() {
        let s = parse("[controllers.rafsmc_paper]\nmu = 1.5\nadaptation = { k1 = 0.5 }\n").unwrap();
        let paper = RafsmcConfig::paper_exact();
        let Some(ControllerSpec::Rafsmc(c)) = s.controllers.get("rafsmc_paper") else { panic!("{:?}", s.controllers) };
        assert_eq!(c.mu, 1.5);
        assert_eq!(c.adaptation.k1, 0.5);
        assert_eq!(c.adaptation.leakage, paper.adaptation.leakage);
        assert_eq!((c.switching, c.consistent_units, c.start_on_surface), (paper.switching, false, false));
        assert_eq!(Scenario::from_table(s.to_table(), "t").unwrap(), s);
    }

    #[test]
    fn tables_are_checked_strictly_with_key_and_line() {
        let e = parse("[controllers.pd]\nbandwidth_factr = 0.3\n").unwrap_err();
        assert!(matches!(e, ScenarioError::UnknownKey { .. }), "{e}");
        assert_eq!(e.key(), "controllers.pd.bandwidth_factr", "{e}");
        assert_eq!(e.location().unwrap().line, 14, "{e}");
        let e = parse("[controllers.pd]\ndamping_ratio = \"high\"\n").unwrap_err();
        assert_eq!(e.key(), "controllers.pd.damping_ratio", "{e}");
        let e = parse("[controllers.lqr]\nq = 1\n").unwrap_err();
        assert_eq!(e.key(), "controllers.lqr", "{e}");
        assert!(e.to_string().contains("bl_smc"), "{e}");
        let e = parse("[controllers.pd]\nkind = \"bl_smc\"\n").unwrap_err();
        assert_eq!(e.key(), "controllers.pd.kind", "{e}");
        assert!(e.to_string().contains("implied by the table name"), "{e}");
        let e = parse("[controllers.rafsmc_paper]\ngamma = 1.5\n").unwrap_err();
        assert_eq!(e.key(), "controllers.rafsmc_paper.gamma", "{e}");
        assert_eq!(e.location().unwrap().line, 14, "{e}");
        // The scenario's own kind belongs in [controller].
        let e = parse("[controllers.rafsmc]\nmu = 1.0\n").unwrap_err();
        assert_eq!(e.key(), "controllers.rafsmc", "{e}");
    }
}
