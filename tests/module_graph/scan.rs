//! The lexer of the module-graph test: comments and literals blanked, tokens with lines,
//! paths (with `{…}` groups) read, `#[cfg(test)]` items skipped.

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Tok {
    Ident(String),
    PathSep,
    Open,
    Close,
    Comma,
    Semi,
    Star,
    Other(char),
}

/// Replaces comments, string/char literals by spaces (keeping newlines so lines still count).
pub(crate) fn strip(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let blank = |out: &mut String, ch: char| out.push(if ch == '\n' { '\n' } else { ' ' });
    while i < c.len() {
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
                out.push(' ');
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0usize;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && (c.get(i + 1) == Some(&'"') || c.get(i + 1) == Some(&'#'))
            && (!ident_char_before(&c, i) || (c[i - 1] == 'b' && !ident_char_before(&c, i - 1)))
        {
            // Raw string r"…" / r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (0..hashes).all(|k| c.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            for &ch in &c[i..j.min(c.len())] {
                blank(&mut out, ch);
            }
            i = j;
        } else if c[i] == '"' {
            blank(&mut out, c[i]);
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    blank(&mut out, c[i]);
                    i += 1;
                }
                if i < c.len() {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
            if i < c.len() {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '\'' {
            // A char literal ('a', '\n', '\u{..}') or a lifetime ('a).
            if c.get(i + 1) == Some(&'\\') {
                let mut j = i + 2;
                while j < c.len() && c[j] != '\'' {
                    j += 1;
                }
                for &ch in &c[i..=j.min(c.len() - 1)] {
                    blank(&mut out, ch);
                }
                i = j + 1;
            } else if c.get(i + 2) == Some(&'\'') {
                out.push_str("   ");
                i += 3;
            } else {
                out.push(' ');
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

pub(crate) fn ident_char_before(c: &[char], i: usize) -> bool {
    i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_')
}

/// Tokens with their line numbers (1-based).
pub(crate) fn tokens(code: &str) -> Vec<(Tok, usize)> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut line = 1;
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch.is_alphabetic() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push((Tok::Ident(c[start..i].iter().collect()), line));
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push((Tok::PathSep, line));
            i += 2;
        } else {
            out.push((
                match ch {
                    '{' => Tok::Open,
                    '}' => Tok::Close,
                    ',' => Tok::Comma,
                    ';' => Tok::Semi,
                    '*' => Tok::Star,
                    c => Tok::Other(c),
                },
                line,
            ));
            i += 1;
        }
    }
    out
}

/// A path as written: `crate::a::{b, c::d}` gives the heads `crate::a::b` and `crate::a::c`
/// (enough to know which module it names). Returns (segments, next index).
pub(crate) fn read_path(t: &[(Tok, usize)], mut i: usize) -> (Vec<Vec<String>>, usize) {
    let mut segs = Vec::new();
    loop {
        match t.get(i) {
            Some((Tok::Ident(s), _)) => {
                segs.push(s.clone());
                i += 1;
            }
            Some((Tok::Star, _)) => {
                segs.push("*".to_string());
                return (vec![segs], i + 1);
            }
            Some((Tok::Open, _)) => {
                // A group: each element is a path of its own, after the common prefix.
                let mut all = Vec::new();
                i += 1;
                loop {
                    match t.get(i) {
                        Some((Tok::Close, _)) => return (all, i + 1),
                        Some((Tok::Comma, _)) => i += 1,
                        None => return (all, i),
                        _ => {
                            let (inner, next) = read_path(t, i);
                            for p in inner {
                                let mut full = segs.clone();
                                full.extend(p);
                                all.push(full);
                            }
                            // Skip `as alias` and anything up to the next separator.
                            i = next;
                            while let Some((tok, _)) = t.get(i) {
                                if matches!(tok, Tok::Comma | Tok::Close) {
                                    break;
                                }
                                i += 1;
                            }
                        }
                    }
                }
            }
            _ => return (vec![segs], i),
        }
        if t.get(i).map(|x| &x.0) == Some(&Tok::PathSep) {
            i += 1;
        } else {
            return (vec![segs], i);
        }
    }
}

/// Whether the tokens at `i` are `#[cfg(test)]`.
pub(crate) fn is_cfg_test(t: &[(Tok, usize)], i: usize) -> bool {
    let want = [
        Tok::Other('#'),
        Tok::Other('['),
        Tok::Ident("cfg".into()),
        Tok::Other('('),
        Tok::Ident("test".into()),
        Tok::Other(')'),
        Tok::Other(']'),
    ];
    want.iter().enumerate().all(|(k, w)| t.get(i + k).map(|x| &x.0) == Some(w))
}

/// Skips the item after a `#[cfg(test)]` that starts at `i` (further attributes, then a `use …;`,
/// `mod name;`, or an item with a braced body). Returns the index after it and, for an
/// out-of-line `mod name;`, the name (its file is test code too).
pub(crate) fn skip_test_item(t: &[(Tok, usize)], mut i: usize) -> (usize, Option<String>) {
    i += 7;
    // More attributes: #[...]
    while t.get(i).map(|x| &x.0) == Some(&Tok::Other('#')) {
        let mut depth = 0;
        i += 1;
        while let Some((tok, _)) = t.get(i) {
            i += 1;
            match tok {
                Tok::Other('[') => depth += 1,
                Tok::Other(']') => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
        }
    }
    let starts_with_use = (i..(i + 3).min(t.len())).any(|k| t[k].0 == Tok::Ident("use".into()));
    let mut depth = 0usize;
    let mut last_ident = None;
    while let Some((tok, _)) = t.get(i) {
        i += 1;
        match tok {
            Tok::Semi if depth == 0 => return (i, last_ident),
            Tok::Open if !starts_with_use => depth += 1,
            Tok::Close if !starts_with_use => {
                depth -= 1;
                if depth == 0 {
                    return (i, None);
                }
            }
            Tok::Ident(name) if depth == 0 => last_ident = Some(name.clone()),
            _ => {}
        }
    }
    (i, None)
}
