//! Loading "any robot" through the CLI: input limits from the URDF effort and their source in
//! `fjm check --drives`, drive-file groups, the placeholder gear-ratio warning on stderr, and
//! the opt-in `--repair-inertia` / `[robot] repair_inertia`.

use fjm_testkit::cli::{arg as s, fjm, scratch_file as scratch, stderr, stdout};
use fjm_testkit::fixtures::example_robot_data_file;

/// A 2-link arm; `bad` gives `arm` an inertia that violates the triangle inequality; the
/// elbow's transmission has the placeholder reduction 1.
fn two_link(bad: bool) -> String {
    let izz = if bad { "0.05" } else { "0.025" };
    format!(
        r#"<robot name="two"><link name="base"/>
        <link name="arm"><inertial><origin xyz="0 0 0.2"/><mass value="2"/>
          <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="{izz}"/></inertial></link>
        <link name="fore"><inertial><origin xyz="0 0 0.2"/><mass value="1"/>
          <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.015"/></inertial></link>
        <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="1 0 0"/>
          <limit lower="-3" upper="3" effort="80" velocity="2"/></joint>
        <joint name="elbow" type="revolute"><origin xyz="0 0 0.4"/><parent link="arm"/><child link="fore"/><axis xyz="1 0 0"/>
          <limit lower="-3" upper="3" effort="20" velocity="2"/></joint>
        <transmission name="elbow_trans"><type>transmission_interface/SimpleTransmission</type>
          <joint name="elbow"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
          <actuator name="elbow_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
        </robot>"#
    )
}

const DRIVES: &str = r#"
[defaults]
rotor_inertia = 2e-5
motor_damping = 2e-5
stiffness = 2000.0

[groups.everything]
joints = ["*"]
link_damping = 0.05

[joints.shoulder]
gear_ratio = 100.0
"#;

