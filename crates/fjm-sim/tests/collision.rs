//! Issue 6: the `[collision]` section. planar2 tracking a downward swing into a box: the first
//! contact time against the analytic time of the reference; no section, no collision work;
//! stop at first contact; one test per bad key.

mod common;

use common::{repo, scratch};
use fjm_sim::{evaluate, execute, ExecuteOptions, LoadedScenario, ScenarioError};

/// planar2 started on the reference q1_d = −A sin(ω t), q2_d = 0 (arm straight), a 0.2 m
/// thick box whose top face is at z = −0.5; `collision` is the section's body.
fn scenario(collision: &str) -> String {
    fjm_testkit::scenario::planar2_swing(collision)
}

const FLOOR: &str = r#"[collision]
obstacles = [{ kind = "box", name = "floor", size = [2.0, 2.0, 0.2], xyz = [0.0, 0.0, -0.6] }]
"#;

fn load(text: &str) -> Result<LoadedScenario, ScenarioError> {
    LoadedScenario::from_toml_str(text, "swing.toml", repo())
}

/// Link 2's lower edge (0.9 m arm, 0.02 m half thickness) reaches z = −0.5 when
/// 0.9 sin φ + 0.02 cos φ = 0.5, with φ = 0.8 sin t.
fn analytic_contact_time() -> f64 {
    let (r, alpha) = (0.9f64.hypot(0.02), 0.02f64.atan2(0.9));
    let phi = (0.5 / r).asin() - alpha;
    (phi / 0.8).asin()
}

#[test]
fn planar2_swing_into_a_box_first_contact_at_the_analytic_time() {
    let ev = evaluate(&load(&scenario(FLOOR)).unwrap()).unwrap();
    assert!(ev.divergence.is_none());
    let c = ev.collision.expect("collision summary");
    let first = c.first_contact.as_ref().expect("the arm reaches the box");
    let t_star = analytic_contact_time();
    // Checked every sample (0.5 ms); the arm tracks the reference to far below that.
    assert!(first.t >= t_star - 1e-4 && first.t - t_star <= 5e-4 + 1e-4, "first contact at {}, analytic {t_star}", first.t);
    assert_eq!(first.links, ["link2".to_string(), "floor".to_string()]);
    assert!(first.penetration_depth >= 0.0 && first.penetration_depth < 1e-3);
    assert_eq!(c.checks, ev.record.len());
    assert_eq!(c.pairs, 2);
    assert!(c.min_clearance.unwrap() < 0.0 && c.min_clearance_pair.as_ref().unwrap()[1] == "floor");
    assert!(!c.stopped_at_first_contact);
}

#[test]
fn stop_at_first_contact_ends_the_record_there_and_check_every_thins_the_checks() {
    let text = scenario(&format!("{FLOOR}stop_at_first_contact = true\ncheck_every = 4\n"));
    let ev = evaluate(&load(&text).unwrap()).unwrap();
    let c = ev.collision.unwrap();
    let t = c.first_contact.as_ref().unwrap().t;
    assert!(c.stopped_at_first_contact);
    assert_eq!(*ev.record.t.last().unwrap(), t);
    assert_eq!(c.checks, (ev.record.len() - 1) / 4 + 1);
    // Checked every 4th sample: within 4 periods of the analytic time.
    assert!(t >= analytic_contact_time() - 1e-4 && t - analytic_contact_time() <= 2e-3 + 1e-4, "{t}");
}

