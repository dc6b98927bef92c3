//! Issue 13: `report.html` in a real browser. Headless Chromium opens the file from disk
//! (every host name unresolvable, so any network access would fail and show as an error),
//! the page's self-test (`#selftest=0.5`) seeks to t = 0 and t = T/2 and writes what it
//! draws into the DOM; the test reads it back and checks: no console errors, the plots and
//! the 3-D canvas exist, the canvas is not blank and changes between the two times, and the
//! body poses drawn at T/2 are fjm's forward kinematics of the recorded angles at that
//! sample to 1e-9. Screenshots at t = 0 and t = T/2 must differ; with
//! `FJM_REPORT_SCREENSHOTS=DIR` they are kept there (docs/report.md shows one).
//!
//! The browser: `$FJM_CHROMIUM`, else `chromium`, `chromium-browser` or `google-chrome` on
//! the PATH. Without one the test says so and passes, unless `FJM_REQUIRE_BROWSER=1`
//! (`.ci/run` sets it and installs Chromium).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use fjm_dynamics::{forward_kinematics, Workspace};
use fjm_sim::{execute, ExecuteOptions, LoadedScenario};
use serde_json::Value;

fn browser() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("FJM_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|b| std::env::split_paths(&path).map(move |d| d.join(b)))
        .find(|p| p.is_file())
}

/// [`browser`], or `None` after saying the test is skipped (a failure instead when
/// `FJM_REQUIRE_BROWSER` is set).
fn browser_or_skip() -> Option<PathBuf> {
    let exe = browser();
    if exe.is_none() {
        assert!(std::env::var("FJM_REQUIRE_BROWSER").is_err(), "FJM_REQUIRE_BROWSER is set but no Chromium was found");
        eprintln!("skipped: no Chromium (set FJM_CHROMIUM or install chromium)");
    }
    exe
}

