//! Where a key sits in a TOML document: an index of every key path with its key and value
//! spans, used to turn serde's errors (a message and a byte span) into "which key, which line".
//!
//! serde's messages for internally tagged enums (`[controller]`, disturbance terms) carry the
//! span of the whole enclosing table, not of the bad value; [`SpanIndex::locate`] then
//! searches that table for the key the message names (`unknown field `x``) or for the value
//! it quotes (`invalid type: string "abc"`).

use std::ops::Range;

use fjm_plant::Location;
use toml::de::{DeTable, DeValue};

/// What kind of TOML value an entry holds, with the scalar's text for matching messages.
#[derive(Clone, Debug, PartialEq)]
enum Kind {
    String(String),
    Integer(String),
    Float(String),
    Boolean(bool),
    Datetime,
    Array,
    Table,
}

#[derive(Clone, Debug)]
struct Entry {
    /// Dotted path, `controller.adaptation.k1`, `disturbances.link_uncertainty[0].c`.
    path: String,
    /// Depth (number of segments).
    depth: usize,
    key_span: Option<Range<usize>>,
    value_span: Range<usize>,
    kind: Kind,
}

/// Every key path of a document with its spans.
#[derive(Clone, Debug, Default)]
pub(crate) struct SpanIndex {
    entries: Vec<Entry>,
}

/// A key found for an error: its dotted path and the byte offset to report.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Found {
    pub path: String,
    pub offset: Option<usize>,
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

fn contains(outer: &Range<usize>, inner: &Range<usize>) -> bool {
    outer.start <= inner.start && inner.end <= outer.end && outer.start < outer.end
}

impl SpanIndex {
    /// The index of `text`; empty if it does not parse.
    pub fn new(text: &str) -> Self {
        let mut idx = SpanIndex::default();
        if let Ok(doc) = DeTable::parse(text) {
            idx.walk_table(doc.get_ref(), "", 0);
        }
        idx
    }

    fn walk_table(&mut self, t: &DeTable<'_>, prefix: &str, depth: usize) {
        for (k, v) in t.iter() {
            let path = join(prefix, k.get_ref());
            self.push(path, depth + 1, Some(k.span()), v.span(), v.get_ref());
        }
    }

    fn push(&mut self, path: String, depth: usize, key_span: Option<Range<usize>>, value_span: Range<usize>, v: &DeValue<'_>) {
        let kind = match v {
            DeValue::String(s) => Kind::String(s.to_string()),
            DeValue::Integer(i) => Kind::Integer(i.as_str().to_string()),
            DeValue::Float(f) => Kind::Float(f.as_str().to_string()),
            DeValue::Boolean(b) => Kind::Boolean(*b),
            DeValue::Datetime(_) => Kind::Datetime,
            DeValue::Array(_) => Kind::Array,
            DeValue::Table(_) => Kind::Table,
        };
        self.entries.push(Entry { path: path.clone(), depth, key_span, value_span, kind });
        match v {
            DeValue::Table(t) => self.walk_table(t, &path, depth),
            DeValue::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    self.push(format!("{path}[{i}]"), depth + 1, None, e.span(), e.get_ref());
                }
            }
            _ => {}
        }
    }

    /// The byte offset of a key path (its key, or its value for array elements).
    pub fn offset_of(&self, path: &str) -> Option<usize> {
        self.entries.iter().find(|e| e.path == path).map(|e| e.key_span.clone().unwrap_or(e.value_span.clone()).start)
    }

    /// The longest prefix of `path` that is in the document, and its offset.
    pub fn nearest(&self, path: &str) -> Option<usize> {
        let mut p = path.to_string();
        loop {
            if let Some(o) = self.offset_of(&p) {
                return Some(o);
            }
            let cut = p.rfind(['.', '['])?;
            p.truncate(cut);
        }
    }

    /// Entries under `path` (itself excluded), shallowest first.
    fn descendants<'a>(&'a self, path: &'a str) -> impl Iterator<Item = &'a Entry> + 'a {
        let mut v: Vec<&Entry> = self
            .entries
            .iter()
            .filter(move |e| {
                path.is_empty()
                    || (e.path.len() > path.len() && e.path.starts_with(path) && matches!(e.path.as_bytes()[path.len()], b'.' | b'['))
            })
            .collect();
        v.sort_by_key(|e| e.depth);
        v.into_iter()
    }

    /// The key a serde error is about, from its message and span.
    pub fn locate(&self, message: &str, span: Option<Range<usize>>) -> Found {
        // The deepest entry whose key or value span is the error span, else the deepest whose
        // value span contains it; the root otherwise.
        let anchor: Option<&Entry> = span.as_ref().and_then(|sp| {
            let exact = self.entries.iter().filter(|e| e.value_span == *sp || e.key_span.as_ref() == Some(sp)).max_by_key(|e| e.depth);
            exact.or_else(|| self.entries.iter().filter(|e| contains(&e.value_span, sp)).max_by_key(|e| e.depth))
        });
        let (base, base_offset, key_hit) = match anchor {
            Some(e) => {
                let key_hit = span.as_ref().is_some_and(|sp| e.key_span.as_ref() == Some(sp));
                (e.path.clone(), Some(span.as_ref().map_or(e.value_span.start, |s| s.start)), key_hit)
            }
            None => (String::new(), span.as_ref().map(|s| s.start), false),
        };
        if let Some(field) = quoted(message, "unknown field `") {
            if key_hit && base.rsplit(['.']).next() == Some(field.as_str()) {
                return Found { path: base, offset: base_offset };
            }
            if let Some(e) = self.descendants(&base).find(|e| e.path.rsplit('.').next() == Some(field.as_str()) && e.key_span.is_some()) {
                return Found { path: e.path.clone(), offset: e.key_span.as_ref().map(|s| s.start) };
            }
            return Found { path: join(&base, &field), offset: base_offset };
        }
        if let Some(field) = quoted(message, "missing field `") {
            return Found { path: join(&base, &field), offset: base_offset };
        }
        if let Some(variant) = quoted(message, "unknown variant `") {
            let hit = self
                .entries
                .iter()
                .find(|e| Some(&e.value_span) == span.as_ref() && e.kind == Kind::String(variant.clone()))
                .or_else(|| self.descendants(&base).find(|e| e.kind == Kind::String(variant.clone())));
            if let Some(e) = hit {
                return Found { path: e.path.clone(), offset: Some(e.value_span.start) };
            }
            return Found { path: base, offset: base_offset };
        }
        if let Some(rest) = message.strip_prefix("invalid type: ").or_else(|| message.strip_prefix("invalid value: ")) {
            let found = rest.split(", expected").next().unwrap_or("");
            let is_scalar = anchor.is_some_and(|e| !matches!(e.kind, Kind::Table | Kind::Array));
            if !is_scalar {
                if let Some(e) = self.descendants(&base).find(|e| matches_description(&e.kind, found)) {
                    return Found { path: e.path.clone(), offset: Some(e.value_span.start) };
                }
            }
        }
        Found { path: base, offset: base_offset }
    }

    /// Line and column of a byte offset in `text`.
    pub fn location(text: &str, offset: usize) -> Location {
        Location::from_offset(text, offset)
    }
}

