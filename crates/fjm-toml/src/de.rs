//! A serde deserializer over the spanned document: every value knows its dotted key path
//! and its span, and the errors serde's derived code raises arrive through the typed
//! constructors of [`serde::de::Error`] (`unknown_field`, `missing_field`, `invalid_type` …),
//! so nothing depends on the wording of a message.
//!
//! Internally tagged enums (`kind = "…"` tables) are read by serde from a buffered copy of
//! the table, so an error inside one arrives at the table, not at the value: [`Error`] then
//! finds the value under the table from what the error carries (the unknown key's name, the
//! unexpected value, the unknown variant).

use std::borrow::Cow;
use std::collections::VecDeque;
use std::fmt;
use std::ops::Range;

use serde::de::{self, DeserializeOwned, DeserializeSeed, Expected, IntoDeserializer, MapAccess, SeqAccess, Unexpected, Visitor};
use toml::de::DeValue;
use toml::Spanned;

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

fn did_you_mean(s: &Option<String>) -> String {
    s.as_ref().map(|s| format!(", did you mean `{s}`?")).unwrap_or_default()
}

fn list(v: &[&str]) -> String {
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
    offset: Option<usize>,
    located: bool,
}

impl Error {
    fn new(kind: ErrorKind) -> Self {
        Error { kind, path: String::new(), location: None, offset: None, located: false }
    }

