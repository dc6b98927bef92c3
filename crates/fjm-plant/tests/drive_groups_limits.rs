//! Drive files: input limits from the URDF effort, `[groups.G]` tables, the placeholder gear
//! ratio warning (docs/drive-file.md).

use fjm_plant::{glob_match, parse_drive_file, parse_drive_file_report, DriveError, DriveHint, LimitSource, Scope};

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn hint(joint: &str, gear_ratio: Option<f64>, effort: Option<f64>) -> DriveHint {
    DriveHint { joint: joint.into(), rotor_inertia: None, gear_ratio, effort }
}

const MOTOR: &str = "[defaults]\nrotor_inertia = 2e-5\ngear_ratio = 100.0\nstiffness = 2000.0\nmotor_damping = 2e-5\n";

// ---- input limits from the URDF effort

#[test]
fn motor_torque_limit_is_effort_over_n() {
    let joints = names(&["a", "b", "c"]);
    let hints = [hint("a", None, Some(87.0)), hint("b", None, None), hint("c", None, Some(12.0))];
    let text = format!("{MOTOR}[joints.c]\ninput_limit = 0.05\n");
    let r = parse_drive_file_report(&text, &joints, &hints).unwrap();
    assert_eq!(r.drives[0].input_limit, Some(0.87));
    assert_eq!(r.limit_sources[0], LimitSource::UrdfEffort { effort: 87.0 });
    assert_eq!(r.drives[1].input_limit, None, "no effort: no limit");
    assert_eq!(r.limit_sources[1], LimitSource::Unlimited);
    assert_eq!(r.drives[2].input_limit, Some(0.05), "the file wins");
    assert_eq!(r.limit_sources[2], LimitSource::File(Scope::Joint("c".into())));
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    // The plain API gives the same drives.
    assert_eq!(parse_drive_file(&text, &joints, &hints).unwrap(), r.drives);
}

#[test]
fn voltage_and_lumped_limits_go_through_the_gain() {
    let joints = names(&["mv", "lt", "lv", "le"]);
    let text = r#"
        [joints.mv]
        input = "voltage"
        rotor_inertia = 1e-5
        gear_ratio = 50.0
        stiffness = 100.0
        motor_damping = 0.0
        torque_constant = 0.05
        back_emf_constant = 0.05
        resistance = 2.0
        motor_efficiency = 0.8
        gear_efficiency = 0.9
        [joints.lt]
        kind = "lumped"
        input = "torque"
        inertia = 0.01
        damping = 0.1
        stiffness = 10.0
        [joints.lv]
        kind = "lumped"
        input = "voltage"
        inertia = 0.01
        damping = 0.1
        stiffness = 10.0
        input_gain = 0.25
        [joints.le]
        kind = "lumped"
        input = "voltage"
        inertia = 0.01
        damping = 0.1
        stiffness = 10.0
        gear_ratio = 70.0
        torque_constant = 0.00767
        back_emf_constant = 0.00767
        resistance = 2.4
        motor_efficiency = 0.84
        gear_efficiency = 0.89
    "#;
    let hints = [hint("mv", None, Some(10.0)), hint("lt", None, Some(3.0)), hint("lv", None, Some(2.0)), hint("le", None, Some(10.0))];
    let r = parse_drive_file_report(text, &joints, &hints).unwrap();
    let l: Vec<f64> = r.drives.iter().map(|d| d.input_limit.unwrap()).collect();
    // effort / (N ηg ηm Km / Rm) = 10 / (50 · 0.9 · 0.8 · 0.05 / 2)
    let want_mv = 10.0 / (50.0 * 0.9 * 0.8 * 0.05 / 2.0);
    assert!((l[0] - want_mv).abs() < 1e-12 * want_mv, "{} vs {want_mv}", l[0]);
    assert_eq!(l[1], 3.0, "lumped torque: the effort itself");
    assert!((l[2] - 8.0).abs() < 1e-12, "lumped voltage: effort / K1 = 2 / 0.25, got {}", l[2]);
    let k1 = 0.89 * 70.0 * 0.84 * 0.00767 / 2.4;
    assert!((l[3] - 10.0 / k1).abs() < 1e-9, "{} vs {}", l[3], 10.0 / k1);
    assert!(r.limit_sources.iter().all(|s| matches!(s, LimitSource::UrdfEffort { .. })));
}

