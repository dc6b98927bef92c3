//! The drive side file (docs/drive-file.md): good files, and one test per bad input.

use fjm_plant::{load_drive_file, parse_drive_file, DriveError, DriveHint, DriveKind, InputKind, Location, Scope};

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn planar() -> Vec<String> {
    names(&["shoulder", "elbow"])
}

/// The example of docs/drive-file.md.
const DOC_EXAMPLE: &str = r#"
# planar2.drives.toml
[defaults]              # applies to every movable joint unless a [joints.NAME] table overrides it
kind = "motor"          # "motor" (motor-side primitives, gear ratio N) or "lumped" (output side, r = 1)
input = "torque"        # "torque": U is motor torque [N·m]; "voltage": U is armature voltage [V]
rotor_inertia = 2e-5    # J   [kg·m²]   rotor (+ gear input) inertia, motor side
gear_ratio = 100.0      # N   [-]       motor turns per link turn, > 0; r = 1/N
stiffness = 2000.0      # Ks  [N·m/rad] joint spring, link side
motor_damping = 2e-5    # B   [N·m·s/rad] viscous friction, motor side
link_damping = 0.05     #     [N·m·s/rad] viscous friction, link side (optional, default 0)
input_limit = 0.5       #     |U_i| ≤ input_limit, in the unit of `input` (optional, default none)

[joints.elbow]          # per-joint overrides; the name must be a movable joint of the URDF
stiffness = 1500.0
"#;

fn err(text: &str) -> DriveError {
    parse_drive_file(text, &planar(), &[]).expect_err("the file must be rejected")
}

const BASE: &str = "[defaults]\nrotor_inertia = 2e-5\ngear_ratio = 100.0\nstiffness = 2000.0\nmotor_damping = 2e-5\n";

// ---- good files

#[test]
fn doc_example_parses() {
    let d = parse_drive_file(DOC_EXAMPLE, &planar(), &[]).unwrap();
    assert_eq!(d.len(), 2);
    assert_eq!(d[0].stiffness, 2000.0);
    assert_eq!(d[1].stiffness, 1500.0);
    for d in &d {
        assert_eq!(d.kind, DriveKind::Motor);
        assert_eq!(d.input, InputKind::Torque);
        assert_eq!(d.rotor_inertia, 2e-5);
        assert_eq!(d.reduction, 0.01);
        assert_eq!(d.gear_ratio, Some(100.0));
        assert_eq!(d.motor_damping, 2e-5);
        assert_eq!(d.back_emf_damping, 0.0);
        assert_eq!(d.input_gain, 1.0);
        assert_eq!(d.link_damping, 0.05);
        assert_eq!(d.input_limit, Some(0.5));
    }
}

#[test]
fn defaults_optional_keys() {
    let d = parse_drive_file(BASE, &planar(), &[]).unwrap();
    assert_eq!(d[0].link_damping, 0.0);
    assert_eq!(d[0].input_limit, None);
    assert_eq!(d[0].input, InputKind::Torque);
}

#[test]
fn motor_voltage_drive_computes_gain_and_emf() {
    let text =
        format!("{BASE}input = \"voltage\"\ntorque_constant = 0.05\nback_emf_constant = 0.04\nresistance = 2.0\nmotor_efficiency = 0.9\n");
    let d = parse_drive_file(&text, &planar(), &[]).unwrap();
    // k_u = ηm ηg Km / Rm, b_emf = ηm ηg Km Kb / Rm
    assert!((d[0].input_gain - 0.9 * 0.05 / 2.0).abs() < 1e-15);
    assert!((d[0].back_emf_damping - 0.9 * 0.05 * 0.04 / 2.0).abs() < 1e-15);
    assert_eq!(d[0].reduction, 0.01);
    assert_eq!(d[0].electrics.unwrap().gear_efficiency, 1.0);
}

#[test]
fn lumped_voltage_drive_with_direct_gain() {
    let text = "[defaults]\nkind = \"lumped\"\ninput = \"voltage\"\ninertia = 0.0023\ndamping = 0.07\nstiffness = 1.2485\ninput_gain = 0.167\nback_emf_damping = 0.09\n";
    let d = parse_drive_file(text, &names(&["arm_joint"]), &[]).unwrap();
    assert_eq!((d[0].input_gain, d[0].back_emf_damping, d[0].reduction, d[0].rotor_inertia), (0.167, 0.09, 1.0, 0.0023));
    assert_eq!(d[0].electrics, None);
}

