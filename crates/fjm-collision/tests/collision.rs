//! Collision geometry: known distances, shipped arms that collide and that do not, a
//! scripted swing into an obstacle, mass properties against closed forms, missing meshes.

use std::path::{Path, PathBuf};

use fjm_collision::{
    inertia_from_geometry, shape_mass_properties, CollisionModel, CollisionModelBuilder, CollisionOptions, CollisionWorkspace, Obstacle,
    ObstacleShape,
};
use fjm_urdf::{parse_urdf, CollisionGeometry, Robot};

const INERTIAL: &str = r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shipped(name: &str) -> Robot {
    fjm_urdf::load_urdf(&root().join(format!("robots/{name}/{name}.urdf"))).unwrap()
}

fn model(robot: &Robot) -> (CollisionModel, CollisionWorkspace) {
    let cm = CollisionModel::new(robot, &CollisionOptions::default()).unwrap();
    let ws = CollisionWorkspace::new(&robot.model, &cm);
    (cm, ws)
}

/// A planar 3R arm about x, rods along local +y of lengths 0.5, `l2`, 0.5 (boxes 0.04 thick).
fn three_link(l2: f64) -> Robot {
    let link = |name: &str, l: f64| {
        format!(
            r#"<link name="{name}">{INERTIAL}<collision><origin xyz="0 {} 0"/><geometry><box size="0.04 {l} 0.04"/></geometry></collision></link>"#,
            l / 2.0
        )
    };
    let joint = |name: &str, p: &str, c: &str, y: f64| {
        format!(
            r#"<joint name="{name}" type="continuous"><parent link="{p}"/><child link="{c}"/><origin xyz="0 {y} 0"/><axis xyz="1 0 0"/></joint>"#
        )
    };
    parse_urdf(&format!(
        r#"<robot name="three"><link name="base"/>{}{}{}{}{}{}</robot>"#,
        link("l1", 0.5),
        link("l2", l2),
        link("l3", 0.5),
        joint("j1", "base", "l1", 0.0),
        joint("j2", "l1", "l2", 0.5),
        joint("j3", "l2", "l3", l2)
    ))
    .unwrap()
}

#[test]
fn two_spheres_known_distance_and_penetration() {
    let robot = parse_urdf(&format!(
        r#"<robot name="s"><link name="base"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
        <link name="a">{INERTIAL}</link>
        <link name="b">{INERTIAL}<collision><origin xyz="0 0 0.5"/><geometry><sphere radius="0.25"/></geometry></collision></link>
        <joint name="slide" type="prismatic"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
          <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="spin" type="continuous"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/></joint></robot>"#
    ))
    .unwrap();
    let (cm, mut ws) = model(&robot);
    assert_eq!(cm.n_pairs(), 1);
    // Centres 0.5 + s apart, radii 0.1 and 0.25.
    for s in [0.3, 0.0, -0.2] {
        let c = cm.check(&robot.model, &mut ws, &[s, 0.0]).unwrap();
        let expected = 0.5 + s - 0.35;
        assert!((c.min_clearance - expected).abs() < 1e-9, "s = {s}: {} vs {expected}", c.min_clearance);
        assert_eq!(c.in_contact(), expected <= 0.0);
        if expected < 0.0 {
            assert!((c.deepest.unwrap().depth + expected).abs() < 1e-9);
            assert_eq!(ws.contacts().len(), 1);
        }
    }
    // Spinning about x moves the sphere on a circle of radius 0.5 around the slide axis.
    let c = cm.check(&robot.model, &mut ws, &[0.0, std::f64::consts::FRAC_PI_2]).unwrap();
    let expected = 0.5f64.hypot(0.0) - 0.35;
    assert!((c.min_clearance - expected).abs() < 1e-9);
}