#[test]
fn check_drives_reports_limit_sources_and_the_placeholder_ratio() {
    let urdf = scratch("two.urdf", &two_link(false));
    let drives = scratch("two.drives.toml", DRIVES);
    let o = fjm(&["check", &s(&urdf), "--drives", &s(&drives)]);
    let (out, err) = (stdout(&o), stderr(&o));
    assert_eq!(o.status.code(), Some(0), "{err}");
    let shoulder = out.lines().find(|l| l.starts_with("shoulder ")).expect(&out);
    assert!(shoulder.contains(" 0.8 ") && shoulder.contains("URDF effort 80 / N"), "{shoulder}");
    let elbow = out.lines().find(|l| l.starts_with("elbow ")).expect(&out);
    assert!(elbow.contains(" 20 ") && elbow.contains("URDF effort 20 / N"), "{elbow}");
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning: ")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(warnings[0].contains("joint `elbow`") && warnings[0].contains("gear_ratio = 1"), "{err}");

    // Set in the file: no warning; "none": no limit, and said so.
    let drives = scratch("two2.drives.toml", &format!("{DRIVES}[joints.elbow]\ngear_ratio = 1\ninput_limit = \"none\"\n"));
    let o = fjm(&["check", &s(&urdf), "--drives", &s(&drives)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let out = stdout(&o);
    let elbow = out.lines().find(|l| l.starts_with("elbow ")).expect(&out);
    assert!(elbow.contains("off in [joints.elbow]"), "{elbow}");

    // A group pattern that matches nothing: exit 2, one line naming the pattern.
    let drives = scratch("two3.drives.toml", &format!("{DRIVES}[groups.wrist]\njoints = [\"wrist_*\"]\nstiffness = 1.0\n"));
    let o = fjm(&["check", &s(&urdf), "--drives", &s(&drives)]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("`wrist_*`") && stderr(&o).contains("[groups.wrist]"), "{}", stderr(&o));
}

#[test]
fn repair_inertia_is_opt_in_on_every_robot_command() {
    let urdf = scratch("bad.urdf", &two_link(true));
    let drives = scratch("bad.drives.toml", &format!("{DRIVES}[joints.elbow]\ngear_ratio = 50.0\n"));
    let u = s(&urdf);
    let d = s(&drives);
    let commands: Vec<Vec<&str>> = vec![
        vec!["check", &u],
        vec!["dynamics", &u, "--q", "0.1,0.2", "--json"],
        vec!["plant", &u, "--drives", &d, "--x", "0,0,0,0,0,0,0,0", "--u", "0,0", "--json"],
        vec!["analyze", &u, "--drives", &d],
        vec!["bench", &u, "--states", "2", "--batches", "1"],
    ];
    for c in &commands {
        let o = fjm(c);
        assert_eq!(o.status.code(), Some(2), "{c:?} must refuse: {}", stderr(&o));
        assert!(stderr(&o).contains("link `arm`") && stderr(&o).contains("triangle inequality"), "{c:?}: {}", stderr(&o));
        let mut with = c.clone();
        with.push("--repair-inertia");
        let o = fjm(&with);
        assert_eq!(o.status.code(), Some(0), "{with:?}: {}", stderr(&o));
        let err = stderr(&o);
        let w: Vec<&str> = err.lines().filter(|l| l.starts_with("warning: ")).collect();
        assert_eq!(w.len(), 1, "{with:?}: {err}");
        assert!(w[0].contains("link `arm`") && w[0].contains("->"), "{with:?}: {err}");
        if with.contains(&"--json") {
            serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap_or_else(|e| panic!("{with:?}: stdout is not JSON: {e}"));
        }
    }
}

#[test]
fn scenario_key_repair_inertia() {
    let urdf = scratch("sc.urdf", &two_link(true));
    let drives = scratch("sc.drives.toml", &format!("{DRIVES}[joints.elbow]\ngear_ratio = 50.0\n"));
    let scenario = |repair: &str| {
        format!(
            r#"name = "repair"
[robot]
urdf = "{}"
drives = "{}"
{repair}
[reference]
kind = "consistent"
trajectory = {{ kind = "signals", joints = [ {{ kind = "sine", amplitude = 0.1, omega = 1.0 }}, {{ kind = "sine", amplitude = 0.1, omega = 1.0 }} ] }}
[controller]
kind = "pd"
[timing]
duration = 0.01
control_rate = 1000.0
plant_step = 1e-4
[output]
plots = false
"#,
            s(&urdf),
            s(&drives)
        )
    };
    let out_dir = std::env::temp_dir().join(format!("fjm-cli-robot-loading-{}-out", std::process::id()));
    let strict = scratch("strict.toml", &scenario(""));
    let o = fjm(&["run", &s(&strict), "--out", &s(&out_dir), "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("robot.urdf") && stderr(&o).contains("link `arm`"), "{}", stderr(&o));

    let repaired = scratch("repaired.toml", &scenario("repair_inertia = true"));
    let o = fjm(&["run", &s(&repaired), "--out", &s(&out_dir), "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.lines().any(|l| l.starts_with("warning: ") && l.contains("link `arm`") && l.contains("->")), "{err}");
    let summary = std::fs::read_to_string(out_dir.join("summary.json")).expect("summary.json");
    assert!(summary.contains("\"repair_inertia\": true"), "the scenario echo keeps the key");
}

/// The Allegro hand of example-robot-data (committed subset; physically impossible inertias): refused by
/// `fjm check`, loaded with `--repair-inertia`, every repaired link named on stderr.
#[test]
fn allegro_hand_with_and_without_repair() {
    let hand = s(&example_robot_data_file("allegro_hand_description/urdf/allegro_right_hand.urdf"));
    let o = fjm(&["check", &hand]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("triangle inequality"), "{}", stderr(&o));
    let o = fjm(&["check", &hand, "--repair-inertia"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    let w: Vec<&str> = err.lines().filter(|l| l.starts_with("warning: ") && l.contains("->")).collect();
    assert!(!w.is_empty() && w.iter().any(|l| l.contains("link `link_3.0`")), "{err}");
    // The summary lists the same repairs among its warnings.
    assert_eq!(stdout(&o).lines().filter(|l| l.contains("physically impossible inertia replaced")).count(), w.len(), "{}", stdout(&o));
}
