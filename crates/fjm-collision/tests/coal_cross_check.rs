//! Signed distance of every primitive pair kind URDF has (box, sphere, cylinder, convex
//! mesh) in separated, touching, deeply interpenetrating and centre-inside configurations,
//! against closed forms and against coal (hpp-fcl, an independent implementation), to 1e-9 m.
//!
//! Fixture: tests/fixtures/coal/signed_distance.json and the convex mesh octahedron.stl, made
//! by scripts/coal_fixtures.py (its docs give the closed forms). Each case is built as a
//! robot whose fixed base carries shape A and whose second link carries shape B, so the URDF
//! conventions (origin rpy, cylinder axis z, mesh scale) are part of what is checked. The
//! reference is the closed form where there is one, else coal where its EPA converged (the
//! fixture marks the few cases where coal's EPA is inexact against the closed form: there
//! the closed form is the referee).
//!
//! One known limit on fjm's side: on separated pairs with a cylinder in a rotated pose,
//! parry's GJK stops up to 3.1e-9 m above coal (both report distances between points of the
//! shapes, so coal's smaller value is the closer one). Those cases are held to 5e-9 m and
//! counted; every other case to 1e-9 m.

use std::path::{Path, PathBuf};

use fjm_collision::{CollisionModel, CollisionOptions, CollisionWorkspace};
use serde_json::Value;

const TOL: f64 = 1e-9;
/// Separated rotated pairs with a cylinder (module docs).
const TOL_GJK_CYLINDER: f64 = 5e-9;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/coal")
}

fn geometry(g: &Value) -> String {
    if let Some(s) = g.get("box") {
        let s: Vec<f64> = s.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        format!(r#"<box size="{:?} {:?} {:?}"/>"#, s[0], s[1], s[2])
    } else if let Some(r) = g.get("sphere") {
        format!(r#"<sphere radius="{:?}"/>"#, r.as_f64().unwrap())
    } else if let Some(c) = g.get("cylinder") {
        format!(r#"<cylinder radius="{:?}" length="{:?}"/>"#, c["radius"].as_f64().unwrap(), c["length"].as_f64().unwrap())
    } else {
        let m = &g["mesh"];
        let s: Vec<f64> = m["scale"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        format!(r#"<mesh filename="{}" scale="{:?} {:?} {:?}"/>"#, m["filename"].as_str().unwrap(), s[0], s[1], s[2])
    }
}

fn collision(side: &Value) -> String {
    let v = |k: &str| -> String {
        side[k].as_array().unwrap().iter().map(|x| format!("{:?}", x.as_f64().unwrap())).collect::<Vec<_>>().join(" ")
    };
    format!(r#"<collision><origin xyz="{}" rpy="{}"/><geometry>{}</geometry></collision>"#, v("xyz"), v("rpy"), geometry(&side["geometry"]))
}

/// fjm's signed distance of one fixture case.
fn fjm_distance(case: &Value, dir: &Path) -> f64 {
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let urdf = format!(
        r#"<robot name="pair"><link name="base">{}</link><link name="a">{inertial}</link><link name="b">{inertial}{}</link>
        <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
        <joint name="j2" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#,
        collision(&case["a"]),
        collision(&case["b"])
    );
    let robot = fjm_urdf::parse_urdf(&urdf).unwrap();
    let cm = CollisionModel::new(&robot, &CollisionOptions { mesh_paths: vec![dir.to_path_buf()] }).unwrap();
    assert!(cm.warnings().is_empty(), "{:?}", cm.warnings());
    assert_eq!(cm.n_pairs(), 1);
    let mut ws = CollisionWorkspace::new(&robot.model, &cm);
    cm.check(&robot.model, &mut ws, &[0.0, 0.0]).min_clearance
}

#[test]
fn signed_distance_of_every_pair_kind_matches_closed_forms_and_coal() {
    let dir = fixtures();
    let fx: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("signed_distance.json")).unwrap()).unwrap();
    let cases = fx["cases"].as_array().unwrap();
    let (mut vs_closed, mut vs_coal, mut coal_inexact, mut gjk_cylinder) = (0, 0, 0, 0);
    let mut kinds = std::collections::BTreeSet::new();
    let mut failures = Vec::new();
    let mut worst: f64 = 0.0;
    for case in cases {
        let (ka, kb, conf) =
            (case["a"]["kind"].as_str().unwrap(), case["b"]["kind"].as_str().unwrap(), case["configuration"].as_str().unwrap());
        kinds.insert((ka, kb, conf.trim_end_matches("_rotated")));
        let ours = fjm_distance(case, &dir);
        let coal = case["coal"].as_f64().unwrap();
        let (want, referee) = match case["closed_form"].as_f64() {
            Some(cf) => {
                vs_closed += 1;
                if !case["coal_exact"].as_bool().unwrap() {
                    coal_inexact += 1;
                }
                (cf, "closed form")
            }
            None => {
                vs_coal += 1;
                (coal, "coal")
            }
        };
        let err = (ours - want).abs();
        worst = worst.max(err);
        let loose = conf == "separated_rotated" && (ka == "cylinder" || kb == "cylinder");
        if loose && err > TOL {
            gjk_cylinder += 1;
        }
        if err > if loose { TOL_GJK_CYLINDER } else { TOL } {
            failures.push(format!(
                "{ka}-{kb} {conf} at {}: fjm {ours:e}, {referee} {want:e} (coal {coal:e}), off by {err:.2e}",
                case["b"]["xyz"]
            ));
        }
    }
    println!(
        "{} cases ({vs_closed} against closed forms, {coal_inexact} of them where coal's EPA is inexact; {vs_coal} against coal); \
         largest difference {worst:.2e} m; {gjk_cylinder} separated rotated cylinder pairs beyond 1e-9 m",
        cases.len()
    );
    assert!(failures.is_empty(), "{} of {} cases off by more than the tolerance:\n{}", failures.len(), cases.len(), failures.join("\n"));
    assert!(gjk_cylinder <= 3, "{gjk_cylinder} separated rotated cylinder pairs beyond 1e-9 m");
    // Every pair kind in every configuration kind is covered.
    for (i, a) in ["box", "sphere", "cylinder", "convex"].iter().enumerate() {
        for b in &["box", "sphere", "cylinder", "convex"][i..] {
            for conf in ["separated", "touching", "deep", "centre_inside"] {
                assert!(kinds.contains(&(*a, *b, conf)), "{a}-{b} {conf} not covered");
            }
        }
    }
    assert!(vs_closed >= 60 && vs_coal >= 60, "{vs_closed} {vs_coal}");
}