#[test]
fn input_limit_none_turns_the_urdf_limit_off() {
    let joints = names(&["a", "b"]);
    let hints = [hint("a", None, Some(87.0)), hint("b", None, Some(87.0))];
    let text = format!("{MOTOR}input_limit = \"none\"\n[joints.b]\ninput_limit = 0.3\n");
    let r = parse_drive_file_report(&text, &joints, &hints).unwrap();
    assert_eq!(r.drives[0].input_limit, None);
    assert_eq!(r.limit_sources[0], LimitSource::Disabled(Scope::Defaults));
    assert_eq!(r.limit_sources[0].to_string(), "off in [defaults]");
    assert_eq!(r.drives[1].input_limit, Some(0.3));

    let text = format!("{MOTOR}[joints.a]\ninput_limit = \"none\"\n");
    let r = parse_drive_file_report(&text, &joints, &hints).unwrap();
    assert_eq!(r.drives[0].input_limit, None);
    assert_eq!(r.drives[1].input_limit, Some(0.87));
}

#[test]
fn input_limit_other_strings_are_refused() {
    let e = parse_drive_file(&format!("{MOTOR}input_limit = \"off\"\n"), &names(&["a"]), &[]).unwrap_err();
    assert!(matches!(&e, DriveError::WrongType { key, .. } if key == "input_limit"), "{e:?}");
    assert!(e.to_string().contains("\"none\"") && e.to_string().contains("line 6"), "{e}");
    // A non-positive limit stays an error.
    let e = parse_drive_file(&format!("{MOTOR}input_limit = 0\n"), &names(&["a"]), &[]).unwrap_err();
    assert!(matches!(&e, DriveError::NonPositive { key, .. } if key == "input_limit"), "{e:?}");
}

// ---- groups

fn arm() -> Vec<String> {
    names(&["shoulder_pan", "shoulder_lift", "elbow", "l_wrist_1", "r_wrist_2", "gripper"])
}

#[test]
fn glob_patterns() {
    assert!(glob_match("*_wrist_*", "l_wrist_1"));
    assert!(!glob_match("*_wrist_*", "wrist_1"));
    assert!(glob_match("shoulder_*", "shoulder_"));
    assert!(glob_match("?_wrist_?", "r_wrist_2"));
    assert!(!glob_match("?_wrist_?", "r_wrist_22"));
    assert!(glob_match("*", ""));
    assert!(glob_match("a*b*c", "aXXbYYbc"));
    assert!(!glob_match("a*b*c", "aXXbYYbd"));
    assert!(glob_match("gripper", "gripper"));
    assert!(!glob_match("gripper", "gripper2"));
    assert!(glob_match("**x", "x"));
}