#[test]
fn summary_json_has_the_collision_entry_only_with_the_section() {
    for (section, present) in [(FLOOR, true), ("", false)] {
        let dir = scratch(if present { "coll-yes" } else { "coll-no" });
        execute(
            &load(&scenario(section)).unwrap(),
            &ExecuteOptions { out_dir: dir.clone(), plots: Some(false), force: false, ..Default::default() },
        )
        .unwrap();
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
        assert_eq!(v.get("collision").is_some(), present, "{section}");
        if present {
            let c = &v["collision"];
            assert!(c["first_contact"]["t"].is_f64() && c["first_contact"]["links"][0] == "link2");
            assert!(c["min_clearance"].is_f64() && c["checks"].as_u64().unwrap() > 0);
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}

#[test]
fn no_pair_no_contact_gives_nulls() {
    // Self-collision only: planar2's two links are adjacent, so there is nothing to check.
    let ev = evaluate(&load(&scenario("[collision]\nself_collision = true\n")).unwrap()).unwrap();
    let c = ev.collision.unwrap();
    assert!(c.first_contact.is_none() && c.min_clearance.is_none() && c.pairs == 0);
}

#[test]
fn bad_collision_keys_are_named() {
    for (section, key, needle) in [
        ("[collision]\ncheck_every = 0\n", "collision.check_every", "≥ 1"),
        ("[collision]\ndisabled_pairs = [[\"link1\", \"nope\"]]\n", "collision.disabled_pairs[0]", "`nope`"),
        ("[collision]\nobstacles = [{ kind = \"sphere\", radius = -1.0 }]\n", "collision.obstacles[0]", "radius"),
        ("[collision]\nobstacles = [{ kind = \"plane\", normal = [0.0, 0.0, 0.0] }]\n", "collision.obstacles[0]", "normal"),
        ("[collision]\nobstacles = [{ kind = \"cone\", radius = 1.0 }]\n", "collision.obstacles", "cone"),
        ("[collision]\ncheck_evry = 2\n", "collision.check_evry", "unknown key"),
        ("[collision]\nobstacles = [{ kind = \"box\", size = [1.0, 1.0, 1.0], radius = 2.0 }]\n", "collision.obstacles", "radius"),
    ] {
        let e = match load(&scenario(section)) {
            Err(e) => e,
            Ok(l) => l.collision_monitor().expect_err(section),
        };
        let msg = e.to_string();
        assert!(e.key().starts_with(key) && msg.contains(needle), "{section}: key `{}`: {msg}", e.key());
    }
}

#[test]
fn srdf_pairs_are_disabled_and_a_missing_srdf_is_named() {
    let dir = scratch("coll-srdf");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("p.srdf"), r#"<robot name="planar2"><disable_collisions link1="link2" link2="link1"/></robot>"#).unwrap();
    let text = scenario(&format!("{FLOOR}srdf = \"p.srdf\"\n"));
    let l = LoadedScenario::from_toml_str(&text, "swing.toml", &dir).unwrap();
    assert!(l.collision_monitor().unwrap().is_some());
    let text = scenario(&format!("{FLOOR}srdf = \"missing.srdf\"\n"));
    let e = LoadedScenario::from_toml_str(&text, "swing.toml", &dir).unwrap().collision_monitor().unwrap_err();
    assert!(e.key() == "collision.srdf" && e.to_string().contains("missing.srdf"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A run that diverges (a destabilising disturbance) with collision checks on every sample
/// ends with the divergence, not a panic in the checks; the samples and the collision
/// statistics up to it are kept, in `summary.json` too.
#[test]
fn a_diverging_run_with_collision_checks_ends_with_the_divergence() {
    let diverge = "[disturbances]\nlink_uncertainty = [{ kind = \"state_norm\", c = -1e3 }, { kind = \"zero\" }]\n";
    let l = load(&scenario(&format!("{FLOOR}{diverge}"))).unwrap();
    let ev = evaluate(&l).unwrap();
    let d = ev.divergence.as_ref().expect("the run diverges");
    assert!(matches!(d, fjm_sim::Divergence::State { .. }), "{d}");
    assert!(ev.record.len() > 1 && ev.record.len() < 2001, "{} samples", ev.record.len());
    let c = ev.collision.as_ref().expect("collision summary");
    assert_eq!(c.checks, ev.record.len());
    assert!(c.min_clearance.is_some_and(f64::is_finite));
    let dir = scratch("coll-diverge");
    let rep = execute(&l, &ExecuteOptions { out_dir: dir.clone(), plots: Some(false), force: false, ..Default::default() }).unwrap();
    assert_eq!(rep.summary.status, fjm_sim::Status::Diverged);
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["status"], "diverged");
    assert_eq!(v["error"]["kind"], "state");
    assert_eq!(v["collision"]["checks"].as_u64().unwrap() as usize, ev.record.len());
    std::fs::remove_dir_all(&dir).ok();
}

/// The monitor given a non-finite state (what a diverged run holds) returns the check's error
/// naming the joint, keeps its statistics, and the error becomes the run's divergence naming
/// the state column; a state thrown out of reach is a divergence too.
#[test]
fn the_monitor_reports_a_non_finite_state_as_an_error_not_a_panic() {
    let l = load(&scenario(FLOOR)).unwrap();
    let mut m = l.collision_monitor().unwrap().expect("a [collision] section");
    assert_eq!(m.sample(0, 0.0, &[0.0, 0.0]), Ok(false));
    let before = m.summary();
    let e = m.sample(1, 0.001, &[0.1, f64::NAN]).unwrap_err();
    assert!(matches!(e, fjm_collision::CheckError::NonFinite { index: 1, .. }), "{e:?}");
    assert_eq!(m.summary(), before, "a failed check leaves the statistics as they were");
    let names: Vec<String> = ["q_1", "q_2", "theta_1", "theta_2"].iter().map(|s| s.to_string()).collect();
    let d = fjm_sim::Divergence::from_check(0.001, e, &names);
    assert_eq!(d, fjm_sim::Divergence::State { t: 0.001, index: 1, name: "q_2".into() });
    assert!(d.to_string().contains("`q_2`"), "{d}");
    let e = m.sample(2, 0.002, &[f64::INFINITY, 0.0]).unwrap_err();
    assert!(matches!(e, fjm_collision::CheckError::NonFinite { index: 0, .. }), "{e:?}");
    // A shape thrown out of reach (a runaway prismatic joint) is a divergence of its own kind.
    let far = fjm_collision::CheckError::OutOfReach { link: "slider".into(), distance: 1e200, max: fjm_collision::MAX_REACH };
    let d = fjm_sim::Divergence::from_check(0.004, far, &names);
    assert!(matches!(&d, fjm_sim::Divergence::Collision { t, reason } if *t == 0.004 && reason.contains("link `slider`")), "{d:?}");
    assert!(d.to_string().starts_with("diverged: collision check: link `slider` is 1e200 m"), "{d}");
    // Still usable afterwards.
    assert_eq!(m.sample(3, 0.003, &[0.0, 0.0]), Ok(false));
    assert_eq!(m.summary().checks, 2);
}