#[test]
fn lumped_torque_drive() {
    let text = "[defaults]\nkind = \"lumped\"\ninput = \"torque\"\ninertia = 0.0023\ndamping = 0.07\nstiffness = 1.2485\n";
    let d = parse_drive_file(text, &names(&["arm_joint"]), &[]).unwrap();
    assert_eq!((d[0].input_gain, d[0].back_emf_damping, d[0].reduction), (1.0, 0.0, 1.0));
}

#[test]
fn joint_table_may_switch_kind() {
    // The motor-only defaults (rotor_inertia, gear_ratio, motor_damping) skip the lumped joint.
    let text = format!("{BASE}[joints.elbow]\nkind = \"lumped\"\ninput = \"torque\"\ninertia = 0.2\ndamping = 0.1\n");
    let d = parse_drive_file(&text, &planar(), &[]).unwrap();
    assert_eq!(d[0].kind, DriveKind::Motor);
    assert_eq!(d[1].kind, DriveKind::Lumped);
    assert_eq!((d[1].rotor_inertia, d[1].motor_damping, d[1].reduction, d[1].stiffness), (0.2, 0.1, 1.0, 2000.0));
}

#[test]
fn urdf_hints_fill_in_and_the_side_file_wins() {
    let text = "[defaults]\nstiffness = 2000.0\nmotor_damping = 0.0\n[joints.elbow]\ngear_ratio = 50\n";
    let hints = vec![
        DriveHint { joint: "shoulder".into(), rotor_inertia: Some(3e-5), gear_ratio: Some(120.0), effort: None },
        DriveHint { joint: "elbow".into(), rotor_inertia: Some(1e-5), gear_ratio: Some(80.0), effort: None },
        DriveHint { joint: "tool_joint".into(), rotor_inertia: Some(-1.0), gear_ratio: None, effort: None }, // not movable: ignored
    ];
    let d = parse_drive_file(text, &planar(), &hints).unwrap();
    assert_eq!((d[0].rotor_inertia, d[0].gear_ratio), (3e-5, Some(120.0)));
    assert_eq!((d[1].rotor_inertia, d[1].gear_ratio), (1e-5, Some(50.0)));
    // [defaults] wins over a hint too.
    let text = "[defaults]\nstiffness = 2000.0\nmotor_damping = 0.0\ngear_ratio = 10\nrotor_inertia = 1e-4\n";
    let d = parse_drive_file(text, &planar(), &hints).unwrap();
    assert_eq!((d[0].rotor_inertia, d[0].reduction), (1e-4, 0.1));
}

