//! A serde deserializer over the spanned document: every value knows its dotted key path
//! and its span, and the errors serde's derived code raises arrive through the typed
//! constructors of [`serde::de::Error`] (`unknown_field`, `missing_field`, `invalid_type` …),
//! so nothing depends on the wording of a message.
//!
//! Internally tagged enums (`kind = "…"` tables) are read by serde from a buffered copy of
//! the table, so an error inside one arrives at the table, not at the value: [`Error`] then
//! finds the value under the table from what the error carries (the unknown key's name, the
//! unexpected value, the unknown variant).
//!
//! This file holds [`from_str`] and the deserializers; `error.rs` the [`Error`] type.

mod error;

use std::borrow::Cow;
use std::ops::Range;

use serde::de::{self, DeserializeOwned, DeserializeSeed, IntoDeserializer, MapAccess, SeqAccess, Visitor};
use toml::de::DeValue;
use toml::Spanned;

use crate::location::{abbreviate, join, Location};
use error::{float, integer};
pub use error::{Error, ErrorKind, Found};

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
