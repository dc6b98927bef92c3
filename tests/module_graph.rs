//! No module cycles: every crate's top-level modules form a DAG.
//!
//! For each crate under `crates/` (and the binary's `src/cli/`), this test reads every `.rs`
//! file under `src/`, strips comments and string literals, and collects the `crate::…` and
//! `super::…` paths of the code (in `use` items and in expressions, types and attributes).
//! A path is resolved to the top-level module it names: `crate::scenario::Foo` → `scenario`,
//! `crate::Foo` → the module the crate root re-exports `Foo` from (or the crate root itself when
//! the root defines it), and `super::` is walked up from the file's (and inline `mod`'s) own
//! module path. Edges inside one top-level module (`scenario/*`, `html_report/*`) are not
//! counted; the crate root (`lib.rs`, `cli/mod.rs`) depends on every module it declares, so a
//! module that uses an item *defined* in the root closes a cycle through it.
//!
//! The test fails naming each cycle and, for each edge in it, the file and line that makes it.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The crate root, as a node of the graph.
const ROOT: &str = "(crate root)";

/// One module tree checked on its own: its root file's directory and how its own code names
/// itself (`crate::` for a library crate, `crate::cli::` for the binary's command modules).
struct Unit {
    name: String,
    dir: PathBuf,
    root_file: PathBuf,
    /// Segments after `crate::` that lead to this unit's root (`["cli"]` for `src/cli`).
    prefix: Vec<String>,
}

/// A source file of a unit: its module path relative to the unit root, and its text.
struct Source {
    rel: String,
    module: Vec<String>,
    text: String,
}

