//! The range tables of docs/drive-file.md and docs/scenario-format.md against the code: the
//! same keys and numbers as the code's constants, and the behaviour they promise (the ends of
//! each range accepted, a value beyond refused naming the key or flag), so the docs cannot
//! drift from the code.

use std::path::Path;

use fjm::plant::drive_file::{parse_drive_file, DriveError, RANGES};
use fjm_testkit::cli::{fjm, stderr};

fn doc(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs").join(name)).unwrap()
}

/// The rows of the table after `<!-- ranges: NAME … -->`: its cells, header and rule skipped.
fn table(text: &str, name: &str) -> Vec<Vec<String>> {
    let marker = format!("<!-- ranges: {name} ");
    let start = text.find(&marker).unwrap_or_else(|| panic!("no `{marker}` in the doc"));
    text[start..]
        .lines()
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| l.trim().trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect()
}

fn num(cell: &str) -> f64 {
    cell.parse().unwrap_or_else(|_| panic!("`{cell}` is not a number"))
}

fn unquote(cell: &str) -> &str {
    cell.trim_matches('`')
}

#[test]
fn the_drive_range_table_is_the_codes() {
    let rows = table(&doc("drive-file.md"), "drive");
    let documented: Vec<(String, f64, f64)> = rows.iter().map(|r| (unquote(&r[0]).to_string(), num(&r[1]), num(&r[2]))).collect();
    let code: Vec<(String, f64, f64)> = RANGES.iter().map(|&(k, a, b)| (k.to_string(), a, b)).collect();
    assert_eq!(documented, code, "docs/drive-file.md `Ranges` differs from fjm_plant::drive_file::RANGES");
}

/// A one-joint drive file of each kind, every ranged key present once.
const BASES: [&str; 3] = [
    "[defaults]\nkind = \"motor\"\ninput = \"torque\"\nrotor_inertia = 2e-5\ngear_ratio = 100.0\nstiffness = 2000.0\nmotor_damping = 2e-5\nlink_damping = 0.05\ninput_limit = 10.0\n",
    "[defaults]\nkind = \"motor\"\ninput = \"voltage\"\nrotor_inertia = 2e-5\ngear_ratio = 100.0\nstiffness = 2000.0\nmotor_damping = 2e-5\ntorque_constant = 0.01\nback_emf_constant = 0.01\nresistance = 2.0\n",
    "[defaults]\nkind = \"lumped\"\ninput = \"voltage\"\ninertia = 0.002\ndamping = 0.07\nstiffness = 1.2\ninput_gain = 0.1\nback_emf_damping = 0.01\n",
];

fn with(key: &str, value: f64) -> Option<String> {
    let base = BASES.iter().find(|b| b.lines().any(|l| l.starts_with(&format!("{key} = "))))?;
    Some(
        base.lines()
            .map(|l| if l.starts_with(&format!("{key} = ")) { format!("{key} = {value:e}") } else { l.to_string() })
            .collect::<Vec<_>>()
            .join("\n"),
    )
}

#[test]
fn the_drive_ranges_behave_as_documented() {
    let joints = ["j1".to_string()];
    for row in table(&doc("drive-file.md"), "drive") {
        let (key, min, max) = (unquote(&row[0]), num(&row[1]), num(&row[2]));
        for base in BASES {
            parse_drive_file(base, &joints, &[]).unwrap_or_else(|e| panic!("base file refused: {e}\n{base}"));
        }
        for ok in [min, max] {
            let text = with(key, ok).unwrap_or_else(|| panic!("no base file has `{key}`"));
            parse_drive_file(&text, &joints, &[]).unwrap_or_else(|e| panic!("{key} = {ok:e} (an end of its range) refused: {e}"));
        }
        for bad in [min / 10.0, max * 10.0] {
            let text = with(key, bad).unwrap();
            match parse_drive_file(&text, &joints, &[]) {
                Err(e @ DriveError::OutOfRange { .. }) => {
                    let m = e.to_string();
                    assert!(m.contains(key) && !m.contains('\n'), "{m}");
                }
                other => panic!("{key} = {bad:e}: expected OutOfRange, got {other:?}"),
            }
        }
    }
}

#[test]
fn the_scenario_limits_are_the_codes() {
    let rows = table(&doc("scenario-format.md"), "scenario");
    assert_eq!(rows.len(), 4);
    for r in rows {
        let (value, place) = (num(&r[1]), unquote(&r[2]));
        let code = match place {
            "fjm_sim::scenario::MAX_MAGNITUDE" => fjm::sim::scenario::MAX_MAGNITUDE,
            "fjm_sim::scenario::MAX_PLANT_STEPS" => fjm::sim::scenario::MAX_PLANT_STEPS,
            "fjm_control::KAPPA_MAX" => fjm::control::KAPPA_MAX,
            "fjm_sim::sweep::MAX_POINTS" => fjm::sim::sweep::MAX_POINTS as f64,
            other => panic!("docs/scenario-format.md names `{other}`, which this test does not know"),
        };
        assert_eq!(value, code, "{place}: the doc says {value:e}, the code has {code:e}");
    }
}

#[test]
fn the_flag_ranges_behave_as_documented() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/planar2/planar2.urdf").display().to_string();
    let drives = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/planar2/planar2.drives.toml").display().to_string();
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/planar2_tracking.toml").display().to_string();
    let rows = table(&doc("scenario-format.md"), "flags");
    assert_eq!(rows.len(), 6);
    for r in rows {
        let flag_cell = unquote(r[0].split(" [").next().unwrap().split(" (").next().unwrap());
        let mut words = flag_cell.split_whitespace();
        let (command, flag) = (words.nth(1).unwrap().to_string(), words.next().unwrap().to_string());
        let (min, max) = (num(&r[1]), num(&r[2]));
        // Arguments that end the command right after the flags are parsed, without long work:
        // `Some(needle)` is what the error of a good value names instead.
        let (base, ends): (Vec<String>, Option<&str>) = match command.as_str() {
            "analyze" => (vec![urdf.clone(), "--drives".into(), drives.clone()], None),
            "check" => (vec![urdf.clone()], None),
            "run" => (vec![scenario.clone(), "--out".into(), "/dev/null/x".into()], Some("--out")),
            "bench" => (vec!["/nonexistent.urdf".into()], Some("cannot read")),
            other => panic!("the flag table names `fjm {other}`, which this test does not know"),
        };
        let go = |v: f64| {
            let mut a = vec![command.clone()];
            a.extend(base.iter().cloned());
            a.push(format!("{flag}={v}"));
            fjm(&a.iter().map(String::as_str).collect::<Vec<_>>())
        };
        for ok in [min, max] {
            let o = go(ok);
            match ends {
                None => assert_eq!(o.status.code(), Some(0), "{command} {flag}={ok}: {}", stderr(&o)),
                // Past the flag: the error is another one (the `--out`, the file, the budget).
                Some(n) => {
                    let e = stderr(&o);
                    assert!(!e.contains("invalid value") && (e.contains(n) || e.contains("work budget")), "{command} {flag}={ok}: {e}");
                }
            }
        }
        for bad in [min / 10.0, max * 10.0] {
            let o = go(bad);
            assert_eq!(o.status.code(), Some(2), "{command} {flag}={bad}");
            assert!(stderr(&o).contains(&flag) && stderr(&o).lines().count() == 1, "{command} {flag}={bad}: {}", stderr(&o));
        }
    }
}
