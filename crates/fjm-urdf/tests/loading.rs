//! Valid inputs: fixed-joint merging, continuous joints, mimic, transmission hints, inertial
//! origins with rpy, and the planar 2-link benchmark against its closed form.

use std::path::PathBuf;

use fjm_dynamics::spatial::rpy;
use fjm_dynamics::{crba, gravity, rnea, Model, Workspace};
use fjm_urdf::{parse_urdf, parse_urdf_with, DriveHint, JointKind, LoadOptions, Mimic, MimicMode, Robot};
use nalgebra::{DMatrix, Matrix3, Vector3};

fn load(xml: &str) -> Robot {
    match parse_urdf(xml) {
        Ok(r) => r,
        Err(e) => panic!("failed to load: {e}"),
    }
}

fn mass_matrix(model: &Model<f64>, q: &[f64]) -> DMatrix<f64> {
    let mut ws = Workspace::new(model);
    let mut d = DMatrix::zeros(model.nv(), model.nv());
    crba(model, &mut ws, q, &mut d);
    d
}

fn gravity_vector(model: &Model<f64>, q: &[f64]) -> Vec<f64> {
    let mut ws = Workspace::new(model);
    let mut g = vec![0.0; model.nv()];
    gravity(model, &mut ws, q, &mut g);
    g
}

fn inverse_dynamics(model: &Model<f64>, q: &[f64], v: &[f64], a: &[f64]) -> Vec<f64> {
    let mut ws = Workspace::new(model);
    let mut tau = vec![0.0; model.nv()];
    rnea(model, &mut ws, q, v, a, &mut tau);
    tau
}

fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= tol * (1.0 + x.abs().max(y.abs())), "{what}[{k}]: {x} vs {y}");
    }
}

fn inertia_attrs(i: &Matrix3<f64>) -> String {
    format!(
        r#"ixx="{:?}" ixy="{:?}" ixz="{:?}" iyy="{:?}" iyz="{:?}" izz="{:?}""#,
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)]
    )
}

fn vec_attr(v: &Vector3<f64>) -> String {
    format!("{:?} {:?} {:?}", v[0], v[1], v[2])
}

/// Parallel-axis theorem: inertia about the centre of mass `c` of a body whose own centre of
/// mass is at `ci` with inertia `ii` there (same axes).
fn shifted(ii: &Matrix3<f64>, m: f64, ci: &Vector3<f64>, c: &Vector3<f64>) -> Matrix3<f64> {
    let d = ci - c;
    ii + m * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
}

const SAMPLES: [[f64; 2]; 4] = [[0.0, 0.0], [0.3, -0.7], [-1.2, 2.1], [2.5, 0.4]];

