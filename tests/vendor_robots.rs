//! Robots fjm was not tuned for (example-robot-data URDFs copied under robots/vendor/, drive
//! files written from docs/drive-file.md by scripts/vendor_scenarios.py), with every controller
//! gain at its default: the shipped scenarios/vendor/ sine runs track, and the pre-run
//! sampled-data check agrees with what the simulation does.
//!
//! Targets (issue "any robot, first run"): link RMS after 2 s ≤ 1e-4 rad nominal, ≤ 1e-3 rad
//! disturbed and perturbed, nothing diverges. To keep CI short the runs here are 6 s instead of
//! 10 s (the disturbance's motor step starts at 4 s, so it is inside the window); the 10 s
//! numbers are in docs/results.md.

use std::path::PathBuf;
use std::process::Command;
use std::sync::Mutex;

use fjm::sim::{evaluate, precheck, LoadedScenario};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The robots whose default design the check accepts, and the targets they must meet.
const TRACKING: &[&str] = &["ur10", "ur3", "kinova", "xarm7", "z1", "talos_arm", "baxter"];

fn shortened(path: &str, duration: f64) -> LoadedScenario {
    let loaded = LoadedScenario::from_path(repo().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut sc = loaded.scenario.clone();
    sc.timing.duration = duration;
    loaded.with_scenario(sc)
}

#[test]
fn vendor_robots_track_with_default_gains() {
    let cases: Vec<(String, f64)> = TRACKING
        .iter()
        .flat_map(|r| {
            [
                (format!("scenarios/vendor/{r}_sine_nominal.toml"), 1e-4),
                (format!("scenarios/vendor/{r}_sine_disturbed.toml"), 1e-3),
                (format!("scenarios/vendor/{r}_sine_perturbed.toml"), 1e-3),
            ]
        })
        .collect();
    let failures = Mutex::new(Vec::new());
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some((path, target)) = cases.get(k) else { break };
                let loaded = shortened(path, 6.0);
                let pre = precheck(&loaded).unwrap_or_else(|e| panic!("{path}: {e}"));
                let fjm::sim::Evaluation { metrics, divergence, .. } = evaluate(&loaded).unwrap_or_else(|e| panic!("{path}: {e}"));
                let rms = metrics.link_error.rms_after_transient.unwrap_or(f64::INFINITY);
                let mut f = failures.lock().unwrap();
                if !pre.passed() {
                    f.push(format!("{path}: pre-run check refused the default design: {}", pre.line()));
                }
                if let Some(d) = divergence {
                    f.push(format!("{path}: {d}"));
                } else if rms.is_nan() || rms > *target {
                    f.push(format!("{path}: link RMS after 2 s = {rms:.3e} > {target:.0e}"));
                }
            });
        }
    });
    let f = failures.into_inner().unwrap();
    assert!(f.is_empty(), "{}", f.join("\n"));
}

fn fjm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fjm")).args(args).current_dir(repo()).output().expect("runs fjm")
}

fn scenario_with_controller(src: &str, controller: &str, dir: &std::path::Path) -> PathBuf {
    let text = std::fs::read_to_string(repo().join(src)).unwrap();
    let robots = repo().join("robots").display().to_string();
    let text = text.replace("../../robots", &robots).replace("[controller]\nkind = \"rafsmc\"\n", &format!("[controller]\n{controller}\n"));
    let text = text.replace("duration = 10.0", "duration = 1.0");
    let p = dir.join("scenario.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn precheck_refuses_a_design_that_diverges_and_force_shows_it() {
    // κ = 2.5 with the pole limit off: the UR10's wrist poles at |λ| Ts ≈ 1.1.
    let dir = std::env::temp_dir().join(format!("fjm-vendor-refuse-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sc = scenario_with_controller(
        "scenarios/vendor/ur10_sine_nominal.toml",
        "kind = \"rafsmc\"\nsurface = { kind = \"scaled\", kappa = 2.5, pole_limit = 1e6 }",
        &dir,
    );
    let out_dir = dir.join("out");
    let o = fjm(&["run", sc.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--no-plots"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(err.contains("unstable") && err.contains("wrist") && err.contains("fix:"), "{err}");
    assert!(!out_dir.join("summary.json").exists(), "nothing runs when refused");
    // --force runs it, and it diverges within milliseconds.
    let o = fjm(&["run", sc.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--no-plots", "--force", "--quiet"]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "diverged");
    assert!(s["error"]["t"].as_f64().unwrap() < 0.05, "{}", s["error"]);
    assert_eq!(s["precheck"]["report"]["verdict"], "unstable");
    // The suggested fix (the default surface) is accepted and runs.
    let sc = scenario_with_controller("scenarios/vendor/ur10_sine_nominal.toml", "kind = \"rafsmc\"", &dir);
    let o = fjm(&["run", sc.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--no-plots", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["precheck"]["report"]["verdict"], "stable");
    // No limit in these drive files: the summary says so per joint.
    assert_eq!(s["robot"]["input_limits"], serde_json::json!([null, null, null, null, null, null]), "{}", s["robot"]);
    // A limit for every joint: reported with its unit, and the saturation fraction beside it
    // (whether RAFSMC then tracks depends on the limit: docs/results.md, open).
    let text = std::fs::read_to_string(&sc).unwrap() + "\n[plant]\ninput_limit = 5.0\n";
    std::fs::write(&sc, text).unwrap();
    let o = fjm(&["run", sc.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--no-plots", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["robot"]["input_limits"], serde_json::json!([5.0, 5.0, 5.0, 5.0, 5.0, 5.0]), "{}", s["robot"]);
    assert_eq!(s["robot"]["input_units"][0], "N·m");
    let sat = s["metrics"]["saturation_fraction"].as_f64().unwrap();
    assert!(sat > 0.0 && sat <= 1.0, "the start transient saturates: {sat}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn precheck_verdict_agrees_with_the_simulation_on_a_refused_vendor_robot() {
    // The SO-ARM100's gripper spring resonates at 2.4 rad per sample at 10 kHz: refused, and
    // forced it diverges.
    let loaded = shortened("scenarios/vendor/so100_sine_disturbed.toml", 0.2);
    let pre = precheck(&loaded).unwrap();
    assert!(!pre.passed(), "{}", pre.line());
    assert_eq!(pre.joint_name, "gripper", "{}", pre.line());
    let divergence = evaluate(&loaded).unwrap().divergence;
    assert!(divergence.is_some(), "the refused design should diverge when forced");
}

#[test]
fn analyze_reports_the_sampled_verdict_fast_on_a_19_dof_tree() {
    let start = std::time::Instant::now();
    let o = fjm(&[
        "analyze",
        "robots/vendor/baxter/baxter.urdf",
        "--drives",
        "robots/vendor/baxter/baxter.drives.toml",
        "--surface",
        "--control-rate",
        "10000",
        "--json",
    ]);
    let wall = start.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let sm = &v["surface"]["sampled"];
    assert_eq!(sm["verdict"], "stable");
    assert!(sm["fastest_continuous_ts"].as_f64().unwrap() <= fjm::control::DEFAULT_POLE_LIMIT * (1.0 + 1e-6), "{sm}");
    assert!(v["surface"]["zero_dynamics_max_abs"].as_f64().unwrap() * 1e-4 <= fjm::control::DEFAULT_POLE_LIMIT * (1.0 + 1e-6));
    // Generous for a debug build on a loaded 2-core machine; the release binary takes 0.14 s.
    assert!(wall < 20.0, "analyze took {wall:.1} s");
}
