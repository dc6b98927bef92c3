//! Every numeric flag of every subcommand, against the same family of bad values: NaN, ±inf,
//! huge, subnormal, not a number, empty, a 4,000-digit number, and the flag's own range. Each
//! is refused before any work with exit 2 and one short line naming the flag; the same
//! command with a good value gets past the flag (so the family tests the flag, not a broken
//! command line). The flags are read from `fjm <subcommand> --help`: a new flag that takes a
//! value must be listed here, as numeric (with its cases) or as not numeric.

use std::path::Path;

use fjm_testkit::cli::{arg, assert_bad_input, fjm, scratch, stderr};

const SUBCOMMANDS: [&str; 9] = ["check", "dynamics", "plant", "analyze", "bench", "run", "compare", "sweep", "merge"];

/// Flags that take a value which is not a number (paths, names, modes).
const NOT_NUMERIC: [&str; 8] =
    ["--out", "--drives", "--mesh-path", "--srdf", "--disable-pair", "--mimic", "--controllers", "--dump-states"];

fn repo(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p).display().to_string()
}

/// How a flag's value is shaped.
#[derive(Clone, Copy)]
enum Shape {
    /// One real number.
    Real,
    /// A comma-separated vector; the bad value goes in second place.
    Vector,
    /// A whole number.
    Count,
    /// `i/N`.
    Shard,
    /// `PATH=values`.
    Param,
}

/// One numeric flag: its subcommand's other arguments, a good value, how the command ends
/// with the good value (`None`: exit 0; `Some(needle)`: exit 2 naming something else, used
/// where a good value would start a long run), and range cases of its own.
struct Flag {
    command: &'static str,
    flag: &'static str,
    shape: Shape,
    base: Vec<String>,
    good: &'static str,
    good_ends: Option<&'static str>,
    out_of_range: &'static [&'static str],
}

