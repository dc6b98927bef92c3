//! [`Error`]: what is wrong with a value (typed [`ErrorKind`]: unknown key with did-you-mean,
//! missing key, wrong type, number out of range, syntax), at which dotted key and where; and
//! how an error raised at a buffered table finds the value under it.

use std::collections::VecDeque;
use std::fmt;
use std::ops::Range;

use serde::de::{self, Expected, Unexpected};
use toml::de::DeValue;

use crate::document::SyntaxError;
use crate::location::{abbreviate, closest, join, Location};

/// A value found where another was expected.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Found {
    /// A string.
    String(String),
    /// An integer.
    Integer(i128),
    /// A float.
    Float(f64),
    /// A boolean.
    Boolean(bool),
    /// An array.
    Array,
    /// A table.
    Table,
    /// Something else (serde's description).
    Other(String),
}

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Found::String(s) => write!(f, "string \"{}\"", abbreviate(s)),
            Found::Integer(i) => write!(f, "integer {}", abbreviate(&i.to_string())),
            Found::Float(x) => write!(f, "float {x}"),
            Found::Boolean(b) => write!(f, "boolean {b}"),
            Found::Array => f.write_str("an array"),
            Found::Table => f.write_str("a table"),
            Found::Other(s) => f.write_str(s),
        }
    }
}

impl Found {
    fn from_unexpected(u: Unexpected<'_>) -> Self {
        match u {
            Unexpected::Bool(b) => Found::Boolean(b),
            Unexpected::Unsigned(i) => Found::Integer(i.into()),
            Unexpected::Signed(i) => Found::Integer(i.into()),
            Unexpected::Float(x) => Found::Float(x),
            Unexpected::Str(s) => Found::String(s.to_string()),
            Unexpected::Char(c) => Found::String(c.to_string()),
            Unexpected::Seq => Found::Array,
            Unexpected::Map => Found::Table,
            other => Found::Other(other.to_string()),
        }
    }

    /// Does this describe the value `v`?
    fn matches(&self, v: &DeValue<'_>) -> bool {
        match (self, v) {
            (Found::String(s), DeValue::String(t)) => s == t.as_ref(),
            (Found::Integer(i), DeValue::Integer(_)) => integer(v) == Some(*i),
            (Found::Float(x), DeValue::Float(_)) => float(v).is_some_and(|y| y == *x || (x.is_nan() && y.is_nan())),
            (Found::Float(x), DeValue::Integer(_)) => integer(v).is_some_and(|i| i as f64 == *x),
            (Found::Boolean(b), DeValue::Boolean(c)) => b == c,
            (Found::Array, DeValue::Array(_)) => true,
            (Found::Table, DeValue::Table(_)) => true,
            _ => false,
        }
    }
}

/// What is wrong with a value.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Not valid TOML.
    Syntax(SyntaxError),
    /// A key the format does not know here.
    UnknownKey {
        /// The key found.
        key: String,
        /// The keys allowed in that table.
        expected: Vec<&'static str>,
        /// The allowed key closest to it, if close.
        suggestion: Option<String>,
    },
    /// A required key is absent.
    MissingKey {
        /// The key.
        key: String,
    },
    /// A key given twice.
    DuplicateKey {
        /// The key.
        key: String,
    },
    /// A value of the wrong type.
    WrongType {
        /// What the format wants there.
        expected: String,
        /// What the file has.
        found: Found,
    },
    /// A value of the right type that is not allowed (a negative count).
    InvalidValue {
        /// What the format wants there.
        expected: String,
        /// What the file has.
        found: Found,
    },
    /// An array of the wrong length.
    InvalidLength {
        /// What the format wants there.
        expected: String,
        /// The length found.
        len: usize,
    },
    /// A string naming a variant that does not exist (`kind = "rafsmcc"`).
    UnknownVariant {
        /// The name found.
        variant: String,
        /// The names allowed.
        expected: Vec<&'static str>,
        /// The allowed name closest to it, if close.
        suggestion: Option<String>,
    },
    /// A number that no 64-bit integer or float holds (`1e400`, a 4,000-digit integer).
    NumberOutOfRange {
        /// The number as written (abbreviated).
        text: String,
    },
    /// Anything else a type's own deserializer says.
    Custom(String),
}