/// Runs the browser headless on `url` with `args`, killed after 120 s; stdout.
fn headless(exe: &Path, profile: &Path, url: &str, args: &[&str]) -> String {
    let mut cmd = Command::new(exe);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--enable-unsafe-swiftshader",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--host-resolver-rules=MAP * ~NOTFOUND",
        "--virtual-time-budget=10000",
    ])
    .arg(format!("--user-data-dir={}", profile.display()))
    .args(args)
    .arg(url)
    .stdout(Stdio::piped())
    .stderr(Stdio::null());
    let mut child = cmd.spawn().expect("start the browser");
    // Read while it runs: the DOM is larger than a pipe's buffer.
    let mut stdout = child.stdout.take().expect("stdout");
    let reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        std::io::Read::read_to_end(&mut stdout, &mut s).map(|_| s)
    });
    let start = Instant::now();
    loop {
        if child.try_wait().expect("browser status").is_some() {
            break;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("the browser did not finish within 120 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = reader.join().expect("reader").expect("browser output");
    String::from_utf8_lossy(&out).to_string()
}

/// Runs `scenario` (its text, read from `base`) for its duration, opens its report headless
/// with the page's self-test at T/2 and returns the run, the loaded scenario, the self-test's
/// output (console errors, plots and canvas checked here), the page's URL and the scratch dir.
fn self_test(exe: &Path, name: &str, text: &str, base: &Path) -> (fjm_sim::RunReport, LoadedScenario, Value, String, PathBuf) {
    let dir = std::env::temp_dir().join(format!("fjm-report-browser-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let loaded = LoadedScenario::from_toml_str(text, name, base.to_path_buf()).unwrap();
    let out = dir.join("out");
    let rep =
        execute(&loaded, &ExecuteOptions { out_dir: out.clone(), plots: Some(false), force: false, report: None, ..Default::default() })
            .unwrap();
    let page = out.join("report.html").canonicalize().unwrap();
    let url = format!("file://{}", page.display());

    let t0 = Instant::now();
    let dom = headless(exe, &dir.join("profile-dom"), &format!("{url}#selftest=0.5"), &["--dump-dom"]);
    eprintln!("{name}: load, render and self-test in {:.2} s", t0.elapsed().as_secs_f64());
    let open = "<pre id=\"fjm-selftest\">";
    let at = dom.rfind(open).unwrap_or_else(|| panic!("no self-test output; the page did not finish:\n{}", &dom[..dom.len().min(2000)]));
    let end = at + dom[at..].find("</pre>").unwrap();
    let raw = dom[at + open.len()..end].replace("&quot;", "\"").replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&");
    let st: Value = serde_json::from_str(&raw).unwrap();
    eprintln!("{name}: page ready after {} ms (page clock)", st["ready_ms"]);
    assert_eq!(st["errors"], serde_json::json!([]), "console errors");
    assert!(st["charts"].as_u64().unwrap() >= 5, "the plots exist: {}", st["charts"]);
    assert_eq!(st["canvases"], 1, "one 3-D canvas");
    let steps = st["steps"].as_array().unwrap();
    let px = |s: &Value| s["pixels"][0].clone();
    assert!(px(&steps[0])["non_background"].as_u64().unwrap() > 2000, "the canvas at t = 0 is not blank: {}", px(&steps[0]));
    assert!(px(&steps[1])["non_background"].as_u64().unwrap() > 2000, "the canvas at T/2 is not blank: {}", px(&steps[1]));
    assert_ne!(px(&steps[0])["hash"], px(&steps[1])["hash"], "the replay advances: the canvas changes");
    (rep, loaded, st, url, dir)
}

/// The body poses the page drew at self-test step `s` are fjm's forward kinematics of the
/// recorded angles at that step's sample, for every body (mimic followers included).
fn check_drawn_poses(s: &Value, rep: &fjm_sim::RunReport, robot: &fjm_urdf::Robot, sample: usize) {
    let model = &robot.model;
    let mut ws = Workspace::new(model);
    let ks = s["frames"][0]["sample"].as_u64().unwrap() as usize;
    assert_eq!(ks, sample);
    forward_kinematics(model, &mut ws, &rep.record.x(ks)[..model.nv()]);
    let poses = s["poses"][0].as_array().unwrap();
    assert_eq!(poses.len(), model.nb());
    for (i, p) in poses.iter().enumerate() {
        assert_eq!(p["name"], robot.joints[i].child_link.as_str());
        // three.js: column-major 4×4; rotation R = Eᵀ, translation r.
        let m: Vec<f64> = p["matrix"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let x = ws.body_transform(i);
        let r = x.e.transpose();
        for row in 0..3 {
            for col in 0..3 {
                assert!((m[4 * col + row] - r[(row, col)]).abs() < 1e-9, "body {i} R[{row}][{col}] at sample {ks}");
            }
            assert!((m[12 + row] - x.r[row]).abs() < 1e-9, "body {i} p[{row}] at sample {ks}");
        }
    }
}

#[test]
fn a_vendor_report_with_mimic_joints_and_no_meshes_renders_and_poses_every_body() {
    let Some(exe) = browser_or_skip() else { return };
    // Baxter: two mimic followers (19 bodies, 17 DoF), its meshes not shipped (primitives
    // and stick figures drawn).
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(repo.join("scenarios/vendor/baxter_sine_nominal.toml"))
        .unwrap()
        .replace("duration = 10.0", "duration = 0.2");
    let (rep, loaded, st, _, dir) = self_test(&exe, "baxter", &text, &repo.join("scenarios/vendor"));
    let robot = fjm_urdf::load_urdf(&loaded.urdf_path()).unwrap();
    assert_ne!(robot.model.nb(), robot.model.nv());
    let steps = st["steps"].as_array().unwrap();
    check_drawn_poses(&steps[0], &rep, &robot, 0);
    let k = steps[1]["frames"][0]["sample"].as_u64().unwrap() as usize;
    check_drawn_poses(&steps[1], &rep, &robot, k);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_report_renders_in_chromium_and_draws_fjms_poses() {
    let Some(exe) = browser_or_skip() else { return };
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(repo.join("scenarios/planar2_tracking.toml")).unwrap().replace("duration = 10.0", "duration = 2.0");
    let (rep, loaded, st, url, dir) = self_test(&exe, "planar2", &text, &repo.join("scenarios"));
    let steps = st["steps"].as_array().unwrap();
    let (s0, s1) = (&steps[0], &steps[1]);

    // The poses drawn at T/2 are forward kinematics at the sample the page shows.
    let t_end = rep.record.t.last().copied().unwrap();
    assert!((s1["time"].as_f64().unwrap() - t_end / 2.0).abs() < 1e-12);
    let k = s1["frames"][0]["sample"].as_u64().unwrap() as usize;
    assert!((rep.record.t[k] - t_end / 2.0).abs() <= 0.02, "the frame shown is within one replay frame of T/2");
    assert_eq!(s1["frames"][0]["t"].as_f64().unwrap(), rep.record.t[k]);
    let robot = fjm_urdf::load_urdf(&loaded.urdf_path()).unwrap();
    let n = robot.model.nv();
    check_drawn_poses(s0, &rep, &robot, 0);
    check_drawn_poses(s1, &rep, &robot, k);
    let moved: f64 = (0..n)
        .map(|i| {
            let a = &s0["poses"][0][i]["matrix"];
            let b = &s1["poses"][0][i]["matrix"];
            (0..16).map(|j| (a[j].as_f64().unwrap() - b[j].as_f64().unwrap()).abs()).sum::<f64>()
        })
        .sum();
    assert!(moved > 1e-3, "the arm moved between t = 0 and T/2");

    // Screenshots at t = 0 and T/2: not blank, and different.
    let keep = std::env::var_os("FJM_REPORT_SCREENSHOTS").map(PathBuf::from);
    if let Some(k) = &keep {
        std::fs::create_dir_all(k).unwrap();
    }
    let mut shots = Vec::new();
    for (name, t) in [("report-t0.png", 0.0), ("report-thalf.png", t_end / 2.0)] {
        let png = keep.as_ref().unwrap_or(&dir).join(name);
        let _ = std::fs::remove_file(&png);
        headless(
            &exe,
            &dir.join(format!("profile-{name}")),
            &format!("{url}#t={t}"),
            &["--window-size=1200,900", "--hide-scrollbars", &format!("--screenshot={}", png.display())],
        );
        let bytes = std::fs::read(&png).unwrap_or_else(|e| panic!("no screenshot {}: {e}", png.display()));
        assert!(bytes.starts_with(b"\x89PNG"), "a PNG");
        assert!(bytes.len() > 20_000, "{name} is not blank ({} bytes)", bytes.len());
        shots.push(bytes);
    }
    assert_ne!(shots[0], shots[1], "the screenshots at t = 0 and T/2 differ");
    std::fs::remove_dir_all(&dir).ok();
}
