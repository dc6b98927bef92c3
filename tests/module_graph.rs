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

//!
//! `module_graph/scan.rs` is the lexer, `module_graph/graph.rs` the graph and its cycles.

#[path = "module_graph/graph.rs"]
mod graph;
#[path = "module_graph/scan.rs"]
mod scan;

use std::fmt::Write as _;
use std::path::Path;

use graph::{cycles, graph, read_sources, report, units, Source, Unit, ROOT};

/// Cycles known and owned by another line of work, each with its fix; listed so that this test
/// still fails on any *new* cycle. An entry whose cycle is gone fails the test too (remove it).
/// Written as the test reports them: `unit: a -> b -> a`.
const PENDING: &[(&str, &str)] = &[];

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