pub(super) fn did_you_mean(s: &Option<String>) -> String {
    s.as_ref().map(|s| format!(", did you mean `{s}`?")).unwrap_or_default()
}

pub(super) fn list(v: &[&str]) -> String {
    if v.is_empty() {
        return "none".to_string();
    }
    v.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ")
}

impl ErrorKind {
    /// The keys allowed where an unknown key was found, as a list (`a`, `b`), if this is one.
    pub fn expected_keys(&self) -> Option<String> {
        match self {
            ErrorKind::UnknownKey { expected, .. } => Some(list(expected)),
            _ => None,
        }
    }
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ErrorKind::Syntax(e) => write!(f, "{e}"),
            ErrorKind::UnknownKey { key, expected, suggestion } => {
                write!(f, "unknown key `{key}`{} (expected {})", did_you_mean(suggestion), list(expected))
            }
            ErrorKind::MissingKey { key } => write!(f, "missing key `{key}`"),
            ErrorKind::DuplicateKey { key } => write!(f, "duplicate key `{key}`"),
            ErrorKind::WrongType { expected, found } => write!(f, "wrong type: expected {expected}, got {found}"),
            ErrorKind::InvalidValue { expected, found } => write!(f, "invalid value: expected {expected}, got {found}"),
            ErrorKind::InvalidLength { expected, len } => write!(f, "expected {expected}, got {len} values"),
            ErrorKind::UnknownVariant { variant, expected, suggestion } => {
                write!(f, "unknown value \"{}\"{}; expected one of {}", abbreviate(variant), did_you_mean(suggestion), list(expected))
            }
            ErrorKind::NumberOutOfRange { text } => write!(f, "number out of range: {text}"),
            ErrorKind::Custom(m) => f.write_str(m),
        }
    }
}

/// A TOML document that does not deserialize: what, at which dotted key, where.
#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    /// What is wrong.
    pub kind: ErrorKind,
    /// Dotted key path (`timing.duration`, `disturbances.link_uncertainty[0].omega`); empty
    /// for the whole document.
    pub path: String,
    /// Line and column of the key (or value), when known.
    pub location: Option<Location>,
    pub(super) offset: Option<usize>,
    pub(super) located: bool,
}

impl Error {
    pub(super) fn new(kind: ErrorKind) -> Self {
        Error { kind, path: String::new(), location: None, offset: None, located: false }
    }

    /// Attaches the path and span of the value being read, unless a deeper value did. An
    /// error from a buffered table (a tagged enum) is looked for under it.
    pub(super) fn locate(mut self, path: &str, span: &Range<usize>, value: Option<&DeValue<'_>>) -> Self {
        if self.located {
            return self;
        }
        self.located = true;
        let here = |e: &mut Error, p: String| {
            e.path = p;
            e.offset = Some(span.start);
        };
        let found = match (&self.kind, value) {
            (ErrorKind::UnknownKey { key, .. }, Some(v)) => find(v, path, |k, _| k == Some(key.as_str())),
            (ErrorKind::WrongType { found, .. } | ErrorKind::InvalidValue { found, .. }, Some(v)) if is_container(v) => {
                find(v, path, |_, x| found.matches(x))
            }
            (ErrorKind::UnknownVariant { variant, .. }, Some(v)) => find(v, path, |_, x| matches!(x, DeValue::String(s) if s == variant)),
            _ => None,
        };
        match (found, &self.kind) {
            (Some((p, o)), _) => {
                self.path = p;
                self.offset = Some(o);
            }
            (None, ErrorKind::UnknownKey { key, .. } | ErrorKind::MissingKey { key } | ErrorKind::DuplicateKey { key }) => {
                let p = join(path, key);
                here(&mut self, p);
                if path.is_empty() {
                    self.offset = None;
                }
            }
            (None, _) => here(&mut self, path.to_string()),
        }
        self
    }
}

pub(super) fn is_container(v: &DeValue<'_>) -> bool {
    matches!(v, DeValue::Table(_) | DeValue::Array(_))
}

