//! [`Registry`]: the controller, reference and disturbance-term kinds a program adds to fjm's
//! scenario files, passed in as a value (no global state).
//!
//! A kind is a name and a configuration type: `[controller] kind = "my_smc"` is read
//! strictly into the user's type (serde, `#[serde(deny_unknown_fields)]`), with the same
//! one-line errors as the built-in kinds (the key and its line), checked by its `validate`
//! before anything is built, and built on the nominal model by its `build`. Sweeps over
//! `controller.<key>` and `fjm compare --controllers my_smc,…` work on it like on the
//! built-in kinds.
//!
//! ```
//! use fjm_control::{Controller, ControllerConfig, ControlError, DesignContext, ReferenceSample};
//! use fjm_sim::Registry;
//!
//! #[derive(Clone, serde::Serialize, serde::Deserialize)]
//! #[serde(deny_unknown_fields)]
//! struct ZeroConfig { #[serde(default)] scale: f64 }
//!
//! struct Zero(usize);
//! impl Controller for Zero {
//!     fn name(&self) -> &str { "zero" }
//!     fn n(&self) -> usize { self.0 }
//!     fn compute(&mut self, _: f64, _: &[f64], _: &ReferenceSample<'_>, _: &[f64], u: &mut [f64], _: &mut [f64]) { u.fill(0.0) }
//! }
//!
//! impl ControllerConfig for ZeroConfig {
//!     fn build(&self, ctx: &DesignContext<'_>) -> Result<Box<dyn Controller>, ControlError> {
//!         Ok(Box::new(Zero(ctx.nominal.n())))
//!     }
//! }
//!
//! let registry = Registry::new().with_controller::<ZeroConfig>("zero")?;
//! assert!(registry.controller_names().contains(&"zero".to_string()));
//! # Ok::<(), fjm_sim::RegistryError>(())
//! ```

use std::collections::BTreeMap;
use std::fmt;
use std::marker::PhantomData;
use std::sync::{Arc, LazyLock};

use fjm_control::{
    build_controller, ControlError, Controller, ControllerConfig, ControllerKind, ControllerSpec, CustomSpec, DesignContext, Reference,
};
use fjm_plant::{Channel, CustomTerm, Disturbances, FjmModel, Term, UserTerm};
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::error::ScenarioError;

/// A user's reference-trajectory kind: the table of `[reference] kind = "…"` (without
/// `kind`), read strictly by serde, checked without a model and built on the nominal model.
pub trait ReferenceConfig: Serialize + DeserializeOwned + Clone + Send + Sync + 'static {
    /// Checks what needs no model, naming the key in [`ControlError::InvalidParameter`].
    /// Default: nothing to check.
    ///
    /// # Errors
    /// The first value out of range.
    fn validate(&self) -> Result<(), ControlError> {
        Ok(())
    }

    /// Builds the reference (`x_des`, `ẋ_des`, 4n each) on the nominal model.
    ///
    /// # Errors
    /// A value that does not fit the robot.
    fn build(&self, nominal: &FjmModel) -> Result<Box<dyn Reference>, ControlError>;
}

/// A user's disturbance or fault term kind: the table of a `[disturbances]` term
/// `{ kind = "…", … }` (without `kind`), read strictly by serde, checked without a model and
/// built on the plant it disturbs into the [`UserTerm`] the right-hand side evaluates.
///
/// ```
/// use std::sync::Arc;
/// use fjm_control::ControlError;
/// use fjm_plant::{EvalContext, FjmModel, UserTerm};
/// use fjm_sim::{Registry, TermConfig};
///
/// /// `{ kind = "ramp", slope = 0.1 }`: `slope · t`.
/// #[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
/// #[serde(deny_unknown_fields)]
/// struct Ramp { slope: f64 }
/// impl UserTerm for Ramp {
///     fn eval(&self, ctx: &EvalContext<'_>, _joint: usize) -> f64 { self.slope * ctx.t }
///     fn uses_tracking_error(&self) -> bool { false }
/// }
/// impl TermConfig for Ramp {
///     fn validate(&self) -> Result<(), ControlError> {
///         if self.slope.is_finite() { Ok(()) } else {
///             Err(ControlError::InvalidParameter { name: "slope".into(), reason: format!("must be finite, got {}", self.slope) })
///         }
///     }
///     fn build(&self, _plant: &FjmModel) -> Result<Arc<dyn UserTerm>, ControlError> { Ok(Arc::new(self.clone())) }
/// }
/// let registry = Registry::new().with_term::<Ramp>("ramp")?;
/// assert_eq!(registry.term_names(), ["ramp"]);
/// # Ok::<(), fjm_sim::RegistryError>(())
/// ```
pub trait TermConfig: Serialize + DeserializeOwned + Clone + Send + Sync + 'static {
    /// Checks what needs no model, naming the key in [`ControlError::InvalidParameter`].
    /// Default: nothing to check.
    ///
    /// # Errors
    /// The first value out of range.
    fn validate(&self) -> Result<(), ControlError> {
        Ok(())
    }

    /// Builds the term on the plant it disturbs (the perturbed plant of the run, the one that
    /// is integrated). One build per entry of a channel (per joint).
    ///
    /// # Errors
    /// A value that does not fit the robot.
    fn build(&self, plant: &FjmModel) -> Result<Arc<dyn UserTerm>, ControlError>;
}