#[test]
fn fixed_chain_merges_like_a_hand_merged_link() {
    // Link `upper` carries `bracket` through a fixed joint with a general pose, and the second
    // revolute joint hangs off the bracket.
    let (m1, c1, i1) = (2.0, Vector3::new(0.1, 0.02, 0.3), Matrix3::new(0.05, 0.001, 0.0, 0.001, 0.04, 0.002, 0.0, 0.002, 0.03));
    let (mb, cb, ib) = (0.7, Vector3::new(0.0, 0.05, 0.01), Matrix3::new(0.004, 0.0, 0.0005, 0.0, 0.003, 0.0, 0.0005, 0.0, 0.002));
    let (fix_rpy, fix_xyz) = ([0.3, -0.2, 1.1], Vector3::new(0.05, 0.0, 0.4));
    let j2_xyz = Vector3::new(0.0, 0.1, 0.2);
    let lower = r#"<link name="lower"><inertial><origin xyz="0 0 0.2" rpy="0 0 0"/><mass value="1.2"/>
        <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/></inertial></link>"#;
    let shoulder = r#"<joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
        <origin xyz="0 0 0.1" rpy="0.1 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>"#;

    let chain = format!(
        r#"<robot name="chain"><link name="base"/>
        <link name="upper"><inertial><origin xyz="{c1}"/><mass value="{m1}"/><inertia {i1}/></inertial></link>
        <link name="bracket"><inertial><origin xyz="{cb}"/><mass value="{mb}"/><inertia {ib}/></inertial></link>
        <link name="tool"/>
        {lower}
        {shoulder}
        <joint name="bracket_joint" type="fixed"><parent link="upper"/><child link="bracket"/>
          <origin xyz="{fx}" rpy="{r0} {r1} {r2}"/></joint>
        <joint name="tool_joint" type="fixed"><parent link="bracket"/><child link="tool"/><origin xyz="0 0 0.05"/></joint>
        <joint name="elbow" type="revolute"><parent link="bracket"/><child link="lower"/>
          <origin xyz="{j2}"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        </robot>"#,
        c1 = vec_attr(&c1),
        i1 = inertia_attrs(&i1),
        cb = vec_attr(&cb),
        ib = inertia_attrs(&ib),
        fx = vec_attr(&fix_xyz),
        r0 = fix_rpy[0],
        r1 = fix_rpy[1],
        r2 = fix_rpy[2],
        j2 = vec_attr(&j2_xyz),
    );

    // By hand: the bracket's centre of mass and inertia in `upper` coordinates, then one body.
    let r = rpy(fix_rpy[0], fix_rpy[1], fix_rpy[2]);
    let cb_up = fix_xyz + r * cb;
    let ib_up = r * ib * r.transpose();
    let m = m1 + mb;
    let c = (c1 * m1 + cb_up * mb) / m;
    let i = shifted(&i1, m1, &c1, &c) + shifted(&ib_up, mb, &cb_up, &c);
    let elbow_xyz = fix_xyz + r * j2_xyz;
    let merged = format!(
        r#"<robot name="merged"><link name="base"/>
        <link name="upper"><inertial><origin xyz="{c}"/><mass value="{m:?}"/><inertia {i}/></inertial></link>
        {lower}
        {shoulder}
        <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
          <origin xyz="{ex}" rpy="{r0} {r1} {r2}"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        </robot>"#,
        c = vec_attr(&c),
        i = inertia_attrs(&i),
        ex = vec_attr(&elbow_xyz),
        r0 = fix_rpy[0],
        r1 = fix_rpy[1],
        r2 = fix_rpy[2],
    );

    let a = load(&chain);
    let b = load(&merged);
    assert_eq!(a.model.nv(), 2);
    assert_eq!(a.model.joint_names(), b.model.joint_names());
    assert_eq!(a.model.body_masses(), vec![m1 + mb, 1.2]);
    assert_eq!(a.joints[1].parent_link, "bracket");
    for q in SAMPLES {
        let (da, db) = (mass_matrix(&a.model, &q), mass_matrix(&b.model, &q));
        assert!((&da - &db).abs().max() < 1e-12, "q = {q:?}:\n{da}\n{db}");
        assert_close(&gravity_vector(&a.model, &q), &gravity_vector(&b.model, &q), 1e-12, "gravity");
        let v = [0.4, -1.3];
        let acc = [0.2, 0.9];
        assert_close(&inverse_dynamics(&a.model, &q, &v, &acc), &inverse_dynamics(&b.model, &q, &v, &acc), 1e-12, "rnea");
    }
}

#[test]
fn continuous_joint_is_one_angle_without_limits() {
    let r = load(
        r#"<robot name="wheel"><link name="base"/>
        <link name="wheel"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>
        <joint name="spin" type="continuous"><parent link="base"/><child link="wheel"/><axis xyz="0 0 1"/>
          <limit effort="5" velocity="30"/></joint></robot>"#,
    );
    assert_eq!(r.model.nv(), 1);
    assert_eq!(r.joints[0].kind, JointKind::Continuous);
    assert_eq!(r.model.limits(0), None);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    // One angle: D is the inertia about the axis at any angle, q = 2π is q = 0.
    for q in [0.0, 1.0, 2.0 * std::f64::consts::PI, 100.0] {
        assert!((mass_matrix(&r.model, &[q])[(0, 0)] - 0.02).abs() < 1e-15);
    }
}

#[test]
fn revolute_without_limit_loads_with_a_warning() {
    let r = load(
        r#"<robot name="r"><link name="base"/>
        <link name="arm"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>
        <joint name="hinge" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 2"/></joint></robot>"#,
    );
    assert_eq!(r.model.limits(0), None);
    assert!(r.warnings.iter().any(|w| w.contains("`hinge`") && w.contains("no <limit>")), "{:?}", r.warnings);
    assert!(r.warnings.iter().any(|w| w.contains("`hinge`") && w.contains("not a unit vector")), "{:?}", r.warnings);
    assert_eq!(r.joints[0].axis, Vector3::z());
}

