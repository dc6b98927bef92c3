//! Property test: the shipped scenarios and drive files, mutated at random (keys deleted,
//! values of another type, NaN/inf/huge/subnormal numbers, truncated text), are either refused
//! with one line, or validate and build. Never a panic. In-process through the library API, a
//! seeded generator (ChaCha8), so a failure is reproduced by its case number.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::Instant;

use fjm_plant::{parse_drive_file, FjmModel};
use fjm_sim::LoadedScenario;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn files(dir: &Path, suffix: &str, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<PathBuf> = rd.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files(&p, suffix, out);
        } else if p.to_string_lossy().ends_with(suffix) {
            out.push(p);
        }
    }
}

/// Numbers a careless user or a fuzzer writes.
const BAD_NUMBERS: [f64; 12] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300, 5e-324, 1e-300, 0.0, -1.0, 1e15, 1e-15, 2.5];

#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Every path to a value of the table.
fn paths(v: &toml::Value, prefix: &mut Vec<Seg>, out: &mut Vec<(Vec<Seg>, bool)>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                prefix.push(Seg::Key(k.clone()));
                out.push((prefix.clone(), matches!(x, toml::Value::Float(_) | toml::Value::Integer(_))));
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(Seg::Index(i));
                out.push((prefix.clone(), matches!(x, toml::Value::Float(_) | toml::Value::Integer(_))));
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn parent_mut<'a>(root: &'a mut toml::Value, path: &[Seg]) -> Option<&'a mut toml::Value> {
    let mut v = root;
    for s in &path[..path.len() - 1] {
        v = match (s, v) {
            (Seg::Key(k), toml::Value::Table(t)) => t.get_mut(k)?,
            (Seg::Index(i), toml::Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

fn other_value(rng: &mut ChaCha8Rng) -> toml::Value {
    match rng.random_range(0..7) {
        0 => toml::Value::String("x".into()),
        1 => toml::Value::Boolean(true),
        2 => toml::Value::Integer(rng.random_range(-3..100_000)),
        3 => toml::Value::Array(vec![]),
        4 => toml::Value::Array(vec![toml::Value::Float(1.0); rng.random_range(1..9)]),
        5 => toml::Value::Table(toml::Table::new()),
        _ => toml::Value::Integer(i64::MAX),
    }
}

/// One to three mutations of a TOML document, or its text cut short.
fn mutate(rng: &mut ChaCha8Rng, text: &str) -> String {
    if rng.random_bool(0.15) {
        let mut cut = rng.random_range(0..text.len().max(1));
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        return text[..cut].to_string();
    }
    let mut root = toml::Value::Table(toml::from_str::<toml::Table>(text).expect("a shipped file parses"));
    for _ in 0..rng.random_range(1..=3) {
        let mut all = Vec::new();
        paths(&root, &mut Vec::new(), &mut all);
        if all.is_empty() {
            break;
        }
        let op = rng.random_range(0..3);
        let numeric: Vec<_> = all.iter().filter(|(_, n)| *n).collect();
        let (path, _) = if op == 2 && !numeric.is_empty() {
            numeric[rng.random_range(0..numeric.len())].clone()
        } else {
            all[rng.random_range(0..all.len())].clone()
        };
        let last = path.last().cloned().expect("non-empty path");
        let Some(parent) = parent_mut(&mut root, &path) else { continue };
        let new = match op {
            0 => None,
            1 => Some(other_value(rng)),
            _ => Some(toml::Value::Float(BAD_NUMBERS[rng.random_range(0..BAD_NUMBERS.len())])),
        };
        match (parent, last, new) {
            (toml::Value::Table(t), Seg::Key(k), None) => {
                t.remove(&k);
            }
            (toml::Value::Table(t), Seg::Key(k), Some(v)) => {
                t.insert(k, v);
            }
            (toml::Value::Array(a), Seg::Index(i), None) => {
                a.remove(i);
            }
            (toml::Value::Array(a), Seg::Index(i), Some(v)) => a[i] = v,
            _ => {}
        }
    }
    toml::to_string(&root).unwrap_or_default()
}

fn one_line(what: &str, case: usize, text: &str, message: &str) {
    assert!(
        !message.is_empty() && !message.contains('\n') && message.len() < 1500,
        "case {case} ({what}): the error is not one short line:\n{message}\n--- input:\n{text}"
    );
}

#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    refused: usize,
    built: usize,
}

#[test]
fn mutated_scenarios_and_drive_files_are_refused_in_one_line_or_build() {
    let root = repo();
    let mut scenarios = Vec::new();
    files(&root.join("scenarios"), ".toml", &mut scenarios);
    files(&root.join("robots"), ".scenario.toml", &mut scenarios);
    let mut drives = Vec::new();
    files(&root.join("robots"), ".drives.toml", &mut drives);
    assert!(scenarios.len() >= 10 && drives.len() >= 4, "{scenarios:?} {drives:?}");

    // Robots once: the joint names and hints the drive files are read against.
    let robots: Vec<(String, fjm_urdf::Robot)> = drives
        .iter()
        .map(|d| {
            let urdf = d.to_string_lossy().replace(".drives.toml", ".urdf");
            let text = std::fs::read_to_string(d).expect("shipped drive file");
            (text, fjm_urdf::load_urdf(Path::new(&urdf)).expect("shipped URDF"))
        })
        .collect();
    let scenario_texts: Vec<(String, PathBuf)> = scenarios
        .iter()
        .map(|p| (std::fs::read_to_string(p).expect("shipped scenario"), p.parent().unwrap_or(Path::new(".")).to_path_buf()))
        .collect();

    let mut rng = ChaCha8Rng::seed_from_u64(0x0f1e_2d3c);
    let start = Instant::now();
    let (mut sc, mut dr) = (Tally::default(), Tally::default());
    const SCENARIO_CASES: usize = 1500;
    const DRIVE_CASES: usize = 2500;
    for case in 0..SCENARIO_CASES {
        let (text, base) = &scenario_texts[case % scenario_texts.len()];
        let mutant = mutate(&mut rng, text);
        let outcome = catch_unwind(AssertUnwindSafe(|| match LoadedScenario::from_toml_str(&mutant, "mutant.toml", base) {
            Err(e) => Err(e.to_string()),
            Ok(s) => s.build().map(|_| ()).map_err(|e| e.to_string()),
        }));
        let Ok(outcome) = outcome else { panic!("case {case}: panic on the scenario\n{mutant}") };
        sc.cases += 1;
        match outcome {
            Ok(()) => sc.built += 1,
            Err(m) => {
                sc.refused += 1;
                one_line("scenario", case, &mutant, &m);
            }
        }
    }
    for case in 0..DRIVE_CASES {
        let (text, robot) = &robots[case % robots.len()];
        let mutant = mutate(&mut rng, text);
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            parse_drive_file(&mutant, robot.model.joint_names(), &robot.drive_hints)
                .map_err(|e| e.to_string())
                .and_then(|d| FjmModel::new(robot.model.clone(), d).map(|_| ()).map_err(|e| e.to_string()))
        }));
        let Ok(outcome) = outcome else { panic!("case {case}: panic on the drive file\n{mutant}") };
        dr.cases += 1;
        match outcome {
            Ok(()) => dr.built += 1,
            Err(m) => {
                dr.refused += 1;
                one_line("drive file", case, &mutant, &m);
            }
        }
    }
    eprintln!("mutations: scenarios {sc:?}, drive files {dr:?}, {:.1} s", start.elapsed().as_secs_f64());
    // The generator must exercise both outcomes, or the test proves nothing.
    assert!(sc.refused > sc.cases / 4 && sc.built > 0 && dr.refused > dr.cases / 4 && dr.built > 0, "{sc:?} {dr:?}");
}