/// The text between `prefix` and the next backtick.
fn quoted(message: &str, prefix: &str) -> Option<String> {
    let start = message.find(prefix)? + prefix.len();
    let end = message[start..].find('`')? + start;
    Some(message[start..end].to_string())
}

/// Does a value match serde's description of an unexpected value (`string "abc"`,
/// `integer `5``, `floating point `1.5``, `boolean `true``, `sequence`, `map`)?
fn matches_description(kind: &Kind, desc: &str) -> bool {
    let inner = |p: &str| desc.strip_prefix(p).map(|s| s.trim_matches(|c| c == '`' || c == '"').to_string());
    match kind {
        Kind::String(s) => inner("string ").is_some_and(|v| v == *s),
        Kind::Integer(i) => inner("integer ").is_some_and(|v| v.parse::<i64>().ok() == i.replace('_', "").parse::<i64>().ok()),
        Kind::Float(f) => inner("floating point ").is_some_and(|v| v.parse::<f64>().ok() == f.replace('_', "").parse::<f64>().ok()),
        Kind::Boolean(b) => inner("boolean ").is_some_and(|v| v == b.to_string()),
        Kind::Array => desc.starts_with("sequence"),
        Kind::Table => desc.starts_with("map"),
        Kind::Datetime => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "name = 'a'\n[timing]\nduration = 1.0\n[controller]\nkind = 'pd'\nkp = 'abc'\n[disturbances]\nlink_uncertainty = [{ kind = 'sum', terms = [{ kind = 'constant', value = 1 }] }]\n";

    #[test]
    fn offsets_of_nested_keys() {
        let idx = SpanIndex::new(DOC);
        let o = idx.offset_of("controller.kp").unwrap();
        assert_eq!(SpanIndex::location(DOC, o).line, 6);
        assert!(idx.offset_of("disturbances.link_uncertainty[0].terms[0].value").is_some());
        assert_eq!(idx.nearest("timing.plant_step"), idx.offset_of("timing"));
    }

    #[test]
    fn a_wrong_type_inside_a_tagged_table_names_the_key() {
        let idx = SpanIndex::new(DOC);
        let header = DOC.find("[controller]").unwrap();
        let f = idx.locate("invalid type: string \"abc\", expected f64", Some(header..header + 12));
        assert_eq!(f.path, "controller.kp");
        assert_eq!(SpanIndex::location(DOC, f.offset.unwrap()).line, 6);
    }

    #[test]
    fn an_unknown_field_inside_a_tagged_table_names_the_key() {
        let doc = "[controller]\nkind = 'pd'\nkpp = 1\n";
        let idx = SpanIndex::new(doc);
        let f = idx.locate("unknown field `kpp`, expected `kp`", Some(0..12));
        assert_eq!(f.path, "controller.kpp");
        assert_eq!(SpanIndex::location(doc, f.offset.unwrap()).line, 3);
    }
}