fn flags() -> Vec<Flag> {
    let urdf = repo("robots/planar2/planar2.urdf");
    let drives = repo("robots/planar2/planar2.drives.toml");
    let scenario = repo("scenarios/planar2_tracking.toml");
    let robot = || vec![urdf.clone(), "--drives".to_string(), drives.clone()];
    let plant = || {
        let mut v = robot();
        v.extend(["--x", "0,0,0,0,0,0,0,0", "--u", "0,0"].map(String::from));
        v
    };
    let dynamics = || vec![urdf.clone(), "--q".to_string(), "0.1,0.2".to_string()];
    // run, compare and sweep with a good value stop at the unwritable --out, after every flag
    // was parsed and before anything runs.
    let scen = |extra: &[&str]| {
        let mut v = vec![scenario.clone(), "--out".to_string(), "/dev/null/x".to_string()];
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let sweep = || scen(&["--param", "controller.mu=0.8"]);
    let f = |command, flag, shape, base: Vec<String>, good, out_of_range| Flag {
        command,
        flag,
        shape,
        base,
        good,
        good_ends: None,
        out_of_range,
    };
    let out = |mut fl: Flag| {
        fl.good_ends = Some("--out");
        fl
    };
    vec![
        f("plant", "--x", Shape::Vector, robot().into_iter().chain(["--u".into(), "0,0".into()]).collect(), "0,0,0,0,0,0,0,0", &["0,0,0"]),
        f(
            "plant",
            "--u",
            Shape::Vector,
            robot().into_iter().chain(["--x".into(), "0,0,0,0,0,0,0,0".into()]).collect(),
            "0.5,0",
            &["1,2,3"],
        ),
        f("plant", "--t", Shape::Real, plant(), "1.5", &[]),
        f("dynamics", "--q", Shape::Vector, vec![urdf.clone()], "0.1,0.2", &["0.1"]),
        f("dynamics", "--v", Shape::Vector, dynamics(), "0.1,0.2", &["0.1,0.2,0.3"]),
        f("dynamics", "--a", Shape::Vector, dynamics(), "0.1,0.2", &["1"]),
        f("dynamics", "--tau", Shape::Vector, dynamics(), "0.1,0.2", &["1"]),
        f("check", "--q", Shape::Vector, vec![urdf.clone()], "0.1,0.2", &["0.1"]),
        f("check", "--inertia-from-geometry", Shape::Real, vec![urdf.clone()], "1000", &["0", "-1000", "1e-6", "2e5"]),
        f("analyze", "--q", Shape::Vector, robot(), "0.1,0.2", &["0.1"]),
        f("analyze", "--kappa", Shape::Real, robot(), "3", &["0", "-1", "1.5e6"]),
        f("analyze", "--pole-limit", Shape::Real, robot(), "0.5", &["0", "-0.4"]),
        f("analyze", "--control-rate", Shape::Real, robot(), "1000", &["0", "-5", "1e-300", "2e9"]),
        f("bench", "--states", Shape::Count, vec![urdf.clone(), "--batches".into(), "1".into()], "2", &["0", "2000000"]),
        f("bench", "--rounds", Shape::Count, vec![urdf.clone(), "--states".into(), "2".into()], "1", &["0", "200000"]),
        f(
            "bench",
            "--chunk",
            Shape::Count,
            vec![urdf.clone(), "--states".into(), "2".into(), "--rounds".into(), "1".into()],
            "1",
            &["0", "2000000"],
        ),
        f("bench", "--seed", Shape::Count, vec![urdf.clone(), "--states".into(), "2".into(), "--batches".into(), "1".into()], "7", &[]),
        out(f("run", "--max-steps", Shape::Count, scen(&[]), "2e9", &["0", "0.5", "1.5", "1e20"])),
        out(f("compare", "--max-steps", Shape::Count, scen(&[]), "2e9", &["0", "1e16"])),
        out(f("sweep", "--max-steps", Shape::Count, sweep(), "2e9", &["0", "1e16"])),
        out(f("sweep", "--samples", Shape::Count, scen(&["--param", "controller.mu=0.5..1"]), "3", &["0", "100000000"])),
        out(f("sweep", "--seed", Shape::Count, scen(&["--param", "controller.mu=0.5..1", "--samples", "2"]), "3", &[])),
        out(f("sweep", "--shard", Shape::Shard, sweep(), "0/2", &["2/2", "1/0", "1", "/", "-1/2", "1/2/3"])),
        out(f(
            "sweep",
            "--param",
            Shape::Param,
            scen(&[]),
            "controller.mu=0.5,0.8",
            &["controller.mu=2..1", "controller.mu=", "controller.mu", "=1"],
        )),
    ]
}

/// The bad values every numeric flag refuses (for a vector, as its second element).
fn bad_reals() -> Vec<String> {
    let mut v: Vec<String> =
        ["nan", "NaN", "inf", "-inf", "infinity", "1e300", "-1e13", "5e-324", "1e-310", "abc", "0x10", "1..2"].map(String::from).to_vec();
    v.push("9".repeat(4000));
    v.push(format!("-{}", "9".repeat(4000)));
    v
}

fn bad_counts() -> Vec<String> {
    let mut v: Vec<String> = ["nan", "inf", "-1", "abc", "1e400", "99999999999999999999999"].map(String::from).to_vec();
    v.push("9".repeat(4000));
    v
}

/// The bad values of one flag, with the value as passed.
fn cases(f: &Flag) -> Vec<String> {
    let mut v: Vec<String> = match f.shape {
        Shape::Real => {
            let mut v = bad_reals();
            v.push(String::new());
            v
        }
        Shape::Vector => {
            let first = f.good.split(',').next().unwrap().to_string();
            let n = f.good.split(',').count();
            let mut v: Vec<String> = bad_reals()
                .into_iter()
                .map(|b| {
                    let mut parts = vec![first.clone(); n];
                    parts[1.min(n - 1)] = b;
                    parts.join(",")
                })
                .collect();
            // Empty elements.
            v.push(format!("{first},"));
            v.push(format!(",{first}"));
            v.push(String::new());
            v
        }
        Shape::Count => {
            let mut v = bad_counts();
            if f.flag != "--max-steps" {
                v.push("1.5".into());
            }
            v
        }
        Shape::Shard => ["nan/2", "a/b", "0/inf", "0/-1"].map(String::from).to_vec(),
        Shape::Param => {
            let mut v: Vec<String> = ["nan", "inf", "-inf", "1e300", "5e-324", "1e13", "10000000000000", "nan..1", "0..inf", "0.5..1e300"]
                .map(|x| format!("controller.mu={x}"))
                .to_vec();
            v.push(format!("controller.mu=0.5,{}", "9".repeat(4000)));
            v
        }
    };
    if f.flag == "--pole-limit" {
        // `inf` means no limit (accepted: see the test below); `-inf` and NaN stay bad.
        v.retain(|x| x != "inf" && x != "infinity");
    }
    v.extend(f.out_of_range.iter().map(|s| s.to_string()));
    v
}

fn run(f: &Flag, value: &str) -> std::process::Output {
    let mut args: Vec<String> = vec![f.command.to_string()];
    args.extend(f.base.iter().cloned());
    // `--flag=value`: a value starting with `-` stays a value.
    args.push(format!("{}={value}", f.flag));
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    fjm(&a)
}

#[test]
fn every_numeric_flag_refuses_every_bad_value_with_one_line_naming_it() {
    let mut checked = 0;
    for f in flags() {
        let o = run(&f, f.good);
        match f.good_ends {
            None => assert_eq!(o.status.code(), Some(0), "{} {}={}: {}", f.command, f.flag, f.good, stderr(&o)),
            Some(needle) => {
                let line = assert_bad_input(&o, &[needle]);
                assert!(!line.contains(f.flag), "{} {}={}: the good value was refused: {line}", f.command, f.flag, f.good);
            }
        }
        for value in cases(&f) {
            let o = run(&f, &value);
            let shown = if value.len() > 60 { format!("{}…", &value[..60]) } else { value.clone() };
            assert_eq!(o.status.code(), Some(2), "{} {}={shown}: {}", f.command, f.flag, stderr(&o));
            let line = assert_bad_input(&o, &[f.flag]);
            assert!(line.len() < 300, "{} {}={shown}: the line is {} bytes long: {line}", f.command, f.flag, line.len());
            checked += 1;
        }
    }
    assert!(checked > 300, "{checked} cases");
    // `--pole-limit inf`: no limit.
    let f = flags().into_iter().find(|f| f.flag == "--pole-limit").unwrap();
    assert_eq!(run(&f, "inf").status.code(), Some(0));
}

/// Every flag with a value that `--help` lists, per subcommand.
fn value_flags(command: &str) -> Vec<String> {
    let o = fjm(&[command, "--help"]);
    assert_eq!(o.status.code(), Some(0));
    let help = String::from_utf8_lossy(&o.stdout).into_owned();
    let mut v = Vec::new();
    for line in help.lines() {
        let t = line.trim_start();
        let t = t.strip_prefix("-h, ").unwrap_or(t);
        let Some(rest) = t.strip_prefix("--") else { continue };
        let mut words = rest.split_whitespace();
        let name = words.next().unwrap_or_default();
        if words.next().is_some_and(|w| w.starts_with('<')) {
            v.push(format!("--{name}"));
        }
    }
    v
}

#[test]
fn every_flag_that_takes_a_value_is_covered() {
    let numeric: Vec<(String, String)> = flags().iter().map(|f| (f.command.to_string(), f.flag.to_string())).collect();
    let mut seen = 0;
    for c in SUBCOMMANDS {
        for flag in value_flags(c) {
            seen += 1;
            let covered = numeric.contains(&(c.to_string(), flag.clone())) || NOT_NUMERIC.contains(&flag.as_str());
            assert!(covered, "`fjm {c} {flag}` takes a value: add it to tests/cli_flags.rs (numeric cases or NOT_NUMERIC)");
        }
    }
    assert!(seen > 25, "{seen} flags read from --help");
}

#[test]
fn argument_parser_errors_are_one_line_with_a_hint() {
    for (args, needles) in [
        (vec!["run", "--forse"], vec!["unexpected argument '--forse'", "tip: a similar argument exists: '--force'", "fjm run --help"]),
        (vec!["plant"], vec!["required arguments were not provided", "--drives", "<URDF>", "fjm plant --help"]),
        (vec!["frobnicate"], vec!["unrecognized subcommand", "fjm --help"]),
        (vec!["sweep", "s.toml", "--param"], vec!["a value is required for '--param", "fjm sweep --help"]),
        (vec!["check", "a.urdf", "--mimic", "sideways"], vec!["invalid value 'sideways'", "--mimic"]),
        (vec!["bench", "a.urdf", "--states", "-1"], vec!["'-1'", "fjm bench --help"]),
        (vec!["run", "a.toml", "b.toml"], vec!["unexpected argument 'b.toml'"]),
    ] {
        let o = fjm(&args);
        let line = assert_bad_input(&o, &needles);
        assert!(line.starts_with("fjm: ") && !line.contains("error:") && !line.contains("Usage:"), "{line}");
    }
    let long = format!("--{}", "x".repeat(4000));
    let line = assert_bad_input(&fjm(&["run", &long]), &["(4004 characters)"]);
    assert!(line.len() < 300, "{line}");
    // Help and version stay as clap prints them, exit 0.
    for args in [vec!["--help"], vec!["run", "--help"], vec!["--version"]] {
        let o = fjm(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}");
        assert!(o.stderr.is_empty() && !o.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn max_steps_overrides_the_scenario_budget() {
    let scenario = repo("scenarios/planar2_tracking.toml");
    // Too small for the shipped run: refused before work, with the numbers.
    let o = fjm(&["run", &scenario, "--max-steps", "100", "--out", "/dev/null/x"]);
    assert_bad_input(&o, &["work budget of 1.000e2", "timing.duration"]);
    // The sweep applies it to every point.
    let o = fjm(&["sweep", &scenario, "--param", "controller.mu=0.5,0.8", "--max-steps", "100", "--out", "/dev/null/x"]);
    assert_bad_input(&o, &["work budget of 1.000e2"]);
    // A 1 s run at 10 kHz takes 10 000 RK4 steps; the file's own budget of 100 refuses it, the
    // flag overrides the file both ways.
    let dir = scratch("max-steps");
    let text = std::fs::read_to_string(&scenario)
        .unwrap()
        .replace("\"../robots", &format!("\"{}/robots", env!("CARGO_MANIFEST_DIR")))
        .replace("duration = 10.0", "duration = 1.0\nmax_steps = 100");
    let file = dir.join("s.toml");
    std::fs::write(&file, text).unwrap();
    let out = arg(&dir.join("out"));
    assert_bad_input(&fjm(&["run", &arg(&file), "--out", &out]), &["work budget of 1.000e2"]);
    assert_bad_input(&fjm(&["run", &arg(&file), "--out", &out, "--max-steps", "9999"]), &["1.000e4 RK4 steps", "work budget of 9.999e3"]);
    let o = fjm(&["run", &arg(&file), "--out", &out, "--max-steps", "10000", "--no-plots", "--no-report", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary = std::fs::read_to_string(dir.join("out/summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"ok\""), "{summary}");
    std::fs::remove_dir_all(&dir).ok();
}