fn gripper(mimic_on_fixed: &str) -> String {
    format!(
        r#"<robot name="gripper"><link name="hand"/>
        <link name="left"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
        <link name="right"><inertial><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial></link>
        <link name="pad"/>
        <joint name="finger1" type="prismatic"><parent link="hand"/><child link="left"/><axis xyz="0 1 0"/>
          <limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
        <joint name="finger2" type="prismatic"><parent link="hand"/><child link="right"/><axis xyz="0 -1 0"/>
          <limit lower="0" upper="0.04" effort="20" velocity="0.2"/><mimic joint="finger1" multiplier="1" offset="0.001"/></joint>
        <joint name="pad_joint" type="fixed"><parent link="right"/><child link="pad"/>{mimic_on_fixed}</joint>
        </robot>"#
    )
}

#[test]
fn mimic_joint_follows_its_leader() {
    let r = load(&gripper(""));
    assert_eq!((r.model.nv(), r.model.nb()), (1, 2), "one degree of freedom for the pair");
    assert_eq!(r.model.joint_names(), ["finger1"]);
    assert_eq!(r.model.body_joint_names(), ["finger1", "finger2"]);
    assert_eq!(r.joints.len(), 2);
    assert_eq!(r.drive_hints.len(), 1);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    let mut q = [0.0; 2];
    r.model.coupling().unwrap().expand_positions(&[0.01], &mut q);
    assert_eq!(q, [0.01, 0.011]);
}

#[test]
fn a_transmission_of_a_mimic_joint_is_ignored_with_a_warning() {
    let t = r#"<transmission name="t2"><joint name="finger2"/><actuator name="m2"><mechanicalReduction>50</mechanicalReduction></actuator></transmission></robot>"#;
    let r = load(&gripper("").replace("</robot>", t));
    assert_eq!(r.drive_hints.len(), 1);
    assert!(r.warnings.iter().any(|w| w.contains("`finger2`") && w.contains("follows `finger1`")), "{:?}", r.warnings);
}

#[test]
fn mimic_joint_is_independent_on_request_with_a_warning() {
    let options = LoadOptions { mimic: MimicMode::Independent, ..LoadOptions::default() };
    let r = parse_urdf_with(&gripper(""), options).unwrap();
    assert_eq!(r.model.nv(), 2, "the mimic joint stays a degree of freedom");
    assert_eq!(r.model.joint_names(), ["finger1", "finger2"]);
    assert_eq!(r.joints[1].mimic, Some(Mimic { joint: "finger1".into(), multiplier: 1.0, offset: 0.001 }));
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    let w = &r.warnings[0];
    assert!(w.contains("`finger2`") && w.contains("`finger1`") && w.contains("independent"), "{w}");
    assert_eq!(r.joints[1].kind, JointKind::Prismatic);
}