/// Why a kind cannot be registered (a programming error of the registering program).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RegistryError {
    /// The name is a built-in kind or preset.
    #[error("`{kind}` is a built-in {what} kind or preset; choose another name")]
    BuiltIn {
        /// The name.
        kind: String,
        /// `controller`, `reference` or `disturbance term`.
        what: &'static str,
    },
    /// The name is registered twice.
    #[error("{what} kind `{kind}` is registered twice")]
    Duplicate {
        /// The name.
        kind: String,
        /// `controller`, `reference` or `disturbance term`.
        what: &'static str,
    },
    /// Not a usable name.
    #[error("`{kind}` is not a kind name (letters, digits and `_`, starting with a letter)")]
    BadName {
        /// The name.
        kind: String,
    },
}

trait ControllerEntry: Send + Sync {
    fn validate(&self, spec: &CustomSpec, key: &str) -> Result<(), ScenarioError>;
    fn build(&self, spec: &CustomSpec, key: &str, ctx: &DesignContext<'_>) -> Result<Box<dyn Controller>, ScenarioError>;
}

trait ReferenceEntry: Send + Sync {
    fn validate(&self, spec: &CustomSpec, key: &str) -> Result<(), ScenarioError>;
    fn build(&self, spec: &CustomSpec, key: &str, nominal: &FjmModel) -> Result<Box<dyn Reference>, ScenarioError>;
}

trait TermEntry: Send + Sync {
    fn validate(&self, spec: &CustomTerm, key: &str) -> Result<(), ScenarioError>;
    fn build(&self, spec: &CustomTerm, key: &str, plant: &FjmModel) -> Result<Arc<dyn UserTerm>, ScenarioError>;
}

struct Typed<C>(PhantomData<fn() -> C>);

/// Reads a custom table into `C`; errors name `key.<path>` (located later in the file).
fn parse<C: DeserializeOwned>(spec: &CustomSpec, key: &str) -> Result<C, ScenarioError> {
    spec.parse::<C>().map_err(|e| ScenarioError::from_toml(e, "").under(key))
}

impl<C: ControllerConfig> ControllerEntry for Typed<C> {
    fn validate(&self, spec: &CustomSpec, key: &str) -> Result<(), ScenarioError> {
        parse::<C>(spec, key)?.validate().map_err(|e| control_error(&e, key))
    }
    fn build(&self, spec: &CustomSpec, key: &str, ctx: &DesignContext<'_>) -> Result<Box<dyn Controller>, ScenarioError> {
        let c = parse::<C>(spec, key)?;
        c.validate().and_then(|()| c.build(ctx)).map_err(|e| control_error(&e, key))
    }
}

impl<R: ReferenceConfig> ReferenceEntry for Typed<R> {
    fn validate(&self, spec: &CustomSpec, key: &str) -> Result<(), ScenarioError> {
        parse::<R>(spec, key)?.validate().map_err(|e| control_error(&e, key))
    }
    fn build(&self, spec: &CustomSpec, key: &str, nominal: &FjmModel) -> Result<Box<dyn Reference>, ScenarioError> {
        let r = parse::<R>(spec, key)?;
        r.validate().and_then(|()| r.build(nominal)).map_err(|e| control_error(&e, key))
    }
}

/// Reads a custom term's table into `T`; errors name `key.<path>`.
fn parse_term<T: DeserializeOwned>(spec: &CustomTerm, key: &str) -> Result<T, ScenarioError> {
    // Through text, so that the strict reader knows every key's path.
    let text = toml::to_string(spec.table()).map_err(|e| ScenarioError::Invalid {
        origin: String::new(),
        key: key.to_string(),
        message: format!("cannot write the table as TOML: {e}"),
        location: None,
    })?;
    fjm_toml::from_str::<T>(&text).map_err(|e| ScenarioError::from_toml(e, "").under(key))
}

impl<T: TermConfig> TermEntry for Typed<T> {
    fn validate(&self, spec: &CustomTerm, key: &str) -> Result<(), ScenarioError> {
        parse_term::<T>(spec, key)?.validate().map_err(|e| control_error(&e, key))
    }
    fn build(&self, spec: &CustomTerm, key: &str, plant: &FjmModel) -> Result<Arc<dyn UserTerm>, ScenarioError> {
        let t = parse_term::<T>(spec, key)?;
        t.validate().and_then(|()| t.build(plant)).map_err(|e| control_error(&e, key))
    }
}

/// A controller error under `key` (`controller`, `controllers.pd`): the gain's dotted key.
pub(crate) fn control_error(e: &ControlError, key: &str) -> ScenarioError {
    let invalid = |k: String, message: String| ScenarioError::Invalid { origin: String::new(), key: k, message, location: None };
    match e {
        ControlError::InvalidParameter { name, reason } => invalid(format!("{key}.{name}"), reason.clone()),
        ControlError::Dimension { what, expected, got } => {
            invalid(format!("{key}.{what}"), format!("expected {expected} values, got {got}"))
        }
        other => invalid(key.to_string(), other.to_string()),
    }
}

/// The controller, reference and disturbance-term kinds a program adds to the built-in ones.
/// Cheap to clone (the entries are shared); [`Registry::new`] knows only the built-in kinds.
#[derive(Clone, Default)]
pub struct Registry {
    controllers: BTreeMap<String, Arc<dyn ControllerEntry>>,
    references: BTreeMap<String, Arc<dyn ReferenceEntry>>,
    terms: BTreeMap<String, Arc<dyn TermEntry>>,
}

impl fmt::Debug for Registry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Registry")
            .field("controllers", &self.controllers.keys().collect::<Vec<_>>())
            .field("references", &self.references.keys().collect::<Vec<_>>())
            .field("terms", &self.terms.keys().collect::<Vec<_>>())
            .finish()
    }
}

