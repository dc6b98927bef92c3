//! [`ScenarioError`]: what is wrong with a scenario, at which dotted key, and where in the file.
//! Below [`scenario`](crate::scenario) and everything that reads or builds one (the registry,
//! `[controllers]`, the pre-run check, sweeps), so each of them can name the key at fault.

use std::path::PathBuf;

use fjm_toml::{ErrorKind, KeyIndex, Location};

/// Why a scenario cannot be run. Every variant names the dotted key at fault; `location` is
/// the key's line and column in the file when known.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("cannot read scenario `{}`: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        message: String,
    },
    /// Not valid TOML.
    #[error("{origin}: TOML syntax error{}: {message}", at(.location))]
    Syntax {
        /// The file (or `<embedded>`).
        origin: String,
        /// Where.
        location: Option<Location>,
        /// What the parser said.
        message: String,
    },
    /// A key the format does not know.
    #[error("{origin}{}: unknown key `{key}`{}{}", at(.location), did_you_mean(.suggestion), expected_list(.expected))]
    UnknownKey {
        /// The file.
        origin: String,
        /// Dotted key.
        key: String,
        /// The keys allowed there (`` `a`, `b` ``).
        expected: Option<String>,
        /// The allowed key closest to the one found, if close.
        suggestion: Option<String>,
        /// Where.
        location: Option<Location>,
    },
    /// A required key is missing.
    #[error("{origin}{}: missing key `{key}`", at(.location))]
    MissingKey {
        /// The file.
        origin: String,
        /// Dotted key.
        key: String,
        /// Where (the enclosing table).
        location: Option<Location>,
    },
    /// A value of the wrong type (or an unknown variant name).
    #[error("{origin}{}: `{key}`: {message}", at(.location))]
    WrongType {
        /// The file.
        origin: String,
        /// Dotted key.
        key: String,
        /// What was expected and found.
        message: String,
        /// Where.
        location: Option<Location>,
    },
    /// A value out of its range, a length that does not fit the robot, a file that cannot be
    /// loaded, controller gains that cannot be built.
    #[error("{origin}{}: `{key}`: {message}", at(.location))]
    Invalid {
        /// The file.
        origin: String,
        /// Dotted key.
        key: String,
        /// What is wrong.
        message: String,
        /// Where.
        location: Option<Location>,
    },
}

fn at(loc: &Option<Location>) -> String {
    loc.map(|l| format!(": {l}")).unwrap_or_default()
}

fn did_you_mean(s: &Option<String>) -> String {
    s.as_ref().map(|s| format!(", did you mean `{s}`?")).unwrap_or_default()
}

fn expected_list(e: &Option<String>) -> String {
    e.as_ref().map(|e| format!(" (expected {e})")).unwrap_or_default()
}

impl ScenarioError {
    /// The dotted key at fault (empty for I/O and syntax errors).
    pub fn key(&self) -> &str {
        match self {
            ScenarioError::UnknownKey { key, .. }
            | ScenarioError::MissingKey { key, .. }
            | ScenarioError::WrongType { key, .. }
            | ScenarioError::Invalid { key, .. } => key,
            ScenarioError::Io { .. } | ScenarioError::Syntax { .. } => "",
        }
    }

    /// Where in the file, when known.
    pub fn location(&self) -> Option<Location> {
        match self {
            ScenarioError::Syntax { location, .. }
            | ScenarioError::UnknownKey { location, .. }
            | ScenarioError::MissingKey { location, .. }
            | ScenarioError::WrongType { location, .. }
            | ScenarioError::Invalid { location, .. } => *location,
            ScenarioError::Io { .. } => None,
        }
    }

    /// The same error for a table read on its own that sits at `prefix` in the file: the key
    /// becomes `prefix.<key>` and the location (of the table's own text) is dropped, to be
    /// found again in the file.
    pub(crate) fn under(self, prefix: &str) -> Self {
        let mut e = self.without_location();
        let key = match &mut e {
            ScenarioError::UnknownKey { key, .. }
            | ScenarioError::MissingKey { key, .. }
            | ScenarioError::WrongType { key, .. }
            | ScenarioError::Invalid { key, .. } => key,
            ScenarioError::Io { .. } | ScenarioError::Syntax { .. } => return e,
        };
        *key = if key.is_empty() { prefix.to_string() } else { format!("{prefix}.{key}") };
        e
    }

    pub(crate) fn without_location(mut self) -> Self {
        match &mut self {
            ScenarioError::Syntax { location, .. }
            | ScenarioError::UnknownKey { location, .. }
            | ScenarioError::MissingKey { location, .. }
            | ScenarioError::WrongType { location, .. }
            | ScenarioError::Invalid { location, .. } => *location = None,
            ScenarioError::Io { .. } => {}
        }
        self
    }

    pub(super) fn set_context(&mut self, new_origin: &str, keys: Option<&KeyIndex>) {
        let key = self.key().to_string();
        match self {
            ScenarioError::UnknownKey { origin, location, .. }
            | ScenarioError::MissingKey { origin, location, .. }
            | ScenarioError::WrongType { origin, location, .. }
            | ScenarioError::Invalid { origin, location, .. } => {
                *origin = new_origin.to_string();
                if location.is_none() {
                    if let Some(keys) = keys {
                        *location = keys.location_of(&key);
                    }
                }
            }
            ScenarioError::Syntax { origin, .. } => *origin = new_origin.to_string(),
            ScenarioError::Io { .. } => {}
        }
    }
}

/// A validation error without file context (filled in by [`LoadedScenario`]).
pub(crate) fn invalid(key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid { origin: String::new(), key: key.into(), message: message.into(), location: None }
}

impl ScenarioError {
    /// The error of the strict TOML reader, in the scenario's terms.
    pub(crate) fn from_toml(e: fjm_toml::Error, origin: &str) -> ScenarioError {
        let origin = origin.to_string();
        let (key, location) = (e.path.clone(), e.location);
        match e.kind {
            ErrorKind::Syntax(s) => {
                let message = match &s.near {
                    Some(n) => format!("{}: `{n}`", s.message),
                    None => s.message.clone(),
                };
                ScenarioError::Syntax { origin, location: s.location, message }
            }
            ErrorKind::UnknownKey { ref expected, ref suggestion, .. } => {
                let expected = (!expected.is_empty()).then(|| e.kind.expected_keys().unwrap_or_default());
                ScenarioError::UnknownKey { origin, key, expected, suggestion: suggestion.clone(), location }
            }
            ErrorKind::MissingKey { .. } => ScenarioError::MissingKey { origin, key, location },
            ErrorKind::WrongType { .. }
            | ErrorKind::InvalidValue { .. }
            | ErrorKind::InvalidLength { .. }
            | ErrorKind::UnknownVariant { .. }
            | ErrorKind::NumberOutOfRange { .. } => ScenarioError::WrongType { origin, key, message: e.kind.to_string(), location },
            _ => ScenarioError::Invalid { origin, key, message: e.kind.to_string(), location },
        }
    }
}
