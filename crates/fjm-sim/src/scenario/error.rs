//! [`ScenarioError`]: what is wrong, at which dotted key, and where in the file.

use std::path::PathBuf;

use fjm_plant::Location;

use super::spans::SpanIndex;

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
    #[error("{origin}{}: unknown key `{key}`{}", at(.location), expected_list(.expected))]
    UnknownKey {
        /// The file.
        origin: String,
        /// Dotted key.
        key: String,
        /// The keys allowed there, as serde lists them.
        expected: Option<String>,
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

    pub(super) fn without_location(mut self) -> Self {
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

    pub(super) fn set_context(&mut self, new_origin: &str, spans: Option<(&SpanIndex, &str)>) {
        let key = self.key().to_string();
        match self {
            ScenarioError::UnknownKey { origin, location, .. }
            | ScenarioError::MissingKey { origin, location, .. }
            | ScenarioError::WrongType { origin, location, .. }
            | ScenarioError::Invalid { origin, location, .. } => {
                *origin = new_origin.to_string();
                if location.is_none() {
                    if let Some((idx, text)) = spans {
                        *location = idx.nearest(&key).map(|o| SpanIndex::location(text, o));
                    }
                }
            }
            ScenarioError::Syntax { origin, .. } => *origin = new_origin.to_string(),
            ScenarioError::Io { .. } => {}
        }
    }
}

/// A validation error without file context (filled in by [`LoadedScenario`]).
pub(super) fn invalid(key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid { origin: String::new(), key: key.into(), message: message.into(), location: None }
}

/// Turns a serde error from the TOML deserializer into a [`ScenarioError`] naming the key.
pub(super) fn from_toml_error(e: &toml::de::Error, origin: &str, text: Option<&str>) -> ScenarioError {
    let message = e.message().to_string();
    let (key, location) = match text {
        Some(text) => {
            let idx = SpanIndex::new(text);
            let found = idx.locate(&message, e.span());
            (found.path, found.offset.map(|o| SpanIndex::location(text, o)))
        }
        None => (String::new(), None),
    };
    let origin = origin.to_string();
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let expected = rest
            .split_once(", expected ")
            .map(|(_, e)| e.to_string())
            .or_else(|| rest.contains("there are no fields").then(|| "no keys here".to_string()));
        return ScenarioError::UnknownKey { origin, key, expected, location };
    }
    if message.starts_with("missing field `") {
        return ScenarioError::MissingKey { origin, key, location };
    }
    if let Some(rest) = message.strip_prefix("invalid type: ") {
        let msg = match rest.split_once(", expected ") {
            Some((found, exp)) => format!("wrong type: expected {exp}, got {found}"),
            None => format!("wrong type: {rest}"),
        };
        return ScenarioError::WrongType { origin, key, message: msg, location };
    }
    if message.starts_with("unknown variant")
        || message.starts_with("invalid value")
        || message.starts_with("data did not match")
        || message.starts_with("invalid length")
    {
        let msg =
            if message.starts_with("data did not match any variant of untagged enum PerJoint") || message.contains("untagged enum Scale") {
                "wrong type: expected a number or an array of numbers (one per joint)".to_string()
            } else {
                message.clone()
            };
        return ScenarioError::WrongType { origin, key, message: msg, location };
    }
    ScenarioError::Invalid { origin, key, message, location }
}
