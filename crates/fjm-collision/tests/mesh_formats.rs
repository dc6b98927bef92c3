//! Collision meshes as vendors ship them: COLLADA (.dae) and OBJ besides STL, on real files
//! of the PyPI package example-robot-data 6.0.0 committed under
//! tests/fixtures/example-robot-data (with their licences): the TIAGo arm link 4 collision mesh, shipped both as DAE and as STL, and
//! the quadruped's unit cube and sphere OBJ (which its URDF scales into a box and a ball).
//! Each gives the clearances coal gives reading the same file with assimp (the TIAGo's DAE
//! and STL are not the same geometry: the DAE reaches 76 mm further along −x); an OBJ cube
//! scaled by the URDF `scale` gives those of the box primitive it stands for; the Hector
//! quadrotor's DAE and STL twins (the same geometry) give the same clearances.

use std::path::{Path, PathBuf};

use fjm_collision::{CollisionModel, CollisionOptions, CollisionWorkspace};

/// Against coal (measured: ≤ 3e-16 m; both readers take the files' f32 vertices).
const TOL: f64 = 1e-9;

fn meshes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/example-robot-data/robots")
}

/// A robot whose base carries `geometry` and whose moving link carries a ball of radius 0.02
/// at `ball` (world coordinates at q = 0).
fn clearance(geometry: &str, ball: [f64; 3]) -> f64 {
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let urdf = format!(
        r#"<robot name="m"><link name="base"><collision><origin xyz="0 0 0" rpy="0.1 -0.2 0.3"/><geometry>{geometry}</geometry></collision></link>
        <link name="a">{inertial}</link>
        <link name="b">{inertial}<collision><origin xyz="{} {} {}"/><geometry><sphere radius="0.02"/></geometry></collision></link>
        <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
        <joint name="j2" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#,
        ball[0], ball[1], ball[2]
    );
    let robot = fjm_urdf::parse_urdf(&urdf).unwrap();
    let cm = CollisionModel::new(&robot, &CollisionOptions { mesh_paths: vec![meshes()] }).unwrap();
    assert!(cm.warnings().is_empty(), "{:?}", cm.warnings());
    assert_eq!(cm.n_pairs(), 1);
    let mut ws = CollisionWorkspace::new(&robot.model, &cm);
    cm.check(&robot.model, &mut ws, &[0.0, 0.0]).unwrap().min_clearance
}

/// Ball positions around a shape of size ~`r`: far, near, in contact, at the centre.
fn probes(r: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for s in [3.0, 1.5, 1.1, 0.9, 0.6, 0.3, 0.0] {
        for d in [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.577, 0.577, -0.577]] {
            out.push([s * r * d[0], s * r * d[1], s * r * d[2]]);
        }
    }
    out
}