/// The shallowest entry under `root` (itself included for values) for which `pred(key, value)`
/// holds: its path and the offset of its key (of its value for array elements).
pub(super) fn find(root: &DeValue<'_>, path: &str, pred: impl Fn(Option<&str>, &DeValue<'_>) -> bool) -> Option<(String, usize)> {
    let mut queue: VecDeque<(String, &DeValue<'_>)> = VecDeque::from([(path.to_string(), root)]);
    while let Some((p, v)) = queue.pop_front() {
        match v {
            DeValue::Table(t) => {
                let mut items: Vec<_> = t.iter().collect();
                items.sort_by_key(|(k, _)| k.span().start);
                for (k, x) in items {
                    let kp = join(&p, k.get_ref());
                    if pred(Some(k.get_ref()), x.get_ref()) {
                        return Some((kp, k.span().start));
                    }
                    queue.push_back((kp, x.get_ref()));
                }
            }
            DeValue::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    let ip = format!("{p}[{i}]");
                    if pred(None, x.get_ref()) {
                        return Some((ip, x.span().start));
                    }
                    queue.push_back((ip, x.get_ref()));
                }
            }
            _ => {}
        }
    }
    None
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(l) = self.location {
            write!(f, "{l}: ")?;
        }
        if !self.path.is_empty() && !matches!(self.kind, ErrorKind::UnknownKey { .. } | ErrorKind::MissingKey { .. }) {
            write!(f, "`{}`: ", self.path)?;
        }
        write!(f, "{}", self.kind)
    }
}

impl std::error::Error for Error {}

/// serde's names of what a visitor expects, in the words of a TOML file.
pub(super) fn toml_words(expected: &dyn Expected) -> String {
    let e = expected.to_string();
    match e.as_str() {
        "f64" | "f32" => "a number".into(),
        "usize" | "u64" | "u32" | "u16" | "u8" => "a non-negative integer".into(),
        "isize" | "i64" | "i32" | "i16" | "i8" => "an integer".into(),
        "a sequence" => "an array".into(),
        "a map" => "a table".into(),
        s if s.starts_with("struct ") || s.starts_with("struct variant ") => "a table".into(),
        s if s.starts_with("internally tagged enum") => "a table with a `kind`".into(),
        s if s.starts_with("enum ") => "a string".into(),
        _ => e,
    }
}

impl de::Error for Error {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Error::new(ErrorKind::Custom(msg.to_string()))
    }
    fn invalid_type(unexp: Unexpected<'_>, exp: &dyn Expected) -> Self {
        Error::new(ErrorKind::WrongType { expected: toml_words(exp), found: Found::from_unexpected(unexp) })
    }
    fn invalid_value(unexp: Unexpected<'_>, exp: &dyn Expected) -> Self {
        Error::new(ErrorKind::InvalidValue { expected: toml_words(exp), found: Found::from_unexpected(unexp) })
    }
    fn invalid_length(len: usize, exp: &dyn Expected) -> Self {
        Error::new(ErrorKind::InvalidLength { expected: exp.to_string(), len })
    }
    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        let suggestion = closest(variant, expected.iter().copied());
        Error::new(ErrorKind::UnknownVariant { variant: variant.to_string(), expected: expected.to_vec(), suggestion })
    }
    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        let suggestion = closest(field, expected.iter().copied());
        Error::new(ErrorKind::UnknownKey { key: field.to_string(), expected: expected.to_vec(), suggestion })
    }
    fn missing_field(field: &'static str) -> Self {
        Error::new(ErrorKind::MissingKey { key: field.to_string() })
    }
    fn duplicate_field(field: &'static str) -> Self {
        Error::new(ErrorKind::DuplicateKey { key: field.to_string() })
    }
}

pub(super) fn integer(v: &DeValue<'_>) -> Option<i128> {
    match v {
        DeValue::Integer(i) => i128::from_str_radix(&i.as_str().replace('_', ""), i.radix()).ok(),
        _ => None,
    }
}

pub(super) fn float(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Float(f) => {
            let text = f.as_str().replace('_', "");
            let x: f64 = text.parse().ok()?;
            // `1e400` parses as infinity: out of range, unlike a written `inf`.
            (x.is_finite() || text.contains("inf") || text.contains("nan")).then_some(x)
        }
        _ => None,
    }
}