#[test]
fn three_link_arm_folded_back_collides_and_parallel_does_not() {
    let robot = three_link(0.2);
    let (cm, mut ws) = model(&robot);
    // Only l1–l3 is a non-adjacent pair.
    assert_eq!(cm.n_pairs(), 1);
    let half_pi = std::f64::consts::FRAC_PI_2;
    // l3 parallel to l1, 0.2 above it: 0.2 − 0.04 apart.
    let c = cm.check(&robot.model, &mut ws, &[0.3, half_pi, half_pi]).unwrap();
    assert!((c.min_clearance - 0.16).abs() < 1e-9, "{}", c.min_clearance);
    assert!(!c.in_contact());
    assert_eq!(cm.pair_names(c.closest.unwrap()), ("l1".into(), "l3".into()));
    // Folded further, l3 reaches through l1.
    let c = cm.check(&robot.model, &mut ws, &[0.3, half_pi, 2.5]).unwrap();
    assert!(c.in_contact() && c.deepest.unwrap().depth > 0.0, "{c:?}");
    // Straight: 0.2 gap along the arm (l1 ends at 0.5, l3 starts at 0.7).
    let c = cm.check(&robot.model, &mut ws, &[0.0, 0.0, 0.0]).unwrap();
    assert!((c.min_clearance - 0.2).abs() < 1e-9);
    // A disabled pair is not checked.
    let mut b = CollisionModelBuilder::new(&robot, &CollisionOptions::default()).unwrap();
    assert_eq!(b.disable_pair("l3", "l1").unwrap().build().n_pairs(), 0);
    assert!(b.disable_pair("l1", "nope").unwrap_err().to_string().contains("`nope`"));
    // The model built before is not changed by the builder.
    assert_eq!(cm.n_pairs(), 1);
}

#[test]
fn planar2_folded_has_no_self_pair_adjacent_links_are_skipped() {
    let robot = shipped("planar2");
    let (cm, mut ws) = model(&robot);
    assert_eq!(cm.links_with_shapes(), ["link1", "link2"]);
    assert_eq!(cm.n_pairs(), 0);
    let c = cm.check(&robot.model, &mut ws, &[0.0, 3.1]).unwrap();
    assert!(!c.in_contact() && c.min_clearance == f64::INFINITY);
}

#[test]
fn panda_clear_and_colliding_configurations() {
    let robot = shipped("panda");
    let (cm, mut ws) = model(&robot);
    assert!(cm.warnings().is_empty());
    assert_eq!(cm.n_shapes(), 13);
    // The coarse primitives of link 4 (sphere at joint 4) and link 6 overlap by 21 mm at every
    // configuration (both lie on joint 5's axis): a pair to disable, as an SRDF would.
    let ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    for q in [ready, [0.3, 0.2, -0.4, -1.0, 1.0, 2.5, -0.5]] {
        let c = cm.check(&robot.model, &mut ws, &q).unwrap();
        assert_eq!(cm.pair_names(c.closest.unwrap()), ("panda_link4".into(), "panda_link6".into()));
        assert!((c.deepest.unwrap().depth - 0.021).abs() < 1e-9, "{c:?}");
    }
    let cm = CollisionModelBuilder::new(&robot, &CollisionOptions::default())
        .unwrap()
        .disable_pair("panda_link4", "panda_link6")
        .unwrap()
        .build();
    let mut ws = CollisionWorkspace::new(&robot.model, &cm);
    // The ready pose is free: the closest pair is upper arm (link 2) and forearm (link 4).
    let c = cm.check(&robot.model, &mut ws, &ready).unwrap();
    assert!(!c.in_contact() && c.min_clearance > 0.01, "{c:?}");
    assert_eq!(cm.pair_names(c.closest.unwrap()), ("panda_link2".into(), "panda_link4".into()));
    // Elbow folded to its limit, shoulder and wrist forward: the hand (link 7) is in link 1.
    let c = cm.check(&robot.model, &mut ws, &[0.0, 0.5, 0.0, -3.0, 0.0, 0.5, 0.0]).unwrap();
    assert!(c.in_contact(), "{c:?}");
    assert_eq!(cm.pair_names(c.deepest.unwrap().pair), ("panda_link1".into(), "panda_link7".into()));
    assert!(c.deepest.unwrap().depth > 0.03);
}

