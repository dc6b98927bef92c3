//! Parsing a document, and where its keys are.

use toml::de::{DeTable, DeValue};
use toml::Spanned;

use crate::location::{abbreviate, Location};

/// Not valid TOML: what the parser said, where, and the text there (which names the key of a
/// duplicate key or table).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("TOML syntax error{}: {message}{}", at(.location), near_text(.near))]
pub struct SyntaxError {
    /// Where, when the parser says.
    pub location: Option<Location>,
    /// The parser's description (`duplicate key`, `unclosed array, expected ']'` …).
    pub message: String,
    /// The text at the error's span, abbreviated (`timing` for a duplicate `[timing]`).
    pub near: Option<String>,
}

fn at(loc: &Option<Location>) -> String {
    loc.map(|l| format!(" at {l}")).unwrap_or_default()
}

fn near_text(n: &Option<String>) -> String {
    n.as_ref().map(|n| format!(": `{n}`")).unwrap_or_default()
}

/// Parses `text` as a TOML document.
///
/// # Errors
/// [`SyntaxError`].
pub fn parse(text: &str) -> Result<Spanned<DeTable<'_>>, SyntaxError> {
    DeTable::parse(text).map_err(|e| {
        let span = e.span();
        let near = span.as_ref().and_then(|s| text.get(s.clone())).map(str::trim).filter(|s| !s.is_empty()).map(abbreviate);
        SyntaxError { location: span.map(|s| Location::from_offset(text, s.start)), message: e.message().trim().to_string(), near }
    })
}

/// Every dotted key path of a document (`timing.duration`, `disturbances.link_uncertainty[0].c`)
/// with the byte offset of its key (of its value for array elements).
#[derive(Clone, Debug, Default)]
pub struct KeyIndex {
    entries: Vec<(String, usize)>,
    numbers: Vec<(String, f64, usize)>,
    text: String,
}

impl KeyIndex {
    /// The index of `text`; empty if it does not parse.
    pub fn new(text: &str) -> Self {
        let mut idx = KeyIndex { entries: Vec::new(), numbers: Vec::new(), text: text.to_string() };
        if let Ok(doc) = DeTable::parse(text) {
            idx.walk_table(doc.get_ref(), "");
        }
        idx
    }

    fn walk_table(&mut self, t: &DeTable<'_>, prefix: &str) {
        for (k, v) in t.iter() {
            let path = crate::location::join(prefix, k.get_ref());
            self.entries.push((path.clone(), k.span().start));
            self.walk_value(v, &path);
        }
    }

    fn walk_value(&mut self, v: &Spanned<DeValue<'_>>, path: &str) {
        match v.get_ref() {
            DeValue::Table(t) => self.walk_table(t, path),
            DeValue::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    self.entries.push((p.clone(), e.span().start));
                    self.walk_value(e, &p);
                }
            }
            DeValue::Float(f) => {
                // `1e400` reads as infinity here; the deserializer refuses it as out of range.
                let x = f.as_str().replace('_', "").parse().unwrap_or(f64::NAN);
                self.numbers.push((path.to_string(), x, v.span().start));
            }
            DeValue::Integer(i) => {
                let x = i128::from_str_radix(&i.as_str().replace('_', ""), i.radix()).map_or(f64::INFINITY, |i| i as f64);
                self.numbers.push((path.to_string(), x, v.span().start));
            }
            _ => {}
        }
    }

    /// The byte offset of a key path.
    pub fn offset_of(&self, path: &str) -> Option<usize> {
        self.entries.iter().find(|(p, _)| p == path).map(|(_, o)| *o)
    }

    /// The offset of the longest prefix of `path` that is in the document.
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

    /// Every number of the document (floats and integers, as `f64`), with its dotted path
    /// and location, in document order.
    pub fn numbers(&self) -> impl Iterator<Item = (&str, f64, Location)> + '_ {
        self.numbers.iter().map(|(p, x, o)| (p.as_str(), *x, Location::from_offset(&self.text, *o)))
    }

    /// The line and column of the longest prefix of `path` that is in the document.
    pub fn location_of(&self, path: &str) -> Option<Location> {
        Some(Location::from_offset(&self.text, self.nearest(path)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_duplicate_table_is_named() {
        let e = parse("name = 'a'\n[timing]\nduration = 1\n[timing]\nplant_step = 1\n").unwrap_err();
        assert_eq!(e.near.as_deref(), Some("timing"));
        assert_eq!(e.location.unwrap().line, 4);
        assert!(e.to_string().contains("`timing`"), "{e}");
    }

    #[test]
    fn nested_keys_have_locations() {
        let doc = "name = 'a'\n[timing]\nduration = 1.0\n[d]\nl = [{ kind = 'sum', terms = [{ value = 1 }] }]\n";
        let idx = KeyIndex::new(doc);
        assert_eq!(idx.location_of("timing.duration").unwrap(), Location { line: 3, column: 1 });
        assert_eq!(idx.location_of("timing.plant_step").unwrap().line, 2);
        assert_eq!(idx.location_of("d.l[0].terms[0].value").unwrap().line, 5);
        assert!(idx.location_of("nothing").is_none());
        let mut n: Vec<_> = idx.numbers().map(|(p, x, l)| (p.to_string(), x, l.line)).collect();
        n.sort_by(|a, b| a.0.cmp(&b.0));
        assert_eq!(n, vec![("d.l[0].terms[0].value".to_string(), 1.0, 5), ("timing.duration".to_string(), 1.0, 3)]);
    }
}
