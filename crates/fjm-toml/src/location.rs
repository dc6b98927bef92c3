//! Line and column of a byte offset, dotted keys, "did you mean", short echoes of long values.

use std::fmt;

/// Line and column (both 1-based; the column counts characters) in a text file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` in `text` (clamped to the text).
    pub fn from_offset(text: &str, offset: usize) -> Self {
        let offset = offset.min(text.len());
        let before = &text[..floor_char_boundary(text, offset)];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |p| p + 1);
        Self { line, column: before[line_start..].chars().count() + 1 }
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

/// The candidate within edit distance ≤ max(1, len/3) of `name`, if any (the closest one).
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (levenshtein(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c.to_string())
}

/// The edit distance (insertions, deletions, substitutions) between two strings.
pub fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb)).min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// `text` itself when it is at most 40 characters on one line, else its first 24 characters,
/// `…` and its length: error messages never echo a 4,000-digit number whole.
pub fn abbreviate(text: &str) -> String {
    let n = text.chars().count();
    if n <= 40 && !text.contains('\n') {
        return text.to_string();
    }
    let head: String = text.chars().take(24).take_while(|c| *c != '\n').collect();
    format!("{head}… ({n} characters)")
}

/// `prefix.key`, or `key` at the top.
pub(crate) fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_are_one_based() {
        let t = "a\nbé = 1\n";
        assert_eq!(Location::from_offset(t, 0), Location { line: 1, column: 1 });
        assert_eq!(Location::from_offset(t, 2), Location { line: 2, column: 1 });
        assert_eq!(Location::from_offset(t, 7), Location { line: 2, column: 5 });
        assert_eq!(Location::from_offset(t, 999), Location { line: 3, column: 1 });
    }

    #[test]
    fn suggestions() {
        let keys = ["stiffness", "gear_ratio", "kind"];
        assert_eq!(closest("stifness", keys).as_deref(), Some("stiffness"));
        assert_eq!(closest("zzz", keys), None);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
    }

    #[test]
    fn long_values_are_abbreviated() {
        assert_eq!(abbreviate("1.5"), "1.5");
        let long = "9".repeat(4000);
        let a = abbreviate(&long);
        assert!(a.len() < 60 && a.contains("4000 characters"), "{a}");
    }
}