#[test]
fn ur5_home_is_clear_and_folded_elbow_collides() {
    let robot = shipped("ur5");
    let (cm, mut ws) = model(&robot);
    assert!(cm.warnings().is_empty());
    let c = cm.check(&robot.model, &mut ws, &[0.0, -1.57, 1.57, -1.57, -1.57, 0.0]).unwrap();
    assert!(!c.in_contact(), "{c:?} {:?}", c.closest.map(|p| cm.pair_names(p)));
    let c = cm.check(&robot.model, &mut ws, &[0.0, -1.57, 3.0, 0.0, 0.0, 0.0]).unwrap();
    assert!(c.in_contact());
    assert_eq!(cm.pair_names(c.deepest.unwrap().pair), ("upper_arm_link".into(), "wrist_2_link".into()));
}

/// planar2 straight (q2 = 0) swung down by q1 = −ω t into the floor z ≤ −0.5: link 2's lower
/// edge reaches it when 0.9 sin φ + 0.02 cos φ = 0.5.
#[test]
fn planar2_swing_hits_floor_at_analytic_time() {
    let robot = shipped("planar2");
    let cm = CollisionModelBuilder::new(&robot, &CollisionOptions::default())
        .unwrap()
        .add_obstacle(Obstacle {
            name: "floor".into(),
            shape: ObstacleShape::Plane { normal: [0.0, 0.0, 1.0] },
            xyz: [0.0, 0.0, -0.5],
            rpy: [0.0; 3],
        })
        .unwrap()
        .build();
    let mut ws = CollisionWorkspace::new(&robot.model, &cm);
    let omega = 0.8;
    let (r, alpha) = (0.9f64.hypot(0.02), 0.02f64.atan2(0.9));
    let t_star = ((0.5 / r).asin() - alpha) / omega;
    let dt = 1e-3;
    let mut first = None;
    for k in 0..3000 {
        let t = k as f64 * dt;
        let c = cm.check(&robot.model, &mut ws, &[-omega * t, 0.0]).unwrap();
        if c.in_contact() {
            first = Some((t, c));
            break;
        }
    }
    let (t, c) = first.expect("the arm reaches the floor");
    assert!(t >= t_star && t - t_star <= dt + 1e-12, "first contact at {t}, analytic {t_star}");
    assert_eq!(cm.pair_names(c.deepest.unwrap().pair), ("link2".into(), "floor".into()));
    let phi = omega * t;
    let depth = 0.9 * phi.sin() + 0.02 * phi.cos() - 0.5;
    assert!((c.deepest.unwrap().depth - depth).abs() < 1e-9);
}

#[test]
fn obstacle_shapes_known_clearance() {
    let robot = three_link(0.2);
    let mut b = CollisionModelBuilder::new(&robot, &CollisionOptions::default()).unwrap();
    b.self_collision(false);
    // Straight arm along +y from 0 to 1.2, 0.04 thick; a sphere above its middle.
    b.add_obstacle(Obstacle { name: "ball".into(), shape: ObstacleShape::Sphere { radius: 0.1 }, xyz: [0.0, 0.25, 0.5], rpy: [0.0; 3] })
        .unwrap();
    b.add_obstacle(Obstacle {
        name: "post".into(),
        shape: ObstacleShape::Cylinder { radius: 0.05, length: 2.0 },
        xyz: [0.0, 1.5, 0.0],
        rpy: [0.0; 3],
    })
    .unwrap();
    b.add_obstacle(Obstacle {
        name: "crate".into(),
        shape: ObstacleShape::Box { size: [1.0, 1.0, 1.0] },
        xyz: [0.0, 0.0, -0.9],
        rpy: [0.0; 3],
    })
    .unwrap();
    let cm = b.build();
    // Self-collision off: only the 3 moving links × 3 obstacles.
    assert_eq!(cm.n_pairs(), 9);
    let mut ws = CollisionWorkspace::new(&robot.model, &cm);
    let c = cm.check(&robot.model, &mut ws, &[0.0, 0.0, 0.0]).unwrap();
    // Post: axis z at y = 1.5, radius 0.05; the arm's end face at y = 1.2: 0.25.
    // Ball: 0.5 − 0.02 − 0.1 = 0.38. Crate top at z = −0.4: 0.38.
    assert!((c.min_clearance - 0.25).abs() < 1e-9, "{c:?}");
    assert_eq!(cm.pair_names(c.closest.unwrap()), ("l3".into(), "post".into()));
    let bad = Obstacle { name: "x".into(), shape: ObstacleShape::Sphere { radius: -1.0 }, xyz: [0.0; 3], rpy: [0.0; 3] };
    assert!(b.add_obstacle(bad).unwrap_err().to_string().contains("obstacle `x`"));
    assert_eq!(b.build().obstacles().len(), 3);
}