#[test]
fn groups_sit_between_defaults_and_joints_later_wins() {
    // [defaults] without stiffness: a default that every joint overrides is an error.
    let text = "[defaults]\nrotor_inertia = 2e-5\ngear_ratio = 100.0\nmotor_damping = 2e-5\n
[groups.all]
joints = [\"*\"]
stiffness = 3000.0

[groups.wrist]
joints = [\"*_wrist_*\", \"gripper\"]
stiffness = 500.0
rotor_inertia = 1e-6

[groups.last_wrist]
joints = [\"r_wrist_?\"]
stiffness = 400.0

[joints.gripper]
stiffness = 50.0
"
    .to_string();
    let d = parse_drive_file(&text, &arm(), &[]).unwrap();
    let ks: Vec<f64> = d.iter().map(|d| d.stiffness).collect();
    assert_eq!(ks, [3000.0, 3000.0, 3000.0, 500.0, 400.0, 50.0]);
    let j: Vec<f64> = d.iter().map(|d| d.rotor_inertia).collect();
    assert_eq!(j, [2e-5, 2e-5, 2e-5, 1e-6, 1e-6, 1e-6]);

    // A default that groups override for every joint applies to none: refused, as for joint tables.
    let e = parse_drive_file(&format!("{MOTOR}[groups.all]\njoints = [\"*\"]\nstiffness = 1.0\n"), &arm(), &[]).unwrap_err();
    assert!(matches!(&e, DriveError::UnusedDefault { key, .. } if key == "stiffness"), "{e:?}");

    // File order decides, not the group's name: the same groups in the other order.
    let swapped = format!("{MOTOR}[groups.b]\njoints = [\"elbow\"]\nstiffness = 1.0\n[groups.a]\njoints = [\"elbow\"]\nstiffness = 2.0\n");
    assert_eq!(parse_drive_file(&swapped, &arm(), &[]).unwrap()[2].stiffness, 2.0);
}

#[test]
fn groups_set_kind_and_input_limits() {
    let text = "[defaults]\nstiffness = 100.0\nrotor_inertia = 1e-5\ngear_ratio = 10.0\nmotor_damping = 0.0\n\
                [groups.grip]\njoints = [\"gripper\"]\nkind = \"lumped\"\ninput = \"torque\"\ninertia = 0.01\ndamping = 0.1\n\
                [groups.limited]\njoints = [\"shoulder_*\"]\ninput_limit = 2.5\n[groups.free]\njoints = [\"elbow\"]\ninput_limit = \"none\"\n";
    let hints: Vec<DriveHint> = arm().iter().map(|j| hint(j, None, Some(30.0))).collect();
    let r = parse_drive_file_report(text, &arm(), &hints).unwrap();
    assert_eq!(r.drives[5].kind, fjm_plant::DriveKind::Lumped);
    assert_eq!(r.drives[5].input_limit, Some(30.0), "lumped torque: the effort");
    assert_eq!(r.drives[0].input_limit, Some(2.5));
    assert_eq!(r.limit_sources[0], LimitSource::File(Scope::Group("limited".into())));
    assert_eq!(r.limit_sources[0].to_string(), "[groups.limited]");
    assert_eq!(r.drives[2].input_limit, None);
    assert_eq!(r.limit_sources[2], LimitSource::Disabled(Scope::Group("free".into())));
    assert_eq!(r.drives[3].input_limit, Some(3.0), "effort / N");
}

#[test]
fn a_pattern_matching_no_joint_is_an_error_naming_it() {
    let text = format!("{MOTOR}[groups.wrist]\njoints = [\"*_wrist_*\", \"*_writs_*\"]\nstiffness = 1.0\n");
    let e = parse_drive_file(&text, &arm(), &[]).unwrap_err();
    assert!(matches!(&e, DriveError::GroupPattern { group, pattern, .. } if group == "wrist" && pattern == "*_writs_*"), "{e:?}");
    let m = e.to_string();
    assert!(m.contains("[groups.wrist]") && m.contains("`*_writs_*`") && m.contains("line 7") && m.contains("l_wrist_1"), "{m}");

    // An exact name that is not a movable joint, with a suggestion.
    let e = parse_drive_file(&format!("{MOTOR}[groups.g]\njoints = [\"elbw\"]\n"), &arm(), &[]).unwrap_err();
    assert!(e.to_string().contains("did you mean `elbow`?"), "{e}");
}

#[test]
fn group_tables_are_strict() {
    let bad = |g: &str| parse_drive_file(&format!("{MOTOR}{g}"), &arm(), &[]).unwrap_err();
    let e = bad("[groups.g]\nstiffness = 1.0\n");
    assert!(matches!(&e, DriveError::GroupJoints { group, .. } if group == "g") && e.to_string().contains("missing"), "{e}");
    let e = bad("[groups.g]\njoints = \"elbow\"\n");
    assert!(matches!(&e, DriveError::GroupJoints { .. }) && e.to_string().contains("array of strings"), "{e}");
    let e = bad("[groups.g]\njoints = []\n");
    assert!(matches!(&e, DriveError::GroupJoints { .. }) && e.to_string().contains("at least one"), "{e}");
    let e = bad("[groups.g]\njoints = [\"elbow\", 3]\n");
    assert!(matches!(&e, DriveError::GroupJoints { .. }) && e.to_string().contains("integer 3"), "{e}");
    let e = bad("[groups.g]\njoints = [\"elbow\"]\nstifness = 1.0\n");
    assert!(
        matches!(&e, DriveError::UnknownKey { scope: Scope::Group(g), suggestion: Some(s), .. } if g == "g" && s == "stiffness"),
        "{e:?}"
    );
    let e = bad("[groups.g]\njoints = [\"elbow\"]\nstiffness = -1.0\n");
    assert!(matches!(&e, DriveError::NonPositive { scope: Scope::Group(_), .. }), "{e:?}");
    let e = bad("[groups]\ng = 1\n");
    assert!(matches!(&e, DriveError::WrongType { .. }), "{e:?}");
    let e = parse_drive_file(&format!("groups = 1\n{MOTOR}"), &arm(), &[]).unwrap_err();
    assert!(matches!(&e, DriveError::WrongType { key, .. } if key == "groups"), "{e:?}");
    // A key that belongs to none of the group's joints (motor/torque: no resistance).
    let e = bad("[groups.g]\njoints = [\"elbow\", \"gripper\"]\nresistance = 2.0\n");
    assert!(matches!(&e, DriveError::UnusedGroupKey { group, key, .. } if group == "g" && key == "resistance"), "{e:?}");
    assert!(e.to_string().contains("`elbow`: kind = \"motor\", input = \"torque\""), "{e}");
}

// ---- the placeholder gear ratio

#[test]
fn a_urdf_gear_ratio_of_one_is_flagged() {
    let joints = names(&["a", "b", "c"]);
    let text = "[defaults]\nrotor_inertia = 2e-5\nstiffness = 2000.0\nmotor_damping = 2e-5\n[joints.c]\ngear_ratio = 1.0\n";
    let hints = [hint("a", Some(1.0), None), hint("b", Some(100.0), None), hint("c", Some(1.0), None)];
    let r = parse_drive_file_report(text, &joints, &hints).unwrap();
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    assert!(r.warnings[0].contains("joint `a`") && r.warnings[0].contains("placeholder"), "{}", r.warnings[0]);
    assert_eq!(r.drives[0].gear_ratio, Some(1.0), "still used");

    // The drive file saying gear_ratio (in [defaults]) silences it.
    let with = format!("{text}[joints.a]\ngear_ratio = 1.0\n");
    assert!(parse_drive_file_report(&with, &joints, &hints).unwrap().warnings.is_empty());
    // Lumped drives do not use the URDF ratio: no warning.
    let lumped = "[defaults]\nkind = \"lumped\"\ninput = \"torque\"\ninertia = 0.01\ndamping = 0.1\nstiffness = 10.0\n";
    assert!(parse_drive_file_report(lumped, &joints, &hints).unwrap().warnings.is_empty());
}

/// The prismatic example of docs/drive-file.md: N = 2π / lead in rad/m, the URDF effort in N.
#[test]
fn prismatic_ball_screw_example() {
    let text = r#"
[joints.gripper_slide]   # prismatic; 5 mm lead ball screw
gear_ratio = 1256.637    # N = 2π / 0.005 [rad/m]
rotor_inertia = 3e-6     # J [kg·m²], motor side
stiffness = 2.0e5        # Ks [N/m]
motor_damping = 1e-6     # B [N·m·s/rad], motor side
link_damping = 5.0       #   [N·s/m], link side
"#;
    let r = parse_drive_file_report(text, &names(&["gripper_slide"]), &[hint("gripper_slide", None, Some(100.0))]).unwrap();
    let d = &r.drives[0];
    assert!((d.reduction - 0.005 / (2.0 * std::f64::consts::PI)).abs() < 1e-9, "r = lead / 2π in m/rad");
    let l = d.input_limit.unwrap();
    assert!((l - 100.0 / 1256.637).abs() < 1e-12 && (l - 0.0796).abs() < 1e-4, "{l}");
}

/// The groups example of docs/drive-file.md.
#[test]
fn groups_doc_example() {
    let text = format!(
        "{MOTOR}{}",
        r#"
[groups.arm]
joints = ["*_shoulder_*", "*_elbow_*"]
rotor_inertia = 1e-4
stiffness = 5.7e4

[groups.wrist]          # later in the file: wins over `arm` where both match
joints = ["*_wrist_?", "gripper"]
rotor_inertia = 1.3e-5
stiffness = 7.1e3
"#
    );
    let joints = names(&["l_shoulder_pan", "l_elbow_wrist_1", "l_wrist_2", "gripper", "head"]);
    let d = parse_drive_file(&text, &joints, &[]).unwrap();
    let ks: Vec<f64> = d.iter().map(|d| d.stiffness).collect();
    assert_eq!(ks, [5.7e4, 7.1e3, 7.1e3, 7.1e3, 2000.0], "l_elbow_wrist_1 is in both groups: the later wins");
}