/// The built-in reference kinds (a registered kind may not take their names).
pub(crate) const BUILTIN_REFERENCE_KINDS: [&str; 2] = ["consistent", "explicit"];

fn check_name(kind: &str) -> Result<(), RegistryError> {
    let ok = kind.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) && kind.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(RegistryError::BadName { kind: kind.to_string() })
    }
}

impl Registry {
    /// The built-in kinds only.
    pub fn new() -> Self {
        Self::default()
    }

    /// The shared registry of the built-in kinds (what loading without a registry uses).
    pub fn builtin() -> Arc<Registry> {
        static BUILTIN: LazyLock<Arc<Registry>> = LazyLock::new(|| Arc::new(Registry::new()));
        Arc::clone(&BUILTIN)
    }

    /// Adds the controller kind `kind`, read into `C`.
    ///
    /// # Errors
    /// [`RegistryError`] for a built-in, repeated or malformed name.
    pub fn with_controller<C: ControllerConfig>(mut self, kind: &str) -> Result<Self, RegistryError> {
        check_name(kind)?;
        if fjm_control::preset_names().contains(&kind) {
            return Err(RegistryError::BuiltIn { kind: kind.to_string(), what: "controller" });
        }
        if self.controllers.contains_key(kind) {
            return Err(RegistryError::Duplicate { kind: kind.to_string(), what: "controller" });
        }
        self.controllers.insert(kind.to_string(), Arc::new(Typed::<C>(PhantomData)));
        Ok(self)
    }

    /// Adds the reference kind `kind`, read into `R`.
    ///
    /// # Errors
    /// [`RegistryError`] for a built-in, repeated or malformed name.
    pub fn with_reference<R: ReferenceConfig>(mut self, kind: &str) -> Result<Self, RegistryError> {
        check_name(kind)?;
        if BUILTIN_REFERENCE_KINDS.contains(&kind) {
            return Err(RegistryError::BuiltIn { kind: kind.to_string(), what: "reference" });
        }
        if self.references.contains_key(kind) {
            return Err(RegistryError::Duplicate { kind: kind.to_string(), what: "reference" });
        }
        self.references.insert(kind.to_string(), Arc::new(Typed::<R>(PhantomData)));
        Ok(self)
    }