    /// Attaches the path and span of the value being read, unless a deeper value did. An
    /// error from a buffered table (a tagged enum) is looked for under it.
    fn locate(mut self, path: &str, span: &Range<usize>, value: Option<&DeValue<'_>>) -> Self {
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

fn is_container(v: &DeValue<'_>) -> bool {
    matches!(v, DeValue::Table(_) | DeValue::Array(_))
}

/// The shallowest entry under `root` (itself included for values) for which `pred(key, value)`
/// holds: its path and the offset of its key (of its value for array elements).
fn find(root: &DeValue<'_>, path: &str, pred: impl Fn(Option<&str>, &DeValue<'_>) -> bool) -> Option<(String, usize)> {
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
fn toml_words(expected: &dyn Expected) -> String {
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

fn integer(v: &DeValue<'_>) -> Option<i128> {
    match v {
        DeValue::Integer(i) => i128::from_str_radix(&i.as_str().replace('_', ""), i.radix()).ok(),
        _ => None,
    }
}

fn float(v: &DeValue<'_>) -> Option<f64> {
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

/// Deserializes `T` from TOML text.
///
/// # Errors
/// [`Error`], with [`ErrorKind::Syntax`] for text that is not TOML.
#[allow(clippy::result_large_err)] // read once per file; the error carries the key path and location
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, Error> {
    let doc = crate::document::parse(text).map_err(|e| {
        let location = e.location;
        Error { location, ..Error::new(ErrorKind::Syntax(e)) }
    })?;
    let span = doc.span();
    let root = DeValue::Table(doc.into_inner());
    T::deserialize(ValueDe { value: &root, span, path: String::new() }).map_err(|mut e| {
        e.location = e.offset.map(|o| Location::from_offset(text, o));
        e
    })
}

struct ValueDe<'a, 'i> {
    value: &'a DeValue<'i>,
    span: Range<usize>,
    path: String,
}

impl<'de> de::Deserializer<'de> for ValueDe<'_, '_> {
    type Error = Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        let r = match self.value {
            DeValue::String(s) => visitor.visit_str(s),
            DeValue::Integer(i) => match integer(self.value) {
                Some(x) if i64::try_from(x).is_ok() => visitor.visit_i64(x as i64),
                Some(x) if u64::try_from(x).is_ok() => visitor.visit_u64(x as u64),
                _ => Err(Error::new(ErrorKind::NumberOutOfRange { text: abbreviate(&i.to_string()) })),
            },
            DeValue::Float(f) => match float(self.value) {
                Some(x) => visitor.visit_f64(x),
                None => Err(Error::new(ErrorKind::NumberOutOfRange { text: abbreviate(f.as_str()) })),
            },
            DeValue::Boolean(b) => visitor.visit_bool(*b),
            DeValue::Datetime(d) => visitor.visit_string(d.to_string()),
            DeValue::Array(a) => visitor.visit_seq(SeqDe { items: a.iter().collect(), pos: 0, path: &self.path }),
            DeValue::Table(t) => {
                let mut entries: Vec<_> = t.iter().collect();
                entries.sort_by_key(|(k, _)| k.span().start);
                visitor.visit_map(MapDe { entries, pos: 0, path: &self.path })
            }
        };
        r.map_err(|e| e.locate(&self.path, &self.span, Some(self.value)))
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        let (path, span) = (self.path.clone(), self.span.clone());
        visitor.visit_some(self).map_err(|e| e.locate(&path, &span, None))
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(self, _name: &'static str, visitor: V) -> Result<V::Value, Error> {
        let (path, span) = (self.path.clone(), self.span.clone());
        visitor.visit_newtype_struct(self).map_err(|e| e.locate(&path, &span, None))
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Error> {
        match self.value {
            DeValue::String(s) => {
                let s: &str = s;
                visitor.visit_enum(s.into_deserializer()).map_err(|e: Error| e.locate(&self.path, &self.span, None))
            }
            _ => self.deserialize_any(visitor),
        }
    }

    serde::forward_to_deserialize_any! {
        bool u8 u16 u32 u64 u128 i8 i16 i32 i64 i128 f32 f64 char str string seq
        bytes byte_buf map unit struct ignored_any unit_struct tuple_struct tuple identifier
    }
}

struct KeyDe<'a> {
    key: &'a str,
    path: String,
    span: Range<usize>,
}

impl<'de> de::Deserializer<'de> for KeyDe<'_> {
    type Error = Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        // An unknown key is reported at the key itself: the path already ends in it.
        visitor.visit_str(self.key).map_err(|mut e: Error| {
            if !e.located {
                e.located = true;
                e.path = self.path.clone();
                e.offset = Some(self.span.start);
            }
            e
        })
    }

    serde::forward_to_deserialize_any! {
        bool u8 u16 u32 u64 u128 i8 i16 i32 i64 i128 f32 f64 char str string seq option newtype_struct enum
        bytes byte_buf map unit struct ignored_any unit_struct tuple_struct tuple identifier
    }
}

struct SeqDe<'a, 'i> {
    items: Vec<&'a Spanned<DeValue<'i>>>,
    pos: usize,
    path: &'a str,
}

impl<'de> SeqAccess<'de> for SeqDe<'_, '_> {
    type Error = Error;

    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<Option<T::Value>, Error> {
        let Some(item) = self.items.get(self.pos) else { return Ok(None) };
        let path = format!("{}[{}]", self.path, self.pos);
        self.pos += 1;
        let located = path.clone();
        seed.deserialize(ValueDe { value: item.get_ref(), span: item.span(), path })
            .map(Some)
            .map_err(|e| e.locate(&located, &item.span(), Some(item.get_ref())))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.items.len() - self.pos)
    }
}

type Entry<'a, 'i> = (&'a Spanned<Cow<'i, str>>, &'a Spanned<DeValue<'i>>);

struct MapDe<'a, 'i> {
    entries: Vec<Entry<'a, 'i>>,
    pos: usize,
    path: &'a str,
}

impl<'de> MapAccess<'de> for MapDe<'_, '_> {
    type Error = Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, Error> {
        let Some((k, _)) = self.entries.get(self.pos) else { return Ok(None) };
        seed.deserialize(KeyDe { key: k.get_ref(), path: join(self.path, k.get_ref()), span: k.span() }).map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, Error> {
        let (k, v) = self.entries[self.pos];
        self.pos += 1;
        // A seed may read the value and fail afterwards (a preset merged with the table):
        // such an error is located here, under this value.
        let path = join(self.path, k.get_ref());
        seed.deserialize(ValueDe { value: v.get_ref(), span: v.span(), path: path.clone() })
            .map_err(|e| e.locate(&path, &v.span(), Some(v.get_ref())))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.entries.len() - self.pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Timing {
        duration: f64,
        #[serde(default)]
        plant_step: Option<f64>,
        #[serde(default)]
        decimate: Option<usize>,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
    enum Signal {
        Sine { amplitude: f64, omega: f64 },
        Constant { value: f64 },
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(rename_all = "snake_case")]
    enum Motor {
        Consistent,
        Reference,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Doc {
        name: String,
        timing: Timing,
        #[serde(default)]
        signals: Vec<Signal>,
        #[serde(default)]
        motor: Option<Motor>,
    }

    const OK: &str = "name = 'a'\n[timing]\nduration = 1\nplant_step = 1e-3\n";

    fn err(text: &str) -> Error {
        from_str::<Doc>(text).unwrap_err()
    }

    fn top(keys: &str) -> String {
        format!("name = 'a'\n{keys}\n[timing]\nduration = 1\n")
    }

    #[test]
    fn valid_text_deserializes() {
        let d: Doc = from_str(&top("signals = [{ kind = 'sine', amplitude = 1, omega = 2.0 }]")).unwrap();
        assert_eq!(d.timing.duration, 1.0);
        assert_eq!(d.signals, vec![Signal::Sine { amplitude: 1.0, omega: 2.0 }]);
    }

    #[test]
    fn an_unknown_key_is_typed_and_located() {
        let e = err(&format!("{OK}duraton = 2.0\n"));
        assert_eq!(e.path, "timing.duraton");
        assert_eq!(e.location, Some(Location { line: 5, column: 1 }));
        assert!(matches!(&e.kind, ErrorKind::UnknownKey { suggestion: Some(s), .. } if s == "duration"), "{e}");
    }

    #[test]
    fn a_wrong_type_is_typed_and_located() {
        let e = err("name = 'a'\n[timing]\nduration = 'long'\n");
        assert_eq!(e.path, "timing.duration");
        assert_eq!(e.location.unwrap().line, 3);
        assert!(matches!(&e.kind, ErrorKind::WrongType { expected, found: Found::String(_) } if expected == "a number"), "{e}");
    }

    #[test]
    fn a_missing_key_names_its_table() {
        let e = err("name = 'a'\n[timing]\nplant_step = 1.0\n");
        assert_eq!(e.path, "timing.duration");
        assert_eq!(e.location.unwrap().line, 2);
        let e = err("name = 'a'\n");
        assert_eq!(e.path, "timing");
        assert!(matches!(e.kind, ErrorKind::MissingKey { .. }));
    }

    #[test]
    fn errors_inside_tagged_tables_find_their_value() {
        let e = err(&top("signals = [{ kind = 'sine', amplitude = 1, omegaa = 2.0 }]"));
        assert_eq!(e.path, "signals[0].omegaa", "{e}");
        assert_eq!(e.location.unwrap().line, 2);
        let e = err(&top("signals = [\n  { kind = 'constant', value = 1 },\n  { kind = 'sine', amplitude = 'x', omega = 1 }]"));
        assert_eq!(e.path, "signals[1].amplitude", "{e}");
        assert_eq!(e.location.unwrap().line, 4);
        let e = err(&top("signals = [{ kind = 'sinee', amplitude = 1, omega = 1 }]"));
        assert!(matches!(&e.kind, ErrorKind::UnknownVariant { suggestion: Some(s), .. } if s == "sine"), "{e}");
        assert_eq!(e.path, "signals[0].kind", "{e}");
    }

    #[test]
    fn unit_variants_and_counts() {
        let e = err(&top("motor = 'consistant'"));
        assert_eq!(e.path, "motor");
        assert!(matches!(e.kind, ErrorKind::UnknownVariant { .. }), "{e}");
        let e = err("name = 'a'\n[timing]\nduration = 1\ndecimate = -1\n");
        assert_eq!(e.path, "timing.decimate");
        assert!(matches!(e.kind, ErrorKind::InvalidValue { .. }), "{e}");
    }

    #[test]
    fn huge_numbers_are_out_of_range_and_abbreviated() {
        let e = err(&format!("name = 'a'\n[timing]\nduration = {}\n", "9".repeat(4000)));
        assert_eq!(e.path, "timing.duration");
        assert!(matches!(e.kind, ErrorKind::NumberOutOfRange { .. }));
        assert!(e.to_string().len() < 200, "{e}");
        let e = err("name = 'a'\n[timing]\nduration = 1e400\n");
        assert!(matches!(e.kind, ErrorKind::NumberOutOfRange { .. }), "{e}");
        let d: Doc = from_str("name = 'a'\n[timing]\nduration = nan\nplant_step = -inf\n").unwrap();
        assert!(d.timing.duration.is_nan() && d.timing.plant_step == Some(f64::NEG_INFINITY));
    }

    #[test]
    fn syntax_errors_are_typed() {
        let e = err("name = 'a'\n[timing]\nduration = 1\n[timing]\n");
        assert!(matches!(e.kind, ErrorKind::Syntax(_)), "{e}");
        assert_eq!(e.location.unwrap().line, 4);
        assert!(e.to_string().contains("duplicate key: `timing`"), "{e}");
    }
}
