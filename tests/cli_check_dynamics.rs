//! `fjm check` and `fjm dynamics` as a user runs them: exit codes, one-line errors, the
//! summary, and the dynamics JSON against the 2-link closed form.

use fjm_testkit::cli::{assert_bad_input, fjm, scratch_file as scratch, stderr, stdout};
use fjm_testkit::fixtures::repo_arg;
use serde_json::Value;

fn planar2() -> String {
    repo_arg("robots/planar2/planar2.urdf")
}

const GRIPPER: &str = r#"<?xml version="1.0"?>
<robot name="tiny">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 0.2"/><mass value="1.5"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.001"/></inertial></link>
  <link name="camera"><inertial><mass value="0.25"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="finger_a"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <link name="finger_b"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="swivel" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
  <joint name="camera_mount" type="fixed"><parent link="arm"/><child link="camera"/><origin xyz="0 0 0.4"/></joint>
  <joint name="fa" type="prismatic"><parent link="arm"/><child link="finger_a"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <joint name="fb" type="prismatic"><parent link="arm"/><child link="finger_b"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/><mimic joint="fa"/></joint>
  <transmission name="swivel_tr"><joint name="swivel"/>
    <actuator name="m"><mechanicalReduction>120</mechanicalReduction></actuator></transmission>
</robot>
"#;