    /// Adds the disturbance/fault term kind `kind`, read into `T`: a `[disturbances]` channel
    /// entry `{ kind = "…", … }` (alone or inside a `sum`).
    ///
    /// # Errors
    /// [`RegistryError`] for a built-in ([`Term::BUILTIN_KINDS`]), repeated or malformed name.
    pub fn with_term<T: TermConfig>(mut self, kind: &str) -> Result<Self, RegistryError> {
        check_name(kind)?;
        if Term::BUILTIN_KINDS.contains(&kind) {
            return Err(RegistryError::BuiltIn { kind: kind.to_string(), what: "disturbance term" });
        }
        if self.terms.contains_key(kind) {
            return Err(RegistryError::Duplicate { kind: kind.to_string(), what: "disturbance term" });
        }
        self.terms.insert(kind.to_string(), Arc::new(Typed::<T>(PhantomData)));
        Ok(self)
    }

    /// The registered disturbance-term kinds.
    pub fn term_names(&self) -> Vec<String> {
        self.terms.keys().cloned().collect()
    }

    /// Every controller name a scenario or `fjm compare` accepts: the built-in presets
    /// ([`fjm_control::preset_names`]), then the registered kinds.
    pub fn controller_names(&self) -> Vec<String> {
        fjm_control::preset_names().into_iter().map(str::to_string).chain(self.controllers.keys().cloned()).collect()
    }

    /// True for a registered (not built-in) controller kind.
    pub fn has_controller(&self, kind: &str) -> bool {
        self.controllers.contains_key(kind)
    }

    /// The default spec of a controller name: a preset, or a registered kind with an empty
    /// table (its type's serde defaults); `None` for an unknown name.
    pub fn default_controller(&self, name: &str) -> Option<ControllerSpec> {
        ControllerSpec::default_for(name).or_else(|| self.has_controller(name).then(|| ControllerSpec::Custom(CustomSpec::new(name))))
    }

    fn unknown_controller(&self, kind: &str, key: &str) -> ScenarioError {
        let kinds: Vec<String> = ControllerKind::ALL.iter().map(|k| k.name().to_string()).chain(self.controllers.keys().cloned()).collect();
        ScenarioError::Invalid {
            origin: String::new(),
            key: key.to_string(),
            message: format!("unknown controller kind `{kind}` (known: {})", kinds.join(", ")),
            location: None,
        }
    }

    /// Checks a controller spec without a model: a built-in kind's gains, or a registered
    /// kind's table read strictly into its type and validated. `key` is where the table is
    /// (`controller`, `controllers.my_smc`); errors name `key.<gain>`.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key (no file context yet).
    pub fn validate_controller(&self, spec: &ControllerSpec, key: &str) -> Result<(), ScenarioError> {
        match spec {
            ControllerSpec::Custom(c) => match self.controllers.get(&c.kind) {
                Some(entry) => entry.validate(c, key),
                None => Err(self.unknown_controller(&c.kind, &format!("{key}.kind"))),
            },
            builtin => builtin.validate().map_err(|e| control_error(&e, key)),
        }
    }

    /// Builds a controller (built-in or registered) on the design context.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key.
    pub fn build_controller(
        &self,
        spec: &ControllerSpec,
        key: &str,
        ctx: &DesignContext<'_>,
    ) -> Result<Box<dyn Controller>, ScenarioError> {
        match spec {
            ControllerSpec::Custom(c) => match self.controllers.get(&c.kind) {
                Some(entry) => entry.build(c, key, ctx),
                None => Err(self.unknown_controller(&c.kind, &format!("{key}.kind"))),
            },
            builtin => build_controller(builtin, ctx.nominal, ctx.q_design, ctx.ts, ctx.along).map_err(|e| control_error(&e, key)),
        }
    }

    fn unknown_reference(&self, kind: &str) -> ScenarioError {
        let kinds: Vec<&str> = BUILTIN_REFERENCE_KINDS.iter().copied().chain(self.references.keys().map(String::as_str)).collect();
        ScenarioError::Invalid {
            origin: String::new(),
            key: "reference.kind".into(),
            message: format!("unknown reference kind `{kind}` (known: {})", kinds.join(", ")),
            location: None,
        }
    }