#[test]
fn mimic_on_a_fixed_joint_is_ignored() {
    // Even one naming a joint that does not exist (the Talos arm has such mimics).
    let r = load(&gripper(r#"<mimic joint="no_such_joint"/>"#));
    assert_eq!(r.model.nv(), 1);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

fn one_joint_with(extra: &str, robot_attrs: &str) -> String {
    format!(
        r#"<robot name="r"{robot_attrs}><link name="base"/>
        <link name="arm"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>
        <link name="forearm"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>
        <link name="flange"/>
        <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
          <limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
        <joint name="elbow" type="revolute"><parent link="arm"/><child link="forearm"/><axis xyz="0 1 0"/>
          <limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
        <joint name="flange_joint" type="fixed"><parent link="forearm"/><child link="flange"/></joint>
        {extra}</robot>"#
    )
}

#[test]
fn drake_transmission_hints() {
    let t = r#"
        <transmission type="SimpleTransmission" name="shoulder_tr">
          <actuator name="shoulder_motor"><drake:rotor_inertia value="3.3e-5"/><drake:gear_ratio value="160"/></actuator>
          <joint name="shoulder"/>
        </transmission>
        <transmission type="SimpleTransmission" name="elbow_tr">
          <actuator name="elbow_motor"><drake:gear_ratio value="100"/></actuator>
          <joint name="elbow"/>
        </transmission>"#;
    let r = load(&one_joint_with(t, r#" xmlns:drake="http://drake.mit.edu""#));
    assert_eq!(
        r.drive_hints,
        vec![
            DriveHint { joint: "shoulder".into(), rotor_inertia: Some(3.3e-5), gear_ratio: Some(160.0), effort: Some(50.0) },
            DriveHint { joint: "elbow".into(), rotor_inertia: None, gear_ratio: Some(100.0), effort: Some(50.0) },
        ]
    );
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);

    // Drake's parser is not namespace-aware: files often use `drake:` without declaring it.
    let r = load(&one_joint_with(t, ""));
    assert_eq!(r.drive_hints[0].rotor_inertia, Some(3.3e-5));
    assert!(r.warnings.iter().any(|w| w.contains("`drake:`") && w.contains("never declared")), "{:?}", r.warnings);
}

#[test]
fn ros_transmission_hints() {
    let t = r#"
        <transmission name="shoulder_trans">
          <type>transmission_interface/SimpleTransmission</type>
          <joint name="shoulder"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
          <actuator name="shoulder_motor">
            <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
            <mechanicalReduction>50</mechanicalReduction>
          </actuator>
        </transmission>
        <!-- the older (pr2) format: mechanicalReduction directly in the transmission -->
        <transmission type="pr2_mechanism_model/SimpleTransmission" name="elbow_trans">
          <actuator name="elbow_motor"/>
          <joint name="elbow"/>
          <mechanicalReduction> 30.5 </mechanicalReduction>
        </transmission>
        <transmission name="flange_trans"><joint name="flange_joint"/>
          <actuator name="m"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
        <transmission name="wrist_diff">
          <type>transmission_interface/DifferentialTransmission</type>
          <actuator name="a1"><mechanicalReduction>-1</mechanicalReduction></actuator>
          <actuator name="a2"><mechanicalReduction>1</mechanicalReduction></actuator>
          <joint name="shoulder"/><joint name="elbow"/>
        </transmission>"#;
    let r = load(&one_joint_with(t, ""));
    assert_eq!(
        r.drive_hints,
        vec![
            DriveHint { joint: "shoulder".into(), rotor_inertia: None, gear_ratio: Some(50.0), effort: Some(50.0) },
            DriveHint { joint: "elbow".into(), rotor_inertia: None, gear_ratio: Some(30.5), effort: Some(50.0) },
        ]
    );
    assert!(r.warnings.iter().any(|w| w.contains("`flange_trans`") && w.contains("fixed joint")), "{:?}", r.warnings);
    assert!(r.warnings.iter().any(|w| w.contains("`wrist_diff`") && w.contains("coupled")), "{:?}", r.warnings);
}

/// Vendor files keep transmissions of joints cut away (the Talos arm): drive data is optional,
/// so a transmission naming a missing joint is a warning.
#[test]
fn transmission_naming_a_missing_joint_is_a_warning() {
    let t = r#"<transmission name="t_wrist"><type>transmission_interface/SimpleTransmission</type>
        <joint name="wrist"/><actuator name="m"><mechanicalReduction>50</mechanicalReduction></actuator></transmission>"#;
    let r = load(&one_joint_with(t, ""));
    assert!(r.drive_hints.iter().all(|h| h.gear_ratio.is_none()));
    assert!(
        r.warnings.iter().any(|w| w.contains("`t_wrist`") && w.contains("`wrist`") && w.contains("does not exist")),
        "{:?}",
        r.warnings
    );
}

#[test]
fn no_transmission_means_empty_hints() {
    let r = load(&one_joint_with("", ""));
    assert_eq!(r.drive_hints.len(), 2);
    assert!(r.drive_hints.iter().all(|h| h.rotor_inertia.is_none() && h.gear_ratio.is_none()));
}

/// A link whose inertia is given in a rotated `<inertial><origin rpy>` frame.
fn rotated_inertial(rpy_attr: &str, inertia: &str, com: &str) -> String {
    format!(
        r#"<robot name="r"><link name="base"/>
        <link name="body"><inertial><origin xyz="{com}" rpy="{rpy_attr}"/><mass value="3"/><inertia {inertia}/></inertial></link>
        <link name="tip"><inertial><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
        <joint name="j1" type="revolute"><parent link="base"/><child link="body"/><axis xyz="0 0 1"/>
          <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        <joint name="j2" type="revolute"><parent link="body"/><child link="tip"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
          <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        </robot>"#
    )
}

#[test]
fn inertial_origin_rpy_rotates_the_inertia() {
    // A quarter turn about z swaps the x and y moments.
    let a = load(&rotated_inertial("0 0 1.5707963267948966", r#"ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25""#, "0.1 0.05 0"));
    let b = load(&rotated_inertial("0 0 0", r#"ixx="0.2" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.25""#, "0.1 0.05 0"));
    // A general rotation, against R I Rᵀ by hand.
    let (roll, pitch, yaw) = (0.4, -0.9, 2.0);
    let i_origin = Matrix3::new(0.1, 0.01, -0.02, 0.01, 0.2, 0.015, -0.02, 0.015, 0.25);
    let r = rpy(roll, pitch, yaw);
    let i_link = r * i_origin * r.transpose();
    let c = load(&rotated_inertial(&format!("{roll} {pitch} {yaw}"), &inertia_attrs(&i_origin), "0.1 0.05 0"));
    let d = load(&rotated_inertial("0 0 0", &inertia_attrs(&i_link), "0.1 0.05 0"));
    let mut differs = false;
    for q in SAMPLES {
        assert!((mass_matrix(&a.model, &q) - mass_matrix(&b.model, &q)).abs().max() < 1e-14);
        let (dc, dd) = (mass_matrix(&c.model, &q), mass_matrix(&d.model, &q));
        assert!((&dc - &dd).abs().max() < 1e-14, "q = {q:?}:\n{dc}\n{dd}");
        // The rotation matters: without it the mass matrix differs.
        let e = load(&rotated_inertial("0 0 0", &inertia_attrs(&i_origin), "0.1 0.05 0"));
        differs |= (mass_matrix(&e.model, &q) - dc).abs().max() > 1e-6;
    }
    assert!(differs);
}

fn planar2_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar2/planar2.urdf")
}

#[test]
fn planar2_matches_the_closed_form() {
    let path = planar2_path();
    let r = fjm_urdf::load_urdf(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(r.source.as_deref(), Some(path.as_path()));
    assert_eq!(r.name, "planar2");
    assert_eq!(r.model.joint_names(), ["shoulder", "elbow"]);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    let (m1, m2, l1, l2, g) = (2.0, 1.5, 0.5, 0.4, 9.81);
    let (c1, c2) = (l1 / 2.0, l2 / 2.0);
    let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
    for q in SAMPLES {
        let cq2 = q[1].cos();
        let d11 = i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cq2);
        let d12 = i2 + m2 * (c2 * c2 + l1 * c2 * cq2);
        let d22 = i2 + m2 * c2 * c2;
        let d = mass_matrix(&r.model, &q);
        assert_close(d.as_slice(), &[d11, d12, d12, d22], 1e-12, "D");
        let g2 = m2 * g * c2 * (q[0] + q[1]).cos();
        let g1 = (m1 * c1 + m2 * l1) * g * q[0].cos() + g2;
        assert_close(&gravity_vector(&r.model, &q), &[g1, g2], 1e-12, "g");
    }
}

/// Issue 6: `<collision>` elements are read as plain data, strictly.
mod collision_elements {
    use fjm_urdf::{parse_urdf, CollisionGeometry};

    fn robot_with(collision: &str) -> String {
        format!(
            r#"<robot name="c"><link name="base"/><link name="arm">
            <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>{collision}</link>
            <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint></robot>"#
        )
    }

    #[test]
    fn primitives_and_meshes_are_read() {
        let r = parse_urdf(&robot_with(
            r#"<collision name="c1"><origin xyz="1 2 3" rpy="0.1 0.2 0.3"/><geometry><box size="1 2 3"/></geometry></collision>
               <collision><geometry><cylinder radius="0.1" length="0.5"/></geometry></collision>
               <collision><geometry><sphere radius="0.2"/></geometry></collision>
               <collision><geometry><mesh filename="package://p/m.stl" scale="1 1 2"/></geometry></collision>"#,
        ))
        .unwrap();
        assert_eq!(r.collisions.len(), 4);
        assert_eq!(r.collisions[0].link, "arm");
        assert_eq!(r.collisions[0].name.as_deref(), Some("c1"));
        assert_eq!(r.collisions[0].xyz, [1.0, 2.0, 3.0]);
        assert_eq!(r.collisions[0].rpy, [0.1, 0.2, 0.3]);
        assert_eq!(r.collisions[0].geometry, CollisionGeometry::Box { size: [1.0, 2.0, 3.0] });
        assert_eq!(r.collisions[1].geometry, CollisionGeometry::Cylinder { radius: 0.1, length: 0.5 });
        assert_eq!(r.collisions[2].geometry, CollisionGeometry::Sphere { radius: 0.2 });
        assert_eq!(r.collisions[3].geometry, CollisionGeometry::Mesh { filename: "package://p/m.stl".into(), scale: [1.0, 1.0, 2.0] });
        assert!(r.warnings.is_empty());
    }

    #[test]
    fn bad_collision_numbers_name_link_and_attribute() {
        for (c, needle) in [
            (r#"<collision><geometry><box size="1 abc 2"/></geometry></collision>"#, "link `arm` <collision><geometry><box size>"),
            (r#"<collision><geometry><sphere radius="NaN"/></geometry></collision>"#, "<sphere radius>"),
            (r#"<collision><geometry><sphere radius="-1"/></geometry></collision>"#, "must be > 0"),
            (r#"<collision><geometry><cylinder radius="0.1"/></geometry></collision>"#, "missing attribute `length`"),
            (r#"<collision><origin xyz="0 0 inf"/><geometry><sphere radius="1"/></geometry></collision>"#, "<origin xyz>"),
            (r#"<collision><origin xyz="0 0"/><geometry><sphere radius="1"/></geometry></collision>"#, "expected 3 numbers"),
            (r#"<collision></collision>"#, "missing <geometry>"),
            (r#"<collision><geometry/></collision>"#, "empty <geometry>"),
            (r#"<collision><geometry><sphere radius="1"/><box size="1 1 1"/></geometry></collision>"#, "more than one shape"),
            (r#"<collision><geometry><mesh/></geometry></collision>"#, "missing attribute `filename`"),
            (r#"<collision><geometry><mesh filename="a.stl" scale="1 0 1"/></geometry></collision>"#, "must not be 0"),
        ] {
            let e = parse_urdf(&robot_with(c)).unwrap_err().to_string();
            assert!(e.contains(needle) && e.contains("`arm`"), "{c}: {e}");
        }
    }

    #[test]
    fn unknown_geometry_is_a_warning_not_a_silent_drop() {
        let r = parse_urdf(&robot_with(r#"<collision><geometry><capsule radius="1" length="2"/></geometry></collision>"#)).unwrap();
        assert!(r.collisions.is_empty());
        assert!(r.warnings.iter().any(|w| w.contains("<capsule>") && w.contains("no collision shape")), "{:?}", r.warnings);
    }
}

/// `<limit effort>` is carried in the drive hints (continuous joints too); 0, absent and
/// infinite efforts are no limit.
#[test]
fn effort_limits_are_drive_hints() {
    let xml = r#"<robot name="e"><link name="base"/>
        <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
        <link name="b"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
        <link name="c"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
        <link name="d"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
        <joint name="rev" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
          <limit lower="-1" upper="1" effort="87" velocity="2"/></joint>
        <joint name="cont" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
          <limit effort="12.5" velocity="2"/></joint>
        <joint name="zero" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>
          <limit lower="0" upper="0.1" effort="0" velocity="1"/></joint>
        <joint name="nolimit" type="continuous"><parent link="c"/><child link="d"/><axis xyz="0 1 0"/></joint>
        </robot>"#;
    let r = load(xml);
    let efforts: Vec<Option<f64>> = r.drive_hints.iter().map(|h| h.effort).collect();
    assert_eq!(efforts, [Some(87.0), Some(12.5), None, None]);
}

fn bad_inertia_robot() -> String {
    // `arm` violates the triangle inequality (0.05 > 0.01 + 0.02); `fore` is fine.
    r#"<robot name="bad"><link name="base"/>
        <link name="arm"><inertial><origin xyz="0 0 0.1" rpy="0.2 0.3 0.4"/><mass value="1"/>
          <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.05"/></inertial></link>
        <link name="fore"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.025"/></inertial></link>
        <joint name="j1" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
        <joint name="j2" type="continuous"><parent link="arm"/><child link="fore"/><axis xyz="0 1 0"/></joint>
        </robot>"#
        .to_string()
}

#[test]
fn impossible_inertia_is_refused_by_default_and_repaired_on_request() {
    use fjm_urdf::{parse_urdf_with, LoadOptions, UrdfError};
    let xml = bad_inertia_robot();
    let e = parse_urdf(&xml).unwrap_err();
    assert!(matches!(&e, UrdfError::Model(fjm_dynamics::ModelError::BadInertia { link, .. }) if link == "arm"), "{e}");

    let r = parse_urdf_with(&xml, LoadOptions { repair_inertia: true, ..LoadOptions::default() }).unwrap();
    assert_eq!(r.repaired_inertia.len(), 1, "{:?}", r.repaired_inertia);
    let fix = &r.repaired_inertia[0];
    assert_eq!(fix.link, "arm");
    assert!((fix.old_moments[2] - 0.05).abs() < 1e-12 && (fix.new_moments[2] - (0.05 - 0.02 / 3.0)).abs() < 1e-12, "{fix:?}");
    let w: Vec<&String> = r.warnings.iter().filter(|w| w.contains("inertia")).collect();
    assert_eq!(w.len(), 1, "{:?}", r.warnings);
    assert!(w[0].contains("link `arm`") && w[0].contains("->"), "{}", w[0]);

    // The good link is untouched: the same model as loading it alone.
    let good = parse_urdf(&xml.replace(r#"izz="0.05""#, r#"izz="0.025""#)).unwrap();
    assert_eq!(r.model.inertia(1).i, good.model.inertia(1).i);
    assert_eq!(r.model.inertia(1).m, good.model.inertia(1).m);

    // On a consistent file the option changes nothing.
    let again =
        parse_urdf_with(&xml.replace(r#"izz="0.05""#, r#"izz="0.025""#), LoadOptions { repair_inertia: true, ..Default::default() })
            .unwrap();
    assert!(again.repaired_inertia.is_empty() && again.warnings.is_empty());
}

#[test]
fn visuals_and_materials_are_read_as_data() {
    let r = load(
        r#"<robot name="r">
      <material name="blue"><color rgba="0 0 1 1"/></material>
      <link name="base">
        <visual><geometry><box size="1 2 3"/></geometry><material name="blue"/></visual>
      </link>
      <link name="a">
        <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
        <visual name="v"><origin xyz="0 0 0.5" rpy="0.1 0 0"/><geometry><cylinder radius="0.1" length="1"/></geometry>
          <material name="red"><color rgba="1 0 0 0.5"/></material></visual>
        <visual><geometry><mesh filename="package://p/m.dae" scale="2 2 2"/></geometry><material name="undefined"/></visual>
        <visual><geometry><sphere radius="-1"/></geometry></visual>
        <visual><geometry><sphere radius="0.2"/></geometry><material name="x"><color rgba="2 0 0 1"/></material></visual>
      </link>
      <joint name="j" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
    </robot>"#,
    );
    assert_eq!(r.visuals.len(), 4, "the visual with a negative radius is dropped");
    assert_eq!(r.visuals[0].link, "base");
    assert_eq!(r.visuals[0].material.as_ref().unwrap().rgba, Some([0.0, 0.0, 1.0, 1.0]), "resolved by name");
    assert_eq!(r.visuals[1].name.as_deref(), Some("v"));
    assert_eq!(r.visuals[1].xyz, [0.0, 0.0, 0.5]);
    assert_eq!(r.visuals[1].rpy, [0.1, 0.0, 0.0]);
    assert_eq!(r.visuals[1].geometry, fjm_urdf::CollisionGeometry::Cylinder { radius: 0.1, length: 1.0 });
    assert_eq!(r.visuals[1].material.as_ref().unwrap().rgba, Some([1.0, 0.0, 0.0, 0.5]));
    assert_eq!(r.visuals[2].material.as_ref().unwrap().rgba, None);
    assert!(
        matches!(&r.visuals[2].geometry, fjm_urdf::CollisionGeometry::Mesh { filename, scale } if filename == "package://p/m.dae" && *scale == [2.0; 3])
    );
    assert_eq!(r.visuals[3].material.as_ref().unwrap().rgba, None, "a colour outside [0, 1] is ignored");
    assert!(
        r.warnings.iter().any(|w| w.contains("visual") && w.contains("must be > 0") && w.contains("drawn without")),
        "{:?}",
        r.warnings
    );
    assert!(r.warnings.iter().any(|w| w.contains("rgba") && w.contains("[0, 1]")), "{:?}", r.warnings);
    assert!(r.collisions.is_empty());
}
