//! Every shipped scenario runs, and its key metrics stay where they were recorded
//! (regression test), plus the targets of the issues: the planar2 benchmark
//! (RMS of ‖q − q_d‖ over [2, 10] s ≤ 1e-5 nominal, ≤ 3e-4 disturbed, ≤ 1e-3 perturbed).
//!
//! The runs are deterministic; the band (±10 %, or ×10 for values at rounding level)
//! absorbs floating-point differences between platforms. Recorded with the release binary
//! (`scripts/summarize_runs.py`); re-record when a change is meant to move them.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use fjm::sim::{evaluate, LoadedScenario};

enum Expect {
    Ok { link_rms_after: f64, deflection_rms: f64, input_rms: f64 },
    Diverges { before: f64 },
}

#[rustfmt::skip]
const EXPECTED: &[(&str, Expect)] = &[
    ("scenarios/panda_sine_disturbed.toml", Expect::Ok { link_rms_after: 2.1078e-05, deflection_rms: 6.1337e-04, input_rms: 2.5028e-01 }),
    ("scenarios/panda_sine_nominal.toml", Expect::Ok { link_rms_after: 3.0093e-13, deflection_rms: 5.9810e-04, input_rms: 2.5844e-01 }),
    ("scenarios/panda_sine_perturbed.toml", Expect::Ok { link_rms_after: 2.3766e-04, deflection_rms: 1.0498e-03, input_rms: 2.3345e-01 }),
    ("scenarios/panda_waypoints_disturbed.toml", Expect::Ok { link_rms_after: 2.1747e-05, deflection_rms: 5.8620e-04, input_rms: 2.5176e-01 }),
    ("scenarios/panda_waypoints_perturbed.toml", Expect::Ok { link_rms_after: 2.4637e-04, deflection_rms: 1.0600e-03, input_rms: 2.3340e-01 }),
    ("scenarios/paper/rotflex_regulation.toml", Expect::Ok { link_rms_after: 2.0132e-01, deflection_rms: 1.0228e-01, input_rms: 2.0322e+00 }),
    ("scenarios/paper/rotflex_regulation_blsmc.toml", Expect::Ok { link_rms_after: 2.9431e-01, deflection_rms: 1.0405e-01, input_rms: 8.7196e-01 }),
    ("scenarios/paper/rotflex_regulation_consistent.toml", Expect::Ok { link_rms_after: 1.4378e-02, deflection_rms: 4.9762e-02, input_rms: 9.2284e-01 }),
    ("scenarios/paper/rotflex_table2_damping.toml", Expect::Ok { link_rms_after: 1.3196e-01, deflection_rms: 1.2062e-01, input_rms: 5.0816e+00 }),
    ("scenarios/paper/rotflex_table2_damping_consistent.toml", Expect::Ok { link_rms_after: 9.6402e-03, deflection_rms: 5.2057e-02, input_rms: 1.4555e+00 }),
    ("scenarios/paper/rotflex_table2_mass.toml", Expect::Ok { link_rms_after: 1.0561e-01, deflection_rms: 1.0871e-01, input_rms: 5.1500e+00 }),
    ("scenarios/paper/rotflex_table2_mass_consistent.toml", Expect::Ok { link_rms_after: 3.1385e-02, deflection_rms: 5.6504e-02, input_rms: 1.4006e+00 }),
    ("scenarios/paper/rotflex_table2_stiffness.toml", Expect::Ok { link_rms_after: 1.1023e-01, deflection_rms: 1.0518e-01, input_rms: 5.4498e+00 }),
    ("scenarios/paper/rotflex_table2_stiffness_consistent.toml", Expect::Ok { link_rms_after: 2.4445e-02, deflection_rms: 4.9796e-02, input_rms: 1.4536e+00 }),
    ("scenarios/paper/rotflex_tracking.toml", Expect::Ok { link_rms_after: 1.3188e-01, deflection_rms: 1.2119e-01, input_rms: 5.2042e+00 }),
    ("scenarios/paper/rotflex_tracking_1khz.toml", Expect::Diverges { before: 0.4 }),
    ("scenarios/paper/rotflex_tracking_consistent.toml", Expect::Ok { link_rms_after: 9.5422e-03, deflection_rms: 5.2237e-02, input_rms: 1.4526e+00 }),
    ("scenarios/paper/rotflex_tracking_saturated.toml", Expect::Ok { link_rms_after: 1.3189e-01, deflection_rms: 1.0682e-01, input_rms: 1.6147e+00 }),
    ("scenarios/paper/rotflex_tracking_smoothing.toml", Expect::Ok { link_rms_after: 1.3188e-01, deflection_rms: 1.2109e-01, input_rms: 5.1245e+00 }),
    ("scenarios/paper/rotflex_tracking_tanh.toml", Expect::Ok { link_rms_after: 1.3189e-01, deflection_rms: 1.2115e-01, input_rms: 4.9043e+00 }),
    ("scenarios/planar2_disturbed.toml", Expect::Ok { link_rms_after: 1.2927e-04, deflection_rms: 1.9830e-03, input_rms: 1.6544e-01 }),
    ("scenarios/planar2_perturbed.toml", Expect::Ok { link_rms_after: 6.4505e-04, deflection_rms: 2.8379e-03, input_rms: 1.4189e-01 }),
    ("scenarios/planar2_tracking.toml", Expect::Ok { link_rms_after: 6.7596e-12, deflection_rms: 1.9135e-03, input_rms: 1.6550e-01 }),
];

