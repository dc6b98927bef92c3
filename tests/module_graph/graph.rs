//! The module graph of one crate: its files, the edges their `crate::`/`super::` paths make
//! between top-level modules (through the root's re-exports), and the cycles.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::scan::{is_cfg_test, read_path, skip_test_item, strip, tokens, Tok};

/// The crate root, as a node of the graph.
pub(crate) const ROOT: &str = "(crate root)";

/// One module tree checked on its own: its root file's directory and how its own code names
/// itself (`crate::` for a library crate, `crate::cli::` for the binary's command modules).
pub(crate) struct Unit {
    pub(crate) name: String,
    pub(crate) dir: PathBuf,
    pub(crate) root_file: PathBuf,
    /// Segments after `crate::` that lead to this unit's root (`["cli"]` for `src/cli`).
    pub(crate) prefix: Vec<String>,
}

/// A source file of a unit: its module path relative to the unit root, and its text.
pub(crate) struct Source {
    pub(crate) rel: String,
    pub(crate) module: Vec<String>,
    pub(crate) text: String,
}

/// Where an edge comes from, for the failure message.
#[derive(Clone, Debug)]
pub(crate) struct Evidence {
    pub(crate) file: String,
    pub(crate) line: usize,
    pub(crate) path: String,
}

/// The items of the unit's root file: names it re-exports (`pub use m::{A, B as C}`) → module,
/// names it declares as modules, and whether a name is defined there.
pub(crate) struct RootInfo {
    pub(crate) modules: BTreeSet<String>,
    pub(crate) reexports: BTreeMap<String, String>,
    pub(crate) external: BTreeSet<String>,
}

pub(crate) fn root_info(unit: &Unit, sources: &[Source]) -> RootInfo {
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
pub(crate) fn target(path: &[String], info: &RootInfo) -> Option<String> {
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

/// Module paths of out-of-line test modules (`#[cfg(test)] mod tests;`) declared in `s`.
pub(crate) fn test_modules(s: &Source) -> Vec<Vec<String>> {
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

pub(crate) type Graph = BTreeMap<String, BTreeMap<String, Evidence>>;

/// The graph of one unit: top-level module → module it uses → the first place it does so.
pub(crate) fn graph(unit: &Unit, sources: &[Source]) -> Graph {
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
pub(crate) fn resolve(path: &[String], here: &[String], unit: &Unit) -> Option<Vec<String>> {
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
pub(crate) fn cycles(g: &Graph) -> Vec<Vec<String>> {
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

pub(crate) fn read_sources(unit: &Unit) -> Vec<Source> {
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

pub(crate) fn units(root: &Path) -> Vec<Unit> {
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

pub(crate) fn report(unit: &Unit, g: &Graph, found: &[Vec<String>]) -> String {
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
