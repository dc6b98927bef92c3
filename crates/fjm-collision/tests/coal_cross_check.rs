//! Signed distance of every primitive pair kind URDF has (box, sphere, cylinder, convex
//! mesh) in separated, touching, deeply interpenetrating and centre-inside configurations,
//! against closed forms, an exact support-function referee and coal (hpp-fcl, an independent
//! implementation), to 1e-9 m, every case.
//!
//! Fixture: tests/fixtures/coal/signed_distance.json and the convex mesh octahedron.stl, made
//! by scripts/coal_fixtures.py (its docs give the closed forms; scripts/support_referee.py the
//! referee: the minimum over unit directions of the overlap of the two support intervals,
//! searched over every kind of minimiser, equal to the closed forms to 1e-16 m). Each case is
//! built as a robot whose fixed base carries shape A and whose second link carries shape B, so
//! the URDF conventions (origin rpy, cylinder axis z, mesh scale) are part of what is checked.
//! The reference is the closed form where there is one, else the referee; fjm is also held to
//! coal wherever coal is exact (the fixture marks the three cylinder–cylinder cases where
//! coal's EPA stops early, up to 2.3e-6 m off the closed form, `coal_exact: false`).

use std::path::{Path, PathBuf};

use fjm_collision::{CollisionModel, CollisionOptions, CollisionWorkspace};
use serde_json::Value;

const TOL: f64 = 1e-9;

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
    cm.check(&robot.model, &mut ws, &[0.0, 0.0]).unwrap().min_clearance
}

#[test]
fn signed_distance_of_every_pair_kind_matches_closed_forms_referee_and_coal() {
    let dir = fixtures();
    let fx: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("signed_distance.json")).unwrap()).unwrap();
    let cases = fx["cases"].as_array().unwrap();
    let (mut vs_closed, mut vs_referee, mut vs_coal, mut coal_inexact) = (0, 0, 0, 0);
    let mut kinds = std::collections::BTreeSet::new();
    let mut failures = Vec::new();
    let (mut worst, mut worst_coal): (f64, f64) = (0.0, 0.0);
    for case in cases {
        let (ka, kb, conf) =
            (case["a"]["kind"].as_str().unwrap(), case["b"]["kind"].as_str().unwrap(), case["configuration"].as_str().unwrap());
        kinds.insert((ka, kb, conf.trim_end_matches("_rotated")));
        let ours = fjm_distance(case, &dir);
        let coal = case["coal"].as_f64().unwrap();
        let referee = case["referee"].as_f64().unwrap();
        let (want, name) = match case["closed_form"].as_f64() {
            Some(cf) => {
                vs_closed += 1;
                (cf, "closed form")
            }
            None => {
                vs_referee += 1;
                (referee, "referee")
            }
        };
        let err = (ours - want).abs();
        worst = worst.max(err);
        let at = &case["b"]["xyz"];
        if err > TOL {
            failures.push(format!("{ka}-{kb} {conf} at {at}: fjm {ours:e}, {name} {want:e} (coal {coal:e}), off by {err:.2e}"));
        }
        if case["coal_exact"].as_bool().unwrap() {
            vs_coal += 1;
            worst_coal = worst_coal.max((ours - coal).abs());
            if (ours - coal).abs() > TOL {
                failures.push(format!("{ka}-{kb} {conf} at {at}: fjm {ours:e}, coal {coal:e}, off by {:.2e}", (ours - coal).abs()));
            }
        } else {
            coal_inexact += 1;
        }
    }
    println!(
        "{} cases: {vs_closed} against closed forms, {vs_referee} against the referee, largest difference {worst:.2e} m; \
         {vs_coal} against coal, largest difference {worst_coal:.2e} m ({coal_inexact} where coal's EPA is inexact)",
        cases.len()
    );
    assert!(failures.is_empty(), "{} failures in {} cases:\n{}", failures.len(), cases.len(), failures.join("\n"));
    // Every pair kind in every configuration kind is covered.
    for (i, a) in ["box", "sphere", "cylinder", "convex"].iter().enumerate() {
        for b in &["box", "sphere", "cylinder", "convex"][i..] {
            for conf in ["separated", "touching", "deep", "centre_inside"] {
                assert!(kinds.contains(&(*a, *b, conf)), "{a}-{b} {conf} not covered");
            }
        }
    }
    assert!(vs_closed >= 60 && vs_referee >= 60 && coal_inexact <= 3, "{vs_closed} {vs_referee} {coal_inexact}");
}