    /// Checks a registered reference kind's table (read strictly, validated).
    ///
    /// # Errors
    /// [`ScenarioError`] naming `reference.<key>`.
    pub fn validate_reference(&self, spec: &CustomSpec) -> Result<(), ScenarioError> {
        match self.references.get(&spec.kind) {
            Some(entry) => entry.validate(spec, "reference"),
            None => Err(self.unknown_reference(&spec.kind)),
        }
    }

    /// Builds a registered reference kind on the nominal model.
    ///
    /// # Errors
    /// [`ScenarioError`] naming `reference.<key>`.
    pub fn build_reference(&self, spec: &CustomSpec, nominal: &FjmModel) -> Result<Box<dyn Reference>, ScenarioError> {
        match self.references.get(&spec.kind) {
            Some(entry) => entry.build(spec, "reference", nominal),
            None => Err(self.unknown_reference(&spec.kind)),
        }
    }

    fn unknown_term(&self, kind: &str, key: &str) -> ScenarioError {
        let kinds: Vec<&str> = Term::BUILTIN_KINDS.iter().copied().chain(self.terms.keys().map(String::as_str)).collect();
        let suggestion = fjm_toml::closest(kind, kinds.iter().copied()).map(|s| format!(", did you mean `{s}`?")).unwrap_or_default();
        let list = kinds.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ");
        ScenarioError::Invalid {
            origin: String::new(),
            key: format!("{key}.kind"),
            message: format!("unknown disturbance term kind `{kind}`{suggestion} (expected one of {list})"),
            location: None,
        }
    }

    /// Checks a scenario's `[disturbances]` terms without a model: the built-in terms'
    /// numbers ([`Term::check`]) and every custom term's table, read strictly into its
    /// registered type and validated (a custom term already built in code,
    /// [`Term::custom`], is taken as it is). Errors name the term's dotted key
    /// (`disturbances.link_uncertainty[1]`, `….terms[0].c`).
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key (no file context yet).
    pub fn validate_disturbances(&self, d: &Disturbances) -> Result<(), ScenarioError> {
        for c in Channel::ALL {
            for (i, t) in d.channel(c).iter().enumerate() {
                self.validate_term(t, &format!("disturbances.{}[{i}]", c.as_str()))?;
            }
        }
        Ok(())
    }

    fn validate_term(&self, t: &Term, key: &str) -> Result<(), ScenarioError> {
        match t {
            Term::Custom(c) if c.term().is_some() => Ok(()),
            Term::Custom(c) => match self.terms.get(c.kind()) {
                Some(entry) => entry.validate(c, key),
                None => Err(self.unknown_term(c.kind(), key)),
            },
            Term::Sum { terms } => terms.iter().enumerate().try_for_each(|(j, t)| self.validate_term(t, &format!("{key}.terms[{j}]"))),
            builtin => builtin.check().map_err(|message| ScenarioError::Invalid {
                origin: String::new(),
                key: key.to_string(),
                message,
                location: None,
            }),
        }
    }

    /// Builds every custom term of `d` in place on `plant` (the plant the terms disturb);
    /// the built-in terms and custom terms already built stay as they are. Afterwards `d` has no unbuilt term.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the term's key: an unknown kind, a table that does not read,
    /// a value its type refuses.
    pub fn build_disturbances(&self, d: &mut Disturbances, plant: &FjmModel) -> Result<(), ScenarioError> {
        for (c, i, t) in d.terms_mut() {
            self.build_term(t, &format!("disturbances.{}[{i}]", c.as_str()), plant)?;
        }
        Ok(())
    }

    fn build_term(&self, t: &mut Term, key: &str, plant: &FjmModel) -> Result<(), ScenarioError> {
        match t {
            Term::Custom(c) if c.term().is_some() => Ok(()),
            Term::Custom(c) => {
                let built = match self.terms.get(c.kind()) {
                    Some(entry) => entry.build(c, key, plant)?,
                    None => return Err(self.unknown_term(c.kind(), key)),
                };
                c.set_term(built);
                Ok(())
            }
            Term::Sum { terms } => {
                terms.iter_mut().enumerate().try_for_each(|(j, t)| self.build_term(t, &format!("{key}.terms[{j}]"), plant))
            }
            _ => Ok(()),
        }
    }
}