#[test]
fn robot_drive_files_in_the_repository_parse() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let cases: [(&str, Vec<String>); 4] = [
        ("planar2/planar2.drives.toml", planar()),
        ("rotflex/rotflex.drives.toml", names(&["arm_joint"])),
        ("panda/panda.drives.toml", (1..=7).map(|i| format!("panda_joint{i}")).collect()),
        (
            "ur5/ur5.drives.toml",
            names(&["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]),
        ),
    ];
    for (file, joints) in cases {
        let path = root.join(file);
        if !path.exists() {
            continue;
        }
        let d = load_drive_file(&path, &joints, &[]).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(d.len(), joints.len());
    }
}

// ---- one test per bad input

#[test]
fn unknown_joint_name() {
    let e = err(&format!("{BASE}[joints.elbw]\nstiffness = 1.0\n"));
    let DriveError::UnknownJoint { ref joint, ref suggestion, location, .. } = e else { panic!("{e:?}") };
    assert_eq!(joint, "elbw");
    assert_eq!(suggestion.as_deref(), Some("elbow"));
    assert_eq!(location.unwrap().line, 6); // the [joints.elbw] header
    let msg = e.to_string();
    assert!(msg.contains("unknown joint `elbw`") && msg.contains("did you mean `elbow`") && msg.contains("shoulder, elbow"), "{msg}");
}

fn followers() -> Vec<fjm_plant::MimicFollower> {
    vec![fjm_plant::MimicFollower { joint: "finger2".into(), leader: "elbow".into() }]
}

#[test]
fn a_table_for_a_mimic_follower_is_refused_naming_it_and_its_leader() {
    let text = format!("{BASE}[joints.finger2]\nstiffness = 1.0\n");
    let e = fjm_plant::parse_drive_file_with_mimics(&text, &planar(), &[], &followers()).unwrap_err();
    let DriveError::MimicJoint { ref joint, ref leader, location, .. } = e else { panic!("{e:?}") };
    assert_eq!((joint.as_str(), leader.as_str()), ("finger2", "elbow"));
    assert_eq!(location.unwrap().line, 6);
    let msg = e.to_string();
    assert!(msg.contains("[joints.finger2]") && msg.contains("mimics `elbow`") && msg.contains("independent"), "{msg}");
    // Named exactly in a group: refused too; a pattern matches only the independent joints.
    let text = format!("{BASE}[groups.g]\njoints = [\"shoulder\", \"finger2\"]\nstiffness = 1.0\n");
    let e = fjm_plant::parse_drive_file_with_mimics(&text, &planar(), &[], &followers()).unwrap_err();
    assert!(matches!(&e, DriveError::MimicJoint { table, .. } if table == "[groups.g]"), "{e:?}");
    let text = format!("{BASE}[groups.g]\njoints = [\"*\"]\nlink_damping = 0.1\n");
    let r = fjm_plant::parse_drive_file_with_mimics(&text, &planar(), &[], &followers()).unwrap();
    assert_eq!(r.drives.len(), 2);
}

#[test]
fn movable_joint_without_complete_drive() {
    let e = err("[joints.shoulder]\nrotor_inertia = 1e-5\ngear_ratio = 100\nstiffness = 10\nmotor_damping = 0\n");
    let DriveError::Incomplete { ref joint, ref missing, kind, input } = e else { panic!("{e:?}") };
    assert_eq!(joint, "elbow");
    assert_eq!((kind, input), (DriveKind::Motor, Some(InputKind::Torque)));
    assert_eq!(missing, &["stiffness", "rotor_inertia", "gear_ratio", "motor_damping"]);
    assert!(e.to_string().contains("joint `elbow`: incomplete drive"), "{e}");
}

#[test]
fn lumped_drive_without_input() {
    let e = parse_drive_file("[defaults]\nkind = \"lumped\"\ninertia = 1\ndamping = 0\nstiffness = 1\n", &names(&["arm_joint"]), &[])
        .unwrap_err();
    assert!(matches!(e, DriveError::Incomplete { input: None, .. }), "{e:?}");
    assert!(e.to_string().contains("missing input"), "{e}");
}

#[test]
fn lumped_voltage_without_gain_or_electrics() {
    let e = parse_drive_file(
        "[defaults]\nkind = \"lumped\"\ninput = \"voltage\"\ninertia = 1\ndamping = 0\nstiffness = 1\n",
        &names(&["arm_joint"]),
        &[],
    )
    .unwrap_err();
    let DriveError::Incomplete { ref missing, .. } = e else { panic!("{e:?}") };
    assert!(missing[0].starts_with("input_gain (or the electrics"), "{missing:?}");
}

#[test]
fn non_positive_rotor_inertia() {
    let e = err(&BASE.replace("rotor_inertia = 2e-5", "rotor_inertia = 0.0"));
    assert!(
        matches!(e, DriveError::NonPositive { ref key, value, scope: Scope::Defaults, location: Some(Location { line: 2, .. }) } if key == "rotor_inertia" && value == 0.0),
        "{e:?}"
    );
}

#[test]
fn non_positive_lumped_inertia() {
    let e = err("[joints.elbow]\nkind = \"lumped\"\ninput = \"torque\"\ninertia = -0.1\n");
    assert_eq!(e.to_string(), "joint `elbow`: inertia must be > 0, got -0.1 (line 4, column 11)");
}

#[test]
fn non_positive_stiffness() {
    let e = err(&format!("{BASE}[joints.shoulder]\nstiffness = -5\n"));
    assert!(matches!(e, DriveError::NonPositive { ref key, value, .. } if key == "stiffness" && value == -5.0), "{e:?}");
    assert!(e.to_string().starts_with("joint `shoulder`: stiffness must be > 0, got -5"), "{e}");
}

#[test]
fn non_positive_gear_ratio() {
    let e = err(&format!("{BASE}[joints.elbow]\ngear_ratio = -3\n"));
    assert_eq!(e.to_string(), "joint `elbow`: gear_ratio must be > 0, got -3 (line 7, column 14)");
    let DriveError::NonPositive { scope, .. } = e else { panic!() };
    assert_eq!(scope.joint(), Some("elbow"));
}

#[test]
fn non_positive_resistance() {
    let e = err(&format!("{BASE}input = \"voltage\"\ntorque_constant = 0.05\nback_emf_constant = 0.04\nresistance = 0\n"));
    assert!(matches!(e, DriveError::NonPositive { ref key, .. } if key == "resistance"), "{e:?}");
}

#[test]
fn efficiency_above_one() {
    let e = err(&format!("{BASE}input = \"voltage\"\ntorque_constant = 0.05\nback_emf_constant = 0.04\nresistance = 1\n[joints.elbow]\ngear_efficiency = 1.2\n"));
    assert_eq!(e.to_string(), "joint `elbow`: gear_efficiency must be in (0, 1], got 1.2 (line 11, column 19)");
}

#[test]
fn efficiency_zero() {
    let e = err(&format!("{BASE}input = \"voltage\"\nmotor_efficiency = 0\n"));
    assert!(matches!(e, DriveError::EfficiencyOutOfRange { ref key, value, .. } if key == "motor_efficiency" && value == 0.0), "{e:?}");
}

#[test]
fn negative_damping() {
    let e = err(&format!("{BASE}link_damping = -0.01\n"));
    assert!(matches!(e, DriveError::Negative { ref key, value, .. } if key == "link_damping" && value == -0.01), "{e:?}");
    assert!(e.to_string().contains("link_damping must be ≥ 0, got -0.01"), "{e}");
}

#[test]
fn non_finite_value() {
    let e = err(&format!("{BASE}[joints.elbow]\nstiffness = inf\n"));
    assert!(matches!(e, DriveError::NotFinite { ref key, .. } if key == "stiffness"), "{e:?}");
}

#[test]
fn unknown_key() {
    let e = err(&format!("{BASE}[joints.elbow]\nstifness = 1500.0\n"));
    assert_eq!(e.to_string(), "joint `elbow`: unknown key `stifness`, did you mean `stiffness`? (line 7, column 1)");
}

#[test]
fn unknown_top_level_key() {
    let e = err(&format!("{BASE}[joint.elbow]\nstiffness = 1.0\n"));
    assert!(
        matches!(e, DriveError::UnknownKey { scope: Scope::File, ref key, ref suggestion, .. } if key == "joint" && suggestion.as_deref() == Some("joints")),
        "{e:?}"
    );
}

#[test]
fn wrong_type_with_line_and_column() {
    let e = err(&format!("{BASE}[joints.elbow]\nstiffness = \"stiff\"\n"));
    assert!(
        matches!(e, DriveError::WrongType { ref key, location: Some(Location { line: 7, column: 13 }), .. } if key == "stiffness"),
        "{e:?}"
    );
    assert_eq!(e.to_string(), "joint `elbow`: `stiffness` must be a number, got string \"stiff\" (line 7, column 13)");
}

#[test]
fn wrong_type_for_kind() {
    let e = err(&format!("{BASE}kind = 3\n"));
    assert!(matches!(e, DriveError::WrongType { ref key, .. } if key == "kind"), "{e:?}");
}

#[test]
fn joint_entry_not_a_table() {
    let e = err(&format!("{BASE}[joints]\nelbow = 3\n"));
    assert!(matches!(e, DriveError::WrongType { scope: Scope::Joint(ref j), .. } if j == "elbow"), "{e:?}");
}

#[test]
fn bad_choice_of_kind() {
    let e = err(&format!("{BASE}kind = \"moter\"\n"));
    assert!(matches!(e, DriveError::BadChoice { ref key, ref value, .. } if key == "kind" && value == "moter"), "{e:?}");
    assert!(e.to_string().contains("must be \"motor\" or \"lumped\", got \"moter\""), "{e}");
}

#[test]
fn key_not_for_kind() {
    let e = err(&format!("{BASE}[joints.elbow]\ninertia = 0.1\n"));
    assert!(
        matches!(e, DriveError::NotForKind { ref key, kind: DriveKind::Motor, input: InputKind::Torque, .. } if key == "inertia"),
        "{e:?}"
    );
    assert_eq!(e.to_string(), "joint `elbow`: key `inertia` does not belong to kind = \"motor\", input = \"torque\" (line 7, column 11)");
}

#[test]
fn key_not_for_input() {
    let e = err(&format!("{BASE}[joints.shoulder]\nresistance = 2.4\n"));
    assert!(matches!(e, DriveError::NotForKind { ref key, input: InputKind::Torque, .. } if key == "resistance"), "{e:?}");
}

#[test]
fn default_that_applies_to_no_joint() {
    let e = err(&format!("{BASE}torque_constant = 0.05\n"));
    assert!(matches!(e, DriveError::UnusedDefault { ref key, .. } if key == "torque_constant"), "{e:?}");
    assert!(e.to_string().contains("kind = \"motor\", input = \"torque\""), "{e}");
}

#[test]
fn both_input_gain_and_electrics() {
    let text = "[defaults]\nkind = \"lumped\"\ninput = \"voltage\"\ninertia = 1\ndamping = 0\nstiffness = 1\n[joints.arm_joint]\ninput_gain = 0.2\nresistance = 2.4\n";
    let e = parse_drive_file(text, &names(&["arm_joint"]), &[]).unwrap_err();
    assert!(
        matches!(e, DriveError::GainAndElectrics { ref gain_key, ref electrics_key, .. } if gain_key == "input_gain" && electrics_key == "resistance"),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("joint `arm_joint`: give either `input_gain` or the electrics"), "{e}");
}

#[test]
fn both_input_gain_and_electrics_in_defaults() {
    let text = "[defaults]\nkind = \"lumped\"\ninput = \"voltage\"\ninertia = 1\ndamping = 0\nstiffness = 1\ninput_gain = 0.2\ntorque_constant = 0.1\n";
    let e = parse_drive_file(text, &names(&["arm_joint"]), &[]).unwrap_err();
    assert!(matches!(e, DriveError::GainAndElectrics { scope: Scope::Defaults, .. }), "{e:?}");
}

#[test]
fn syntax_error_with_line_and_column() {
    let e = err("[defaults]\nstiffness = = 3\n");
    let DriveError::Syntax { line, column, .. } = e else { panic!("{e:?}") };
    assert_eq!((line, column), (2, 13));
}

#[test]
fn duplicate_key_is_a_syntax_error() {
    let e = err("[defaults]\nstiffness = 3\nstiffness = 4\n");
    assert!(matches!(e, DriveError::Syntax { line: 3, .. }), "{e:?}");
}

#[test]
fn invalid_urdf_hint() {
    let text = "[defaults]\nstiffness = 2000.0\nmotor_damping = 0.0\nrotor_inertia = 1e-5\n";
    let hints = vec![
        DriveHint { joint: "elbow".into(), rotor_inertia: None, gear_ratio: Some(0.0), effort: None },
        DriveHint { joint: "shoulder".into(), rotor_inertia: None, gear_ratio: Some(10.0), effort: None },
    ];
    let e = parse_drive_file(text, &planar(), &hints).unwrap_err();
    assert!(
        matches!(e, DriveError::NonPositive { scope: Scope::UrdfHint(ref j), ref key, .. } if j == "elbow" && key == "gear_ratio"),
        "{e:?}"
    );
    assert_eq!(e.to_string(), "joint `elbow` (URDF hint): gear_ratio must be > 0, got 0");
}

#[test]
fn missing_file() {
    let e = load_drive_file("/nonexistent/x.drives.toml", &planar(), &[]).unwrap_err();
    assert!(matches!(e, DriveError::Io { .. }), "{e:?}");
}