/// Issue targets, independent of what was recorded.
const TARGETS: &[(&str, f64)] =
    &[("scenarios/planar2_tracking.toml", 1e-5), ("scenarios/planar2_disturbed.toml", 3e-4), ("scenarios/planar2_perturbed.toml", 1e-3)];

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn near(what: &str, got: f64, want: f64) -> Result<(), String> {
    let ok = if want.abs() < 1e-9 { got.abs() <= 10.0 * want.abs().max(1e-15) } else { (got - want).abs() <= 0.1 * want.abs() };
    if ok {
        Ok(())
    } else {
        Err(format!("{what} = {got:.4e}, recorded {want:.4e}"))
    }
}

fn check(rel: &str, expect: &Expect) -> Result<String, String> {
    let loaded = LoadedScenario::from_path(repo().join(rel)).map_err(|e| e.to_string())?;
    let fjm::sim::Evaluation { metrics: m, divergence, wall_time_s: wall, .. } = evaluate(&loaded).map_err(|e| e.to_string())?;
    match (expect, divergence) {
        (Expect::Ok { link_rms_after, deflection_rms, input_rms }, None) => {
            let link = m.link_error.rms_after_transient.ok_or("no samples after the transient")?;
            near("link RMS after transient", link, *link_rms_after)?;
            near("deflection RMS", m.deflection_error.rms, *deflection_rms)?;
            near("input RMS", m.input_rms, *input_rms)?;
            if let Some((_, target)) = TARGETS.iter().find(|(p, _)| *p == rel) {
                if link > *target {
                    return Err(format!("link RMS over [2, 10] s {link:.3e} misses the target {target:e}"));
                }
            }
            Ok(format!("{rel}: ok, link RMS t ≥ T {link:.3e} ({wall:.1} s)"))
        }
        (Expect::Diverges { before }, Some(d)) if d.time() < *before => Ok(format!("{rel}: diverges at t = {:.4} s as recorded", d.time())),
        (Expect::Diverges { .. }, d) => Err(format!("expected divergence, got {d:?}")),
        (Expect::Ok { .. }, Some(d)) => Err(format!("diverged: {d:?}")),
    }
}

fn shipped() -> Vec<String> {
    let mut v = Vec::new();
    for dir in ["scenarios", "scenarios/paper"] {
        for e in std::fs::read_dir(repo().join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                v.push(format!("{dir}/{}", p.file_name().unwrap().to_string_lossy()));
            }
        }
    }
    v.sort();
    v
}

#[test]
fn every_shipped_scenario_has_an_expectation() {
    let listed: Vec<&str> = EXPECTED.iter().map(|(p, _)| *p).collect();
    for s in shipped() {
        assert!(listed.contains(&s.as_str()), "{s} is shipped but not exercised by this test");
    }
    for p in &listed {
        assert!(Path::new(&repo().join(p)).exists(), "{p} is listed but not shipped");
    }
}

#[test]
fn shipped_scenarios_reproduce_their_recorded_metrics() {
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some((rel, expect)) = EXPECTED.get(k) else { break };
                match check(rel, expect) {
                    Ok(msg) => println!("{msg}"),
                    Err(e) => failures.lock().unwrap().push(format!("{rel}: {e}")),
                }
            });
        }
    });
    let f = failures.into_inner().unwrap();
    assert!(f.is_empty(), "{}", f.join("\n"));
}