#[test]
fn check_prints_a_summary_of_planar2() {
    let o = fjm(&["check", &planar2()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for needle in [
        "robot `planar2`",
        "nv = 2",
        "shoulder",
        "elbow",
        "revolute",
        "1 0 0",
        "base_link -> link1",
        "link1 -> link2",
        "1.500 (incl. tool)",
        "total moving mass: 3.500 kg",
        "warnings: none",
    ] {
        assert!(out.contains(needle), "summary lacks `{needle}`:\n{out}");
    }
    assert!(out.lines().count() <= 25, "not one screen:\n{out}");
}

#[test]
fn check_summary_shows_types_merged_mass_hints_and_warnings() {
    let p = scratch("tiny.urdf", GRIPPER.as_bytes());
    let o = fjm(&["check", &p.display().to_string()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for needle in [
        "robot `tiny`",
        // `fb` mimics `fa` and follows it (the loader's default): two degrees of freedom.
        "nv = 2",
        "continuous",
        "prismatic (follows fa: × 1 + 0)",
        "0 -1 0",
        "arm -> finger_b",
        "1.750 (incl. camera)",
        "total moving mass: 1.950 kg",
        "swivel: gear ratio 120",
        "warnings: none",
    ] {
        assert!(out.contains(needle), "summary lacks `{needle}`:\n{out}");
    }
}

#[test]
fn check_invalid_file_exits_2_with_one_line() {
    let bad = GRIPPER.replace(r#"<child link="finger_b"/>"#, r#"<child link="ghost"/>"#);
    let p = scratch("ghost.urdf", bad.as_bytes());
    let o = fjm(&["check", &p.display().to_string()]);
    assert_bad_input(&o, &["joint `fb` refers to unknown link `ghost`"]);
    assert!(stderr(&o).contains("ghost.urdf"), "names the file: {}", stderr(&o));
}

#[test]
fn check_hostile_inputs_exit_2_without_panicking() {
    let cases: [(&str, &[u8], &str); 6] = [
        ("empty.urdf", b"", "not well-formed XML"),
        ("binary.urdf", &[0xff, 0xfe, 0x00, 0x12, 0x80], "invalid UTF-8"),
        ("text.urdf", b"hello", "not well-formed XML"),
        ("sdf.urdf", b"<sdf><model name=\"m\"/></sdf>", "expected <robot>"),
        ("nan.urdf", GRIPPER.replace("value=\"1.5\"", "value=\"NaN\"").as_bytes().to_vec().leak(), "link `arm` <inertial><mass value>"),
        ("float.urdf", GRIPPER.replace("continuous", "floating").as_bytes().to_vec().leak(), "joint `swivel` has type `floating`"),
    ];
    for (name, text, needle) in cases {
        let p = scratch(name, text);
        assert_bad_input(&fjm(&["check", &p.display().to_string()]), &[needle]);
    }
    assert_bad_input(&fjm(&["check", "/nonexistent/robot.urdf"]), &["cannot read `/nonexistent/robot.urdf`"]);
    let dir = std::env::temp_dir();
    assert_bad_input(&fjm(&["check", &dir.display().to_string()]), &["cannot read"]);
}

fn dynamics_json(args: &[&str]) -> Value {
    let p = planar2();
    let mut all = vec!["dynamics", p.as_str()];
    all.extend_from_slice(args);
    all.push("--json");
    let o = fjm(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap_or_else(|e| panic!("not JSON ({e}): {}", stdout(&o)))
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array().unwrap_or_else(|| panic!("not a list: {v}")).iter().map(|x| x.as_f64().expect("a number")).collect()
}

fn mat_of(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap_or_else(|| panic!("not a list: {v}")).iter().map(vec_of).collect()
}

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() < 1e-10 * (1.0 + b.abs()), "{what}: {a} vs {b}");
}

#[test]
fn dynamics_json_matches_the_two_link_closed_form() {
    let (q, v, a, tau): ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) = ([0.3, -0.7], [0.4, 1.1], [0.2, -0.5], [1.0, -2.0]);
    let j = dynamics_json(&["--q", "0.3,-0.7", "--v", "0.4, 1.1", "--a", "0.2,-0.5", "--tau", "1,-2"]);
    for key in ["joint_names", "mass_matrix", "coriolis_matrix", "bias", "gravity", "rnea", "aba"] {
        assert!(j.get(key).is_some(), "missing key `{key}` in {j}");
    }
    assert_eq!(j["joint_names"], serde_json::json!(["shoulder", "elbow"]));

    // planar2: rods of 0.5 m / 2 kg and 0.4 m / 1.5 kg, q from the horizontal, vertical plane.
    let (m1, m2, l1, l2, g) = (2.0, 1.5, 0.5, 0.4, 9.81);
    let (c1, c2) = (l1 / 2.0, l2 / 2.0);
    let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
    let (cq2, sq2) = (q[1].cos(), q[1].sin());
    let d11 = i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cq2);
    let d12 = i2 + m2 * (c2 * c2 + l1 * c2 * cq2);
    let d22 = i2 + m2 * c2 * c2;
    let d = [[d11, d12], [d12, d22]];
    let h = -m2 * l1 * c2 * sq2;
    let c = [[h * v[1], h * (v[0] + v[1])], [-h * v[0], 0.0]];
    let g2 = m2 * g * c2 * (q[0] + q[1]).cos();
    let gv = [(m1 * c1 + m2 * l1) * g * q[0].cos() + g2, g2];

    let (dm, cm) = (mat_of(&j["mass_matrix"]), mat_of(&j["coriolis_matrix"]));
    for r in 0..2 {
        for k in 0..2 {
            close(dm[r][k], d[r][k], &format!("D[{r}][{k}]"));
            close(cm[r][k], c[r][k], &format!("C[{r}][{k}]"));
        }
    }
    let (bias, grav, rnea, aba) = (vec_of(&j["bias"]), vec_of(&j["gravity"]), vec_of(&j["rnea"]), vec_of(&j["aba"]));
    for r in 0..2 {
        let cv = c[r][0] * v[0] + c[r][1] * v[1];
        close(grav[r], gv[r], "gravity");
        close(bias[r], cv + gv[r], "bias");
        close(rnea[r], d[r][0] * a[0] + d[r][1] * a[1] + cv + gv[r], "rnea");
    }
    // aba = D⁻¹ (τ − bias), 2 × 2 inverse.
    let det = d11 * d22 - d12 * d12;
    let rhs = [tau[0] - bias[0], tau[1] - bias[1]];
    close(aba[0], (d22 * rhs[0] - d12 * rhs[1]) / det, "aba[0]");
    close(aba[1], (d11 * rhs[1] - d12 * rhs[0]) / det, "aba[1]");
}

#[test]
fn dynamics_defaults_v_and_a_to_zero_and_omits_aba() {
    let j = dynamics_json(&["--q", "-0.5,1.2"]);
    assert!(j.get("aba").is_none(), "aba only with --tau: {j}");
    assert_eq!(vec_of(&j["v"]), [0.0, 0.0]);
    assert_eq!(vec_of(&j["bias"]), vec_of(&j["gravity"]));
    assert_eq!(vec_of(&j["rnea"]), vec_of(&j["gravity"]));
    assert!(mat_of(&j["coriolis_matrix"]).iter().flatten().all(|x| *x == 0.0));
}

#[test]
fn dynamics_wrong_vector_length_exits_2() {
    let p = planar2();
    assert_bad_input(&fjm(&["dynamics", &p, "--q", "0.1", "--json"]), &["--q: expected 2 values"]);
    assert_bad_input(&fjm(&["dynamics", &p, "--q", "0.1,0.2", "--v", "1,2,3"]), &["--v: expected 2 values"]);
    assert_bad_input(&fjm(&["dynamics", &p, "--q", "0.1,0.2", "--tau", "1"]), &["--tau: expected 2 values"]);
    assert_bad_input(&fjm(&["dynamics", &p, "--q", "0.1,zero"]), &["--q: value 2 (`zero`) is not a number"]);
    assert_bad_input(&fjm(&["dynamics", &p, "--q", "0.1,inf"]), &["--q: value 2 (`inf`) must be a finite number"]);
}

#[test]
fn dynamics_bad_robot_exits_2() {
    let p = scratch("dyn-bad.urdf", b"<robot name=\"x\"><link name=\"a\"/><link name=\"a\"/></robot>");
    assert_bad_input(&fjm(&["dynamics", &p.display().to_string(), "--q", ""]), &["duplicate link name `a`"]);
}

#[test]
fn dynamics_table_without_json() {
    let o = fjm(&["dynamics", &planar2(), "--q", "0.3,-0.7", "--tau", "0,0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for needle in
        ["robot `planar2`, nv = 2", "shoulder", "elbow", "gravity", "rnea", "aba", "mass matrix D(q):", "Coriolis matrix C(q, v):"]
    {
        assert!(out.contains(needle), "table lacks `{needle}`:\n{out}");
    }
}