#[test]
fn mass_properties_of_box_and_cylinder_match_closed_forms() {
    let rho = 1200.0;
    let (a, b, c) = (0.3, 0.2, 0.1);
    let bx = shape_mass_properties(&CollisionGeometry::Box { size: [a, b, c] }, rho).unwrap();
    let m = rho * a * b * c;
    assert!((bx.mass - m).abs() < 1e-12 * m);
    let expect = [m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0];
    for (k, e) in expect.iter().enumerate() {
        assert!((bx.inertia[(k, k)] - e).abs() < 1e-12, "{k}: {} vs {e}", bx.inertia[(k, k)]);
    }
    let (r, h) = (0.05, 0.4);
    let cy = shape_mass_properties(&CollisionGeometry::Cylinder { radius: r, length: h }, rho).unwrap();
    let m = rho * std::f64::consts::PI * r * r * h;
    assert!((cy.mass - m).abs() < 1e-9 * m);
    // URDF cylinder axis z: I_zz = m r²/2, I_xx = I_yy = m (3r² + h²)/12.
    let ixx = m * (3.0 * r * r + h * h) / 12.0;
    assert!((cy.inertia[(0, 0)] - ixx).abs() < 1e-9 * ixx);
    assert!((cy.inertia[(1, 1)] - ixx).abs() < 1e-9 * ixx);
    assert!((cy.inertia[(2, 2)] - m * r * r / 2.0).abs() < 1e-9 * m * r * r);
    assert!(cy.inertia[(0, 1)].abs() < 1e-12);
}

#[test]
fn inertia_fill_offsets_and_combines_shapes() {
    let xml = r#"<robot name="r"><link name="base"/>
      <link name="arm">
        <collision><origin xyz="0 0.25 0"/><geometry><box size="0.04 0.5 0.04"/></geometry></collision>
        <collision><origin xyz="0 0.5 0"/><geometry><sphere radius="0.05"/></geometry></collision>
      </link>
      <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="1 0 0"/></joint></robot>"#;
    // Strict by default: a massless moving link is an error.
    assert!(parse_urdf(xml).is_err());
    let rho = 1000.0;
    let robot = fjm_urdf::parse_urdf_filling_inertia(xml, &|_, c| inertia_from_geometry(c, rho)).unwrap();
    assert_eq!(robot.filled_inertia, ["arm"]);
    assert!(robot.warnings.iter().any(|w| w.contains("`arm`") && w.contains("collision geometry")));
    let li = inertia_from_geometry(&robot.collisions, rho).unwrap();
    let (mb, ms) = (rho * 0.04 * 0.5 * 0.04, rho * 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3));
    assert!((li.mass - (mb + ms)).abs() < 1e-9);
    assert!((li.com[1] - (mb * 0.25 + ms * 0.5) / (mb + ms)).abs() < 1e-12);
    assert!((robot.model.moving_mass() - (mb + ms)).abs() < 1e-9);
}

