//! Unit tests of scenario parsing and validation.

use super::*;

const OK: &str = r#"
name = "t"
[robot]
urdf = "a.urdf"
drives = "a.drives.toml"
[reference]
kind = "consistent"
trajectory = { kind = "signals", joints = [{ kind = "sine", amplitude = 0.5, omega = 1.0 }] }
[controller]
kind = "pd"
[timing]
duration = 1.0
control_rate = 1000.0
plant_step = 5e-4
"#;

#[test]
fn a_minimal_scenario_parses_with_defaults() {
    let s = Scenario::from_toml_str(OK, "t.toml").unwrap();
    assert_eq!(s.output, OutputSpec::default());
    let c = s.timing.clock().unwrap();
    assert_eq!((c.substeps, c.intervals), (2, 1000));
}

fn err(replace: (&str, &str)) -> ScenarioError {
    Scenario::from_toml_str(&OK.replace(replace.0, replace.1), "t.toml").unwrap_err()
}

#[test]
fn an_unknown_key_is_named_with_its_line() {
    let e = err(("plant_step = 5e-4", "plant_step = 5e-4\nplant_stepp = 1"));
    assert_eq!(e.key(), "timing.plant_stepp", "{e}");
    assert_eq!(e.location().unwrap().line, 15, "{e}");
}

#[test]
fn a_wrong_type_is_named() {
    let e = err(("duration = 1.0", "duration = \"long\""));
    assert!(matches!(e, ScenarioError::WrongType { .. }), "{e}");
    assert_eq!(e.key(), "timing.duration");
    assert_eq!(e.location().unwrap().line, 12);
}

#[test]
fn a_negative_duration_is_invalid() {
    let e = err(("duration = 1.0", "duration = -1.0"));
    assert_eq!(e.key(), "timing.duration");
    assert_eq!(e.location().unwrap().line, 12, "{e}");
    assert!(e.to_string().contains("must be > 0"));
}

#[test]
fn a_plant_step_that_does_not_divide_the_period_is_invalid() {
    let e = err(("plant_step = 5e-4", "plant_step = 3e-4"));
    assert_eq!(e.key(), "timing.plant_step", "{e}");
    let e = err(("plant_step = 5e-4", "plant_step = 2e-3"));
    assert_eq!(e.key(), "timing.plant_step", "{e}");
}

#[test]
fn a_bad_controller_gain_is_named() {
    let e = err(("kind = \"pd\"", "kind = \"rafsmc\"\ngamma = 1.5"));
    assert_eq!(e.key(), "controller.gamma", "{e}");
    let e = err(("kind = \"pd\"", "kind = \"rafsmc\"\nmu = \"fast\""));
    assert_eq!(e.key(), "controller.mu", "{e}");
    let e = err(("kind = \"pd\"", "kind = \"rafsmc\"\nmuu = 1.0"));
    assert_eq!(e.key(), "controller.muu", "{e}");
    assert!(matches!(e, ScenarioError::UnknownKey { .. }));
}

#[test]
fn a_missing_table_is_named() {
    let e = err(("[controller]\nkind = \"pd\"\n", ""));
    assert_eq!(e.key(), "controller", "{e}");
    assert!(matches!(e, ScenarioError::MissingKey { .. }));
}

#[test]
fn a_bad_disturbance_term_is_named() {
    let e = Scenario::from_toml_str(
        &format!("{OK}\n[disturbances]\nlink_uncertainty = [{{ kind = \"sine\", amplitude = 1.0, omegaa = 2.0 }}]\n"),
        "t.toml",
    )
    .unwrap_err();
    assert!(e.key().starts_with("disturbances.link_uncertainty"), "{e}");
    assert!(e.to_string().contains("omegaa"), "{e}");
}

#[test]
fn a_scenario_round_trips_through_a_table() {
    let s = Scenario::from_toml_str(OK, "t.toml").unwrap();
    let back = Scenario::from_table(s.to_table(), "t").unwrap();
    assert_eq!(s, back);
}