/// Where an edge comes from, for the failure message.
#[derive(Clone, Debug)]
struct Evidence {
    file: String,
    line: usize,
    path: String,
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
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
fn strip(src: &str) -> String {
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

fn ident_char_before(c: &[char], i: usize) -> bool {
    i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_')
}

/// Tokens with their line numbers (1-based).
fn tokens(code: &str) -> Vec<(Tok, usize)> {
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
fn read_path(t: &[(Tok, usize)], mut i: usize) -> (Vec<Vec<String>>, usize) {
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

/// The items of the unit's root file: names it re-exports (`pub use m::{A, B as C}`) → module,
/// names it declares as modules, and whether a name is defined there.
struct RootInfo {
    modules: BTreeSet<String>,
    reexports: BTreeMap<String, String>,
    external: BTreeSet<String>,
}

fn root_info(unit: &Unit, sources: &[Source]) -> RootInfo {
    let modules: BTreeSet<String> = sources.iter().filter_map(|s| s.module.first().cloned()).collect();
    let root = sources.iter().find(|s| s.module.is_empty()).expect("root file read");
    let t = tokens(&strip(&root.text));
    let mut reexports = BTreeMap::new();
    let mut external = BTreeSet::new();
    let mut depth = 0usize;
    let mut i = 0;
    while i < t.len() {
        match &t[i].0 {
            Tok::Open => depth += 1,
            Tok::Close => depth = depth.saturating_sub(1),
            Tok::Ident(k) if k == "use" && depth == 0 => {
                let (paths, next) = read_path(&t, i + 1);
                // `use x::Y as Z;` names Z: read the alias of a single path.
                let alias = match (t.get(next), t.get(next + 1)) {
                    (Some((Tok::Ident(a), _)), Some((Tok::Ident(z), _))) if a == "as" => Some(z.clone()),
                    _ => None,
                };
                for p in &paths {
                    let mut p: &[String] = p;
                    if p.first().map(String::as_str) == Some("self") || p.first().map(String::as_str) == Some("crate") {
                        p = &p[1..];
                    }
                    let Some(first) = p.first() else { continue };
                    let name = match (&alias, paths.len()) {
                        (Some(a), 1) => a.clone(),
                        _ => p.last().cloned().unwrap_or_default(),
                    };
                    if modules.contains(first) {
                        reexports.insert(name, first.clone());
                    } else {
                        external.insert(name);
                    }
                }
                i = next;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    let _ = unit;
    RootInfo { modules, reexports, external }
}

/// The top-level module a resolved path (segments after the unit root) names, or `None` when it
/// leaves the unit or names something outside the code (`*` of the root is the root).
fn target(path: &[String], info: &RootInfo) -> Option<String> {
    let first = path.first()?;
    if info.modules.contains(first) {
        return Some(first.clone());
    }
    if let Some(m) = info.reexports.get(first) {
        return Some(m.clone());
    }
    if info.external.contains(first) {
        return None;
    }
    Some(ROOT.to_string())
}

/// `#[cfg(test)]` at `i`: the index of its `#`, else `None`.
fn is_cfg_test(t: &[(Tok, usize)], i: usize) -> bool {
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
fn skip_test_item(t: &[(Tok, usize)], mut i: usize) -> (usize, Option<String>) {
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

/// Module paths of out-of-line test modules (`#[cfg(test)] mod tests;`) declared in `s`.
fn test_modules(s: &Source) -> Vec<Vec<String>> {
    let t = tokens(&strip(&s.text));
    let mut out = Vec::new();
    for i in 0..t.len() {
        if is_cfg_test(&t, i) {
            let (next, name) = skip_test_item(&t, i);
            let is_mod = (i + 7..next).any(|k| t[k].0 == Tok::Ident("mod".into()));
            if let (true, Some(name)) = (is_mod, name) {
                let mut m = s.module.clone();
                m.push(name);
                out.push(m);
            }
        }
    }
    out
}

type Graph = BTreeMap<String, BTreeMap<String, Evidence>>;

/// The graph of one unit: top-level module → module it uses → the first place it does so.
fn graph(unit: &Unit, sources: &[Source]) -> Graph {
    let info = root_info(unit, sources);
    let mut g: Graph = BTreeMap::new();
    for m in &info.modules {
        g.entry(ROOT.to_string())
            .or_default()
            .insert(m.clone(), Evidence { file: "lib.rs / mod.rs".into(), line: 0, path: format!("mod {m}") });
    }
    let tests: Vec<Vec<String>> = sources.iter().flat_map(test_modules).collect();
    for s in sources {
        let Some(from) = s.module.first().cloned() else { continue };
        if tests.iter().any(|m| s.module.starts_with(m)) {
            continue; // a test module in a file of its own
        }
        let t = tokens(&strip(&s.text));
        // Inline modules (`mod tests { … }`) change what `super::` means.
        let mut inline: Vec<(String, usize)> = Vec::new();
        let mut depth = 0usize;
        let mut i = 0;
        while i < t.len() {
            if is_cfg_test(&t, i) {
                i = skip_test_item(&t, i).0; // tests may use any module
                continue;
            }
            match &t[i].0 {
                Tok::Open => depth += 1,
                Tok::Close => {
                    depth = depth.saturating_sub(1);
                    if inline.last().is_some_and(|(_, d)| *d == depth) {
                        inline.pop();
                    }
                }
                Tok::Ident(k) if k == "mod" => {
                    if let (Some((Tok::Ident(name), _)), Some((Tok::Open, _))) = (t.get(i + 1), t.get(i + 2)) {
                        inline.push((name.clone(), depth));
                        depth += 1;
                        i += 3;
                        continue;
                    }
                }
                Tok::Ident(k) if (k == "crate" || k == "super") && t.get(i + 1).map(|x| &x.0) == Some(&Tok::PathSep) => {
                    let preceded_by_sep = i > 0 && t[i - 1].0 == Tok::PathSep;
                    if preceded_by_sep {
                        i += 1;
                        continue;
                    }
                    let line = t[i].1;
                    let (paths, next) = read_path(&t, i);
                    let mut here: Vec<String> = s.module.clone();
                    here.extend(inline.iter().map(|(n, _)| n.clone()));
                    for p in paths {
                        let resolved = resolve(&p, &here, unit);
                        let Some(resolved) = resolved else { continue };
                        if resolved.first().map(String::as_str) == Some("*") {
                            continue;
                        }
                        if let Some(to) = target(&resolved, &info) {
                            if to != from {
                                g.entry(from.clone()).or_default().entry(to).or_insert_with(|| Evidence {
                                    file: s.rel.clone(),
                                    line,
                                    path: p.join("::"),
                                });
                            }
                        }
                    }
                    i = next;
                    continue;
                }
                _ => {}
            }
            i += 1;
        }
    }
    g
}

/// `crate::…`/`super::…` → segments below the unit root; `None` if it leaves the unit.
fn resolve(path: &[String], here: &[String], unit: &Unit) -> Option<Vec<String>> {
    let mut at: Vec<String>;
    let mut rest = path;
    if rest.first().map(String::as_str) == Some("crate") {
        rest = &rest[1..];
        if !rest.starts_with(&unit.prefix) {
            return None;
        }
        rest = &rest[unit.prefix.len()..];
        at = Vec::new();
    } else {
        at = here.to_vec();
        while rest.first().map(String::as_str) == Some("super") {
            if at.is_empty() {
                return None; // above the unit root
            }
            at.pop();
            rest = &rest[1..];
        }
    }
    while rest.first().map(String::as_str) == Some("self") {
        rest = &rest[1..];
    }
    at.extend(rest.iter().cloned());
    if at.is_empty() {
        return None; // the root itself, e.g. `use super::*` in a test module of the root
    }
    Some(at)
}

/// Every elementary cycle would be too many; one cycle per strongly connected component,
/// found by walking the component, is what a reader needs to fix it.
fn cycles(g: &Graph) -> Vec<Vec<String>> {
    let nodes: BTreeSet<String> = g.keys().chain(g.values().flat_map(|m| m.keys())).cloned().collect();
    let reach = |from: &str| -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.to_string()];
        while let Some(n) = stack.pop() {
            for next in g.get(&n).into_iter().flat_map(|m| m.keys()) {
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
        seen
    };
    let mut done = BTreeSet::new();
    let mut out = Vec::new();
    for n in &nodes {
        if done.contains(n) || !reach(n).contains(n) {
            continue;
        }
        // Shortest cycle through n (breadth first).
        let mut prev: BTreeMap<String, String> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([n.clone()]);
        let mut found = None;
        'bfs: while let Some(u) = queue.pop_front() {
            for v in g.get(&u).into_iter().flat_map(|m| m.keys()) {
                if v == n {
                    found = Some(u.clone());
                    break 'bfs;
                }
                if !prev.contains_key(v) {
                    prev.insert(v.clone(), u.clone());
                    queue.push_back(v.clone());
                }
            }
        }
        let mut path = vec![n.clone()];
        let mut u = found.expect("n reaches itself");
        let mut back = vec![];
        while &u != n {
            back.push(u.clone());
            u = prev[&u].clone();
        }
        back.reverse();
        path.extend(back);
        path.push(n.clone());
        done.extend(path.iter().cloned());
        out.push(path);
    }
    out
}

fn read_sources(unit: &Unit) -> Vec<Source> {
    let mut out = Vec::new();
    let mut stack = vec![unit.dir.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("read {}: {e}", dir.display())) {
            let path = entry.expect("dir entry").path();
            if path.is_dir() {
                if path.file_name().is_some_and(|n| n == "bin") && dir == unit.dir {
                    continue; // separate binaries, not modules of this crate
                }
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(&unit.dir).expect("under dir");
                let mut module: Vec<String> = rel.with_extension("").iter().map(|s| s.to_string_lossy().into_owned()).collect();
                if path == unit.root_file {
                    module.clear();
                } else if dir == unit.dir && (module == ["lib"] || module == ["main"]) {
                    continue; // another root of the same directory (a binary next to the library)
                } else if module.last().map(String::as_str) == Some("mod") {
                    module.pop();
                }
                let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
                out.push(Source { rel: format!("{}/{}", unit.name, rel.display()), module, text });
            }
        }
    }
    out.sort_by(|a, b| a.rel.cmp(&b.rel));
    out
}

fn units(root: &Path) -> Vec<Unit> {
    let mut out = Vec::new();
    let mut crates: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .expect("crates/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.join("src/lib.rs").is_file())
        .collect();
    crates.sort();
    for c in crates {
        out.push(Unit {
            name: format!("crates/{}/src", c.file_name().unwrap().to_string_lossy()),
            dir: c.join("src"),
            root_file: c.join("src/lib.rs"),
            prefix: vec![],
        });
    }
    out.push(Unit {
        name: "src/cli".into(),
        dir: root.join("src/cli"),
        root_file: root.join("src/cli/mod.rs"),
        prefix: vec!["cli".into()],
    });
    out
}

fn report(unit: &Unit, g: &Graph, found: &[Vec<String>]) -> String {
    let mut msg = String::new();
    for cycle in found {
        let _ = writeln!(msg, "{}: module cycle {}", unit.name, cycle.join(" -> "));
        for pair in cycle.windows(2) {
            let e = &g[&pair[0]][&pair[1]];
            if e.line == 0 {
                let _ = writeln!(msg, "    {} -> {}: the root declares `{}`", pair[0], pair[1], e.path);
            } else {
                let _ = writeln!(msg, "    {} -> {}: {}:{} `{}`", pair[0], pair[1], e.file, e.line, e.path);
            }
        }
    }
    msg
}

/// Cycles known and owned by another line of work, each with its fix; listed so that this test
/// still fails on any *new* cycle. An entry whose cycle is gone fails the test too (remove it).
/// Written as the test reports them: `unit: a -> b -> a`.
const PENDING: &[(&str, &str)] = &[
    (
        "crates/fjm-collision/src: builder -> model -> builder",
        "`CollisionModel::new` (model.rs) calls `CollisionModelBuilder::new`: move that constructor into builder.rs (an `impl CollisionModel` block there)",
    ),
    (
        "crates/fjm-collision/src: query -> model -> query",
        "model.rs stores `query::Pair`: define `Pair` in model.rs (or a pair.rs below both) and re-export it from query",
    ),
];

#[test]
fn no_crate_has_a_module_cycle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut failures = String::new();
    let mut checked = Vec::new();
    let mut seen_pending = Vec::new();
    for unit in units(root) {
        let sources = read_sources(&unit);
        assert!(sources.iter().any(|s| s.module.is_empty()), "{}: no root file", unit.name);
        let g = graph(&unit, &sources);
        let mut found = cycles(&g);
        found.retain(|c| {
            let key = format!("{}: {}", unit.name, c.join(" -> "));
            let pending = PENDING.iter().any(|(k, _)| *k == key);
            if pending {
                seen_pending.push(key);
            }
            !pending
        });
        failures.push_str(&report(&unit, &g, &found));
        checked.push(unit.name.clone());
    }
    for (key, fix) in PENDING {
        if !seen_pending.contains(&key.to_string()) {
            let _ = writeln!(failures, "PENDING lists `{key}` ({fix}), but that cycle is gone: remove the entry");
        }
    }
    // The crates the layering rule names must all have been read.
    for must in ["fjm-sim", "fjm-plant", "fjm-control", "fjm-urdf", "fjm-dynamics", "fjm-collision", "src/cli"] {
        assert!(checked.iter().any(|c| c.contains(must)), "{must} was not checked (read {checked:?})");
    }
    assert!(failures.is_empty(), "\n{failures}");
}

// ---- the checker itself: it must see the cycles it is meant to see ----

fn fake(files: &[(&str, &str)]) -> (Unit, Vec<Source>) {
    let unit = Unit { name: "fake".into(), dir: "src".into(), root_file: "src/lib.rs".into(), prefix: vec![] };
    let sources = files
        .iter()
        .map(|(rel, text)| {
            let mut module: Vec<String> = rel.trim_end_matches(".rs").split('/').map(String::from).collect();
            if *rel == "lib.rs" {
                module.clear();
            } else if module.last().map(String::as_str) == Some("mod") {
                module.pop();
            }
            Source { rel: rel.to_string(), module, text: text.to_string() }
        })
        .collect();
    (unit, sources)
}

fn cycles_of(files: &[(&str, &str)]) -> Vec<Vec<String>> {
    let (unit, sources) = fake(files);
    cycles(&graph(&unit, &sources))
}

#[test]
fn checker_sees_a_two_module_cycle_through_use_and_paths() {
    let found = cycles_of(&[
        ("lib.rs", "pub mod a;\npub mod b;\npub use a::Alpha;\n"),
        ("a.rs", "use crate::b::Beta;\npub struct Alpha;\n"),
        ("b.rs", "pub struct Beta;\nfn f() -> crate::Alpha { crate::Alpha }\n"),
    ]);
    assert_eq!(found, vec![vec!["a".to_string(), "b".into(), "a".into()]]);
}

#[test]
fn checker_sees_groups_super_paths_and_the_root() {
    // scenario/build.rs → registry through `super::super`, registry → scenario through a group.
    let found = cycles_of(&[
        ("lib.rs", "pub mod registry;\npub mod run;\npub mod scenario;\n"),
        ("scenario/mod.rs", "mod build;\npub struct S;\n"),
        ("scenario/build.rs", "fn f(_: &super::super::registry::Registry) {}\n"),
        ("registry.rs", "use crate::{run, scenario::{S, T}};\npub struct Registry;\n"),
        ("run.rs", "pub fn run() {}\n"),
    ]);
    assert_eq!(found, vec![vec!["registry".to_string(), "scenario".into(), "registry".into()]]);
    // An item defined in the root and used by a module: root → module → root.
    let found = cycles_of(&[("lib.rs", "pub mod a;\npub struct Error;\n"), ("a.rs", "use super::Error;\n")]);
    assert_eq!(found, vec![vec![ROOT.to_string(), "a".into(), ROOT.into()]]);
}

#[test]
fn checker_ignores_comments_strings_tests_glob_and_submodule_edges() {
    let found = cycles_of(&[
        ("lib.rs", "pub mod a;\npub mod b;\n"),
        (
            "a.rs",
            "//! See [`crate::b::B`].\nuse crate::b::B;\nconst S: &str = \"crate::b\";\n#[cfg(test)]\nmod tests {\n    use super::*;\n    use super::helper;\n}\nfn helper() {}\n#[cfg(test)]\nmod more;\n",
        ),
        ("b.rs", "/// Not [`crate::a`] either.\npub struct B;\nconst R: &str = r#\"crate::a::x\"#;\nconst C: char = '\"';\nfn l<'a>(x: &'a str) -> &'a str { x }\n"),
        ("b/inner.rs", "use super::B;\n"),
        // Test code may use anything: a test module in a file, a test item, a test `use`.
        ("a/more.rs", "use crate::b::B;\n"),
        ("b/t.rs", "#[cfg(test)]\n#[allow(unused)]\nuse crate::a::{x, y};\n#[cfg(test)]\nfn t() { crate::a::helper(); }\n"),
    ]);
    assert!(found.is_empty(), "{found:?}");
}
