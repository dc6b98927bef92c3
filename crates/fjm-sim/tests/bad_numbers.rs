//! Non-finite numbers in a reference and unbounded work are refused before anything runs,
//! naming the key (not a panic, not a run that "diverges at t = 0", not a hang).

use std::path::PathBuf;

use fjm_sim::{LoadedScenario, ScenarioError};

fn scenarios_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn planar2_with(from: &str, to: &str) -> Result<fjm_sim::Simulation, ScenarioError> {
    let text = std::fs::read_to_string(scenarios_dir().join("planar2_tracking.toml")).unwrap();
    assert!(text.contains(from), "the fixture changed: `{from}` not found");
    let text = text.replace(from, to);
    LoadedScenario::from_toml_str(&text, "planar2_variant.toml", scenarios_dir())?.build()
}

fn refused(from: &str, to: &str, key: &str, what: &str) {
    match planar2_with(from, to) {
        Err(e) => {
            let m = e.to_string();
            assert!(m.contains(key) && m.contains(what), "`{to}`: {m}");
            assert_eq!(m.lines().count(), 1, "one line: {m}");
        }
        Ok(_) => panic!("`{to}` was accepted"),
    }
}

#[test]
fn non_finite_reference_parameters_name_the_signal() {
    for (from, to, what) in [
        ("phase = 0.5", "phase = nan", "joints[1].phase"),
        ("omega = 1.3", "omega = inf", "joints[1].omega"),
        ("amplitude = 0.4", "amplitude = -inf", "joints[1].amplitude"),
        ("amplitude = 0.5", "amplitude = nan", "joints[0].amplitude"),
    ] {
        refused(from, to, "reference.trajectory", what);
    }
}

#[test]
fn absurd_rates_and_steps_are_refused_before_work() {
    refused("control_rate = 10000.0", "control_rate = 1e-300", "timing.control_rate", "longer than the run");
    refused("plant_step = 1e-4", "plant_step = 1e-15", "timing.plant_step", "RK4 steps");
    // The surface factor has a range (1e300 used to reach a NaN in the eigen solver).
    // Refused by the scenario-wide magnitude rule (≤ 1e12) before the controller's own range.
    refused("kind = \"rafsmc\"", "kind = \"rafsmc\"\nsurface = { kind = \"scaled\", kappa = 1e300 }", "surface.kappa", "out of range");
    // Within the magnitude rule, the controller's range (0, 1e6] names the key.
    refused("kind = \"rafsmc\"", "kind = \"rafsmc\"\nsurface = { kind = \"scaled\", kappa = 1e9 }", "surface.kappa", "(0, 1e6]");
    // A sane variant still builds.
    assert!(planar2_with("plant_step = 1e-4", "plant_step = 5e-5").is_ok());
}