#[test]
fn missing_mesh_gets_a_warning() {
    let dir = std::env::temp_dir().join(format!("fjm-collision-mesh-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    // A tetrahedron as ASCII STL.
    let stl = "solid t\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0.1 0\nendloop\nendfacet\n\
               facet normal 0 0 0\nouter loop\nvertex 0 0 0.1\nvertex 0.1 0 0\nvertex 0 0.1 0\nendloop\nendfacet\nendsolid t\n";
    std::fs::write(dir.join("meshes/tet.stl"), stl).unwrap();
    let urdf = format!(
        r#"<robot name="m"><link name="base"><collision><geometry><mesh filename="package://mypkg/meshes/tet.stl"/></geometry></collision></link>
        <link name="a">{INERTIAL}<collision><geometry><mesh filename="meshes/absent.stl"/></geometry></collision></link>
        <link name="b">{INERTIAL}<collision><origin xyz="0.5 0 0"/><geometry><mesh filename="meshes/tet.stl" scale="2 2 2"/></geometry></collision></link>
        <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
        <joint name="j2" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#
    );
    let path = dir.join("m.urdf");
    std::fs::write(&path, urdf).unwrap();
    let robot = fjm_urdf::load_urdf(&path).unwrap();
    // Without a search path the package:// mesh cannot be resolved: a warning, never a silent drop.
    let cm = CollisionModel::new(&robot, &CollisionOptions::default()).unwrap();
    assert_eq!(cm.warnings().len(), 2, "{:?}", cm.warnings());
    assert!(cm.warnings().iter().any(|w| w.contains("link `a`") && w.contains("absent.stl") && w.contains("no collision shape")));
    assert!(cm.warnings().iter().any(|w| w.contains("link `base`") && w.contains("package://mypkg")));
    // With the search path, base and b have shapes: base tet at the origin, b's scaled tet at x = 0.5.
    let cm = CollisionModel::new(&robot, &CollisionOptions { mesh_paths: vec![dir.clone()] }).unwrap();
    assert_eq!(cm.warnings().len(), 1);
    assert_eq!(cm.links_with_shapes(), ["base", "b"]);
    let mut ws = CollisionWorkspace::new(&robot.model, &cm);
    let c = cm.check(&robot.model, &mut ws, &[0.0, 0.0]).unwrap();
    assert!((c.min_clearance - 0.4).abs() < 1e-9, "{c:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn srdf_disable_collisions_are_read() {
    let robot = shipped("panda");
    let n0 = CollisionModel::new(&robot, &CollisionOptions::default()).unwrap().n_pairs();
    let mut b = CollisionModelBuilder::new(&robot, &CollisionOptions::default()).unwrap();
    let srdf = r#"<?xml version="1.0"?><robot name="panda">
      <disable_collisions link1="panda_link4" link2="panda_link6" reason="Never"/>
      <disable_collisions link1="panda_link0" link2="panda_link2" reason="Never"/>
      <disable_collisions link1="panda_hand" link2="panda_link6" reason="Adjacent"/>
    </robot>"#;
    assert_eq!(b.disable_srdf(srdf).unwrap(), 2);
    let cm = b.build();
    // link4 × link6: 2 × 2 shapes; link0 × link2: 1 × 1.
    assert_eq!(cm.n_pairs(), n0 - 5);
    assert!(cm.warnings().iter().any(|w| w.contains("`panda_hand`") && w.contains("line 4")), "{:?}", cm.warnings());
    assert!(b.disable_srdf("<robot><disable_collisions link1=\"a\"/></robot>").unwrap_err().to_string().contains("link2"));
    assert!(b.disable_srdf("<robot").is_err());
    // From a file: a missing file and a bad one name the path.
    let missing = b.disable_srdf_file(std::path::Path::new("no/such.srdf")).unwrap_err().to_string();
    assert!(missing.starts_with("cannot read `no/such.srdf`"), "{missing}");
    let dir = std::env::temp_dir().join(format!("fjm-collision-srdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("bad.srdf"), "<robot").unwrap();
    let bad = b.disable_srdf_file(&dir.join("bad.srdf")).unwrap_err().to_string();
    assert!(bad.contains("bad.srdf`: SRDF: not well-formed XML"), "{bad}");
    std::fs::remove_dir_all(&dir).ok();
}
