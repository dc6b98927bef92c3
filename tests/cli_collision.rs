//! `fjm check ROBOT.urdf --q Q`: clearance and contacts at a configuration;
//! `--inertia-from-geometry DENSITY`.

use fjm_testkit::cli::{arg, fjm};
use fjm_testkit::fixtures::robot_urdf;

fn robot(name: &str) -> String {
    arg(&robot_urdf(name))
}

#[test]
fn check_q_reports_clearance_and_contacts_of_the_panda() {
    let o = fjm(&["check", &robot("panda"), "--q", "0,-0.785,0,-2.356,0,1.571,0.785", "--disable-pair", "panda_link4,panda_link6"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("13 shapes on 8 links, 49 pairs checked"), "{s}");
    assert!(s.contains("between `panda_link2` and `panda_link4`"), "{s}");
    assert!(s.contains("in collision: no"), "{s}");

    let o = fjm(&["check", &robot("panda"), "--q", "0,0.5,0,-3,0,0.5,0"]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("in collision (3 pairs)") && s.contains("`panda_link1` - `panda_link7`: penetration depth 0.049"), "{s}");
}

#[test]
fn check_q_bad_inputs_exit_2() {
    for (args, needle) in [
        (vec!["--q", "0,1"], "expected 7 values"),
        (vec!["--q", "0,0,0,0,0,0,x"], "--q: value 7 (`x`) is not a number"),
        (vec!["--q", "0,0,0,-1,0,1,0", "--disable-pair", "panda_link1"], "LINK_A,LINK_B"),
        (vec!["--q", "0,0,0,-1,0,1,0", "--disable-pair", "panda_link1,nope"], "link `nope` does not exist"),
        (vec!["--inertia-from-geometry", "-3"], "a density [kg/m^3] must lie in"),
    ] {
        let mut a = vec!["check".to_string(), robot("panda")];
        a.extend(args.iter().map(|s| s.to_string()));
        let o = fjm(&a.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(needle) && e.trim().lines().count() == 1, "{args:?}: {e}");
    }
}

#[test]
fn inertia_from_geometry_is_opt_in_and_reported() {
    let dir = std::env::temp_dir().join(format!("fjm-cli-collision-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("noinertial.urdf");
    std::fs::write(
        &path,
        r#"<robot name="n"><link name="base"/>
        <link name="arm"><collision><origin xyz="0 0.25 0"/><geometry><box size="0.04 0.5 0.04"/></geometry></collision></link>
        <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="1 0 0"/></joint></robot>"#,
    )
    .unwrap();
    let p = path.display().to_string();
    let o = fjm(&["check", &p]);
    assert_eq!(o.status.code(), Some(2));
    let o = fjm(&["check", &p, "--inertia-from-geometry", "1000", "--q", "0.3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    // 1000 kg/m^3 * 0.04 * 0.5 * 0.04 m^3 = 0.8 kg.
    assert!(s.contains("total moving mass: 0.800 kg") && s.contains("inertia from collision geometry: arm"), "{s}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn run_prints_the_collision_lines_of_a_scenario_with_the_section() {
    let dir = std::env::temp_dir().join(format!("fjm-cli-collision-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sc = dir.join("swing.toml");
    let section = "[collision]\nstop_at_first_contact = true\n\
                   obstacles = [{ kind = \"box\", name = \"floor\", size = [2.0, 2.0, 0.2], xyz = [0.0, 0.0, -0.6] }]\n";
    std::fs::write(&sc, fjm_testkit::scenario::planar2_swing(section)).unwrap();
    let out = dir.join("out");
    let o = fjm(&["run", &sc.display().to_string(), "--out", &out.display().to_string()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("first contact") && s.contains("link2 – floor") && s.contains("(run stopped)"), "{s}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn check_srdf_disables_its_pairs() {
    let dir = std::env::temp_dir().join(format!("fjm-cli-collision-srdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let srdf = dir.join("panda.srdf");
    std::fs::write(&srdf, r#"<robot name="panda"><disable_collisions link1="panda_link4" link2="panda_link6" reason="Never"/></robot>"#)
        .unwrap();
    let o = fjm(&["check", &robot("panda"), "--q", "0,-0.785,0,-2.356,0,1.571,0.785", "--srdf", &srdf.display().to_string()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("49 pairs checked") && s.contains("in collision: no"), "{s}");
    let o = fjm(&["check", &robot("panda"), "--q", "0,0,0,-1,0,1,0", "--srdf", "no/such.srdf"]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn check_json_reports_clearance_and_contacts_at_full_precision_with_the_shipped_srdf() {
    let srdf = format!("{}/robots/panda/panda.srdf", env!("CARGO_MANIFEST_DIR"));
    // Folded: link4–link6 interpenetrate (disabled by the shipped SRDF); without it, a contact.
    let q = "0,-0.785,0,-2.356,0,1.571,0.785";
    let o = fjm(&["check", &robot("panda"), "--q", q, "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["collision"];
    assert_eq!(c["in_collision"], true, "{c}");
    let contact = &c["contacts"][0];
    assert_eq!(contact["links"], serde_json::json!(["panda_link4", "panda_link6"]), "{c}");
    let depth = contact["depth"].as_f64().unwrap();
    assert!(depth > 0.01 && depth < 0.05, "{depth}");
    // More digits than the text report's six decimals: every digit, the library's f64 itself.
    assert!(contact["depth"].to_string().len() > 10, "{}", contact["depth"]);
    let panda = fjm_urdf::load_urdf(&robot_urdf("panda")).unwrap();
    let cm = fjm_collision::CollisionModel::new(&panda, &fjm_collision::CollisionOptions::default()).unwrap();
    let mut ws = fjm_collision::CollisionWorkspace::new(&panda.model, &cm);
    let qv: Vec<f64> = q.split(',').map(|x| x.parse().unwrap()).collect();
    let lib = cm.check(&panda.model, &mut ws, &qv).unwrap();
    assert_eq!(c["min_clearance"].as_f64().unwrap(), lib.min_clearance);
    assert_eq!(depth, ws.contacts()[0].depth);
    assert!(c["min_clearance"].as_f64().unwrap() < 0.0);
    // The shipped SRDF parses and removes that pair.
    let o = fjm(&["check", &robot("panda"), "--q", q, "--srdf", &srdf, "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["collision"]["in_collision"], false, "{}", v["collision"]);
    assert_eq!(v["collision"]["pairs_checked"], 49);
    assert!(v["collision"]["min_clearance"].as_f64().unwrap() > 0.0);
}