/// Every fixture mesh (DAE, STL, OBJ) against coal 3.0.3, which reads them with assimp
/// (tests/fixtures/coal/signed_distance.json, `meshes`, made by scripts/coal_fixtures.py): the
/// convex hull of the file's vertices, scaled, at 28 ball positions from far away to the
/// centre.
#[test]
fn dae_stl_and_obj_meshes_match_coal_reading_them_with_assimp() {
    let fx: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(meshes().join("../../coal/signed_distance.json")).unwrap()).unwrap();
    let mut formats = std::collections::BTreeSet::new();
    for m in fx["meshes"].as_array().unwrap() {
        let file = m["file"].as_str().unwrap();
        formats.insert(file.rsplit('.').next().unwrap().to_ascii_lowercase());
        let scale: Vec<f64> = m["scale"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        let geometry = format!(r#"<mesh filename="package://{file}" scale="{:?} {:?} {:?}"/>"#, scale[0], scale[1], scale[2]);
        let (mut worst, mut contacts) = (0.0f64, 0);
        for (p, want) in m["probes"].as_array().unwrap().iter().zip(m["coal"].as_array().unwrap()) {
            let p: Vec<f64> = p.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            let (got, want) = (clearance(&geometry, [p[0], p[1], p[2]]), want.as_f64().unwrap());
            worst = worst.max((got - want).abs());
            contacts += usize::from(want <= 0.0);
            assert!((got - want).abs() < TOL, "{file}, ball at {p:?}: fjm {got}, coal {want}");
        }
        assert!((4..28).contains(&contacts), "{file}: {contacts} contacts");
        println!("{file}: largest difference to coal {worst:.2e} m over 28 positions ({contacts} in contact)");
    }
    assert_eq!(formats.into_iter().collect::<Vec<_>>(), ["dae", "obj", "stl"]);
}

#[test]
fn obj_meshes_scaled_by_the_urdf_match_their_primitives() {
    let cube = r#"<mesh filename="package://quadruped_description/urdf/cube.obj" scale="0.2 0.4 0.05"/>"#;
    let bx = r#"<box size="0.2 0.4 0.05"/>"#;
    for p in probes(0.15) {
        let (a, b) = (clearance(cube, p), clearance(bx, p));
        assert!((a - b).abs() < 1e-9, "ball at {p:?}: OBJ cube {a}, box {b}");
    }
    // The sphere OBJ is a polyhedron inscribed in the ball: never closer, and within its
    // facet depth.
    let sphere = r#"<mesh filename="package://quadruped_description/urdf/sphere.obj" scale="0.025 0.025 0.025"/>"#;
    let ball = r#"<sphere radius="0.025"/>"#;
    for p in probes(0.03) {
        let (a, b) = (clearance(sphere, p), clearance(ball, p));
        assert!(a >= b - 1e-9 && a - b < 3e-3, "ball at {p:?}: OBJ sphere {a}, sphere {b}");
    }
}

/// A vendor robot shipping one mesh as COLLADA and STL: the Hector quadrotor base
/// (example-robot-data 6.0.0, `hector_description`, BSD), whose URDF draws the DAE and
/// collides with the STL. The two files are the same geometry written at different
/// precisions: every vertex of one lies within `gap` of a vertex of the other (measured here:
/// 1.8e-7 m, the DAE's printed digits), so the convex hulls, and the clearance to a ball at
/// each of the 28 probe positions, agree to within that (measured: 1.7e-7 m).
#[test]
fn dae_twin_of_an_stl_mesh_gives_the_same_clearance() {
    let dir = meshes().join("hector_description/meshes/quadrotor");
    let read = |ext: &str| {
        let path = dir.join(format!("quadrotor_base.{ext}"));
        let tris = fjm_collision::mesh::read_triangles(&std::fs::read(&path).unwrap(), ext, &path).unwrap();
        tris.into_iter().flatten().collect::<Vec<[f64; 3]>>()
    };
    let (dae, stl) = (read("dae"), read("stl"));
    let nearest = |p: &[f64; 3], set: &[[f64; 3]]| {
        set.iter().map(|q| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()).fold(f64::INFINITY, f64::min)
    };
    let gap = dae.iter().map(|p| nearest(p, &stl)).chain(stl.iter().map(|p| nearest(p, &dae))).fold(0.0, f64::max);
    assert!(gap < 2e-7, "the twins differ by {gap} m");
    let (mut worst, mut contacts) = (0.0f64, 0);
    for p in probes(0.4) {
        let geometry = |ext: &str| format!(r#"<mesh filename="package://hector_description/meshes/quadrotor/quadrotor_base.{ext}"/>"#);
        let (a, b) = (clearance(&geometry("dae"), p), clearance(&geometry("stl"), p));
        worst = worst.max((a - b).abs());
        contacts += usize::from(b <= 0.0);
        assert!((a - b).abs() <= gap + 1e-12, "ball at {p:?}: DAE {a}, STL {b} (vertex gap {gap:.2e})");
    }
    assert!((4..28).contains(&contacts), "{contacts} contacts");
    println!(
        "Hector quadrotor base, DAE vs STL: vertex gap {gap:.2e} m, largest clearance difference {worst:.2e} m ({contacts} in contact)"
    );
}
