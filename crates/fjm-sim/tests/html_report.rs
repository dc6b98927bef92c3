//! Issue 13: `report.html`. Written for shipped scenarios (a run, a compare, a diverged run,
//! one with obstacles), well formed, no network reference, under the size budget, and its
//! data is fjm's: the replay's poses are the forward kinematics of the recorded angles at
//! the samples the page names, the plots' buckets are the min/max/mean of every sample of
//! the run (not of the thinned record the replay uses), shared by the runs of a compare.

mod common;

use common::{repo, scratch};
use fjm_dynamics::{forward_kinematics, Workspace};
use fjm_sim::html_report::{self, ReportRun};
use fjm_sim::plot::PlotTrace;
use fjm_sim::run::Thinned;
use fjm_sim::{execute, ExecuteOptions, LoadedScenario, Record, RunReport, Sample, SampleSink, Status};
use serde_json::Value;

fn decode(b64: &str) -> Vec<u8> {
    let val = |c: u8| -> u32 {
        match c {
            b'A'..=b'Z' => u32::from(c - b'A'),
            b'a'..=b'z' => u32::from(c - b'a') + 26,
            b'0'..=b'9' => u32::from(c - b'0') + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        }
    };
    let s = b64.trim_end_matches('=').as_bytes();
    let mut out = Vec::new();
    for chunk in s.chunks(4) {
        let mut v = 0u32;
        for (i, c) in chunk.iter().enumerate() {
            v |= val(*c) << (18 - 6 * i);
        }
        for i in 0..chunk.len() - 1 {
            out.push((v >> (16 - 8 * i)) as u8);
        }
    }
    out
}

fn f64s(b: &str) -> Vec<f64> {
    decode(b).chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()
}

fn f32s(b: &str) -> Vec<f32> {
    decode(b).chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect()
}

/// The embedded JSON of a page.
fn page_json(html: &str) -> Value {
    let open = "<script type=\"application/json\" id=\"fjm-data\">";
    let start = html.find(open).expect("data element") + open.len();
    let end = start + html[start..].find("</script>").expect("end of data");
    serde_json::from_str(&html[start..end]).expect("data is JSON")
}

/// Structure checks: one document, every `<script>` closed, no reference to the network.
fn check_well_formed(html: &str) {
    assert!(html.starts_with("<!DOCTYPE html>\n<html lang=\"en\">"));
    assert!(html.trim_end().ends_with("</body>\n</html>"));
    let opens = html.matches("<script").count();
    assert_eq!(opens, html.matches("</script>").count(), "every script element is closed");
    assert_eq!(opens, 7, "error hook, data, three (3), uPlot, report");
    for tag in ["<html", "<head>", "<body>", "</head>", "</body>", "</html>"] {
        assert_eq!(html.matches(tag).count(), 1, "{tag}");
    }
    // Nothing is loaded from anywhere: no src/href attributes, no url(), and the page's own
    // script neither fetches nor imports anything but the embedded modules. (three.js
    // contains loaders that could fetch; the page never calls them, and the browser test
    // runs with every host name unresolvable.)
    for bad in [" src=", " href=", "url(http", "@import"] {
        assert!(!html.contains(bad), "{bad}");
    }
    let own = &html[html.rfind("<script type=\"module\">").unwrap()..];
    for bad in ["fetch(", "XMLHttpRequest", "import(\"", "import('", "http"] {
        assert!(!own.contains(bad), "report.js: {bad}");
    }
    // The only URLs are a namespace string inside three.js and uPlot's banner comment.
    let allowed = ["http://www.w3.org/", "https://github.com/leeoniya/uPlot"];
    for (i, _) in html.match_indices("http") {
        let rest = &html[i..];
        if rest.starts_with("http://") || rest.starts_with("https://") {
            assert!(allowed.iter().any(|a| rest.starts_with(a)), "network URL: {}", &rest[..rest.len().min(60)]);
        }
    }
}

fn planar2(duration: f64, extra: &str) -> LoadedScenario {
    let text = std::fs::read_to_string(repo().join("scenarios/planar2_tracking.toml")).unwrap();
    let text = text.replace("duration = 10.0", &format!("duration = {duration}"));
    assert!(text.contains(&format!("duration = {duration}")));
    LoadedScenario::from_toml_str(&format!("{text}\n{extra}"), "planar2 test", repo().join("scenarios")).unwrap()
}

fn run(l: &LoadedScenario, dir: &std::path::Path) -> RunReport {
    execute(l, &ExecuteOptions { out_dir: dir.to_path_buf(), plots: Some(false), force: true, report: None, ..Default::default() }).unwrap()
}

/// Series `series` of plot `p`, one per record in `recs` (a compare's runs, in order; one
/// record: the series of one run), against every sample of the records: the page's
/// buckets are the plot's `x` (the time of each bucket's first sample, `per_bucket`
/// samples of the longest record each, shared by all runs); a bucket's min and max are
/// exactly those of `f` over its samples, its mean their mean; buckets past a run's end
/// are NaN.
fn check_buckets(p: &Value, series: usize, recs: &[&Record], f: &dyn Fn(&Record, usize) -> f64) {
    let per = p["per_bucket"].as_u64().unwrap() as usize;
    let longest = recs.iter().map(|r| r.len()).max().unwrap();
    let x = f64s(p["x"].as_str().unwrap());
    assert!(x.len() <= html_report::PLOT_BUCKETS && x.len() == longest.div_ceil(per), "{} buckets of {per}", x.len());
    assert!(per.is_power_of_two() && per > 1, "{per}");
    let long = recs.iter().find(|r| r.len() == longest).unwrap();
    for (j, &xj) in x.iter().enumerate() {
        assert_eq!(xj, long.t[j * per], "bucket {j} starts at sample {}", j * per);
    }
    for (run, rec) in recs.iter().enumerate() {
        let s = &p["series"][series + run];
        assert_eq!(s["run"].as_u64().unwrap() as usize, if recs.len() > 1 { run } else { 0 });
        let (mid, lo, hi) = (f32s(s["mid"].as_str().unwrap()), f32s(s["lo"].as_str().unwrap()), f32s(s["hi"].as_str().unwrap()));
        assert_eq!((mid.len(), lo.len(), hi.len()), (x.len(), x.len(), x.len()));
        for j in 0..x.len() {
            let v: Vec<f64> = (j * per..((j + 1) * per).min(rec.len())).map(|k| f(rec, k)).collect();
            if v.is_empty() {
                assert!(mid[j].is_nan() && lo[j].is_nan() && hi[j].is_nan(), "run {run} bucket {j} is past its end");
                continue;
            }
            assert_eq!(lo[j], v.iter().cloned().fold(f64::INFINITY, f64::min) as f32, "run {run} bucket {j} min");
            assert_eq!(hi[j], v.iter().cloned().fold(f64::NEG_INFINITY, f64::max) as f32, "run {run} bucket {j} max");
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            assert!((f64::from(mid[j]) - mean).abs() <= 1e-6 * mean.abs().max(1e-3), "run {run} bucket {j} mean {} vs {mean}", mid[j]);
        }
    }
}

/// `rec` with an input of ±5 that flips sign every sample on every joint and the link angles
/// shifted by ±0.01 rad in the same rhythm (so the deflections chatter too).
fn chattering(mut rec: Record) -> Record {
    let n = rec.n();
    for k in 0..rec.len() {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        for i in 0..n {
            rec.u[k * n + i] = 5.0 * sign;
            rec.x[k * 4 * n + i] += 0.01 * sign;
        }
    }
    rec
}

/// The first `len` samples of `rec`.
fn truncated(mut rec: Record, len: usize) -> Record {
    let (n, m, nz) = (rec.n(), rec.diagnostic_names.len(), rec.internal_names.len());
    rec.t.truncate(len);
    rec.x.truncate(len * 4 * n);
    rec.x_des.truncate(len * 4 * n);
    rec.u.truncate(len * n);
    rec.diag.truncate(len * m);
    rec.z.truncate(len * nz);
    rec
}

/// What `fjm run` keeps of a record: its trace (plots) and its thinned record (replay).
fn sinks(rec: &Record) -> (PlotTrace, Thinned) {
    let mut tr = PlotTrace::new(rec);
    let mut th = Thinned::new(truncated(rec.clone(), 0));
    for k in 0..rec.len() {
        let s = Sample { k, t: rec.t[k], x: rec.x(k), x_des: rec.x_des(k), u: rec.u(k), diag: rec.diag(k), z: rec.z(k) };
        tr.sample(&s);
        th.sample(&s);
    }
    (tr, th)
}

fn deflection_norm(rec: &Record, k: usize) -> f64 {
    let n = rec.n();
    let x = rec.x(k);
    (0..n).map(|i| (rec.reduction[i] * x[n + i] - x[i]).powi(2)).sum::<f64>().sqrt()
}

/// The replay's poses are fjm's forward kinematics of q (and of q_d for the ghost) at the
/// samples the page names, and the samples are spaced at 50 per simulated second.
fn check_poses(data: &Value, run: usize, rep: &RunReport, l: &LoadedScenario) {
    let robot = fjm_urdf::load_urdf(&l.urdf_path()).unwrap();
    let model = &robot.model;
    let (n, nb) = (model.nv(), model.nb());
    let r = &data["runs"][run];
    let samples: Vec<usize> = r["samples"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
    let t = f64s(r["t"].as_str().unwrap());
    let poses = f64s(r["poses"].as_str().unwrap());
    let des = f64s(r["poses_des"].as_str().unwrap());
    let defl = f64s(r["deflection"].as_str().unwrap());
    assert_eq!(samples[0], 0);
    assert_eq!(*samples.last().unwrap(), rep.record.len() - 1);
    let duration = rep.record.t.last().unwrap();
    assert_eq!(samples.len(), ((duration * 50.0).ceil() as usize + 1).min(rep.record.len()));
    // Every body, mimic followers included.
    assert_eq!(poses.len(), samples.len() * nb * 7);
    let mut ws = Workspace::new(model);
    for (f, &k) in samples.iter().enumerate() {
        assert_eq!(t[f], rep.record.t[k]);
        for (p, x) in [(&poses, rep.record.x(k)), (&des, rep.record.x_des(k))] {
            forward_kinematics(model, &mut ws, &x[..n]);
            for i in 0..nb {
                let xf = ws.body_transform(i);
                let o = (f * nb + i) * 7;
                for a in 0..3 {
                    assert!((p[o + a] - xf.r[a]).abs() < 1e-12, "frame {f} body {i}");
                }
                // Rotation from the quaternion (x, y, z, w) against Eᵀ.
                let (qx, qy, qz, qw) = (p[o + 3], p[o + 4], p[o + 5], p[o + 6]);
                let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(qw, qx, qy, qz)).to_rotation_matrix();
                assert!((rot.matrix() - xf.e.transpose()).abs().max() < 1e-12, "frame {f} body {i}");
            }
        }
        let x = rep.record.x(k);
        for i in 0..n {
            assert_eq!(defl[f * n + i], rep.record.reduction[i] * x[n + i] - x[i]);
        }
    }
}

/// A 0.05 s run of a shipped vendor scenario: its loaded scenario, run and page data.
fn vendor_run(name: &str, dir: &std::path::Path) -> (LoadedScenario, RunReport, String, Value) {
    let text = std::fs::read_to_string(repo().join(format!("scenarios/vendor/{name}_sine_nominal.toml")))
        .unwrap()
        .replace("duration = 10.0", "duration = 0.05");
    let l = LoadedScenario::from_toml_str(&text, name, repo().join("scenarios/vendor")).unwrap();
    let rep = run(&l, dir);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let data = page_json(&html);
    (l, rep, html, data)
}

#[test]
fn mimic_followers_are_posed_and_coloured_by_their_leader() {
    // Baxter (example-robot-data): each gripper's second finger mimics the first, 19 bodies
    // for 17 degrees of freedom; the replay poses every body.
    let dir = scratch("html-baxter");
    let (l, rep, _, data) = vendor_run("baxter", &dir);
    let robot = fjm_urdf::load_urdf(&l.urdf_path()).unwrap();
    let model = &robot.model;
    let (nv, nb) = (model.nv(), model.nb());
    assert_eq!((nv, nb), (17, 19));
    check_poses(&data, 0, &rep, &l);
    // Each body names the degree of freedom that drives it (its leader's for a follower).
    let coupling = model.coupling().expect("mimic joints follow their leader");
    let body_dof: Vec<usize> = data["scene"]["body_dof"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
    assert_eq!(body_dof, (0..nb).map(|i| coupling.dof_of_body(i)).collect::<Vec<_>>());
    assert!(body_dof.iter().all(|&d| d < nv) && (0..nb).any(|i| coupling.is_follower(i)));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_vendor_robot_without_its_meshes_is_replayed_as_a_stick_figure() {
    // The xArm7 of example-robot-data draws only meshes, which are not shipped: every body
    // and the base get a sphere at their origin and a cylinder to each child joint (and to
    // each merged fixed link), as long as its offset, axis (z) from the origin to it.
    let dir = scratch("html-xarm7");
    let (l, _, html, data) = vendor_run("xarm7", &dir);
    let robot = fjm_urdf::load_urdf(&l.urdf_path()).unwrap();
    let model = &robot.model;
    let nb = model.nb();
    let shapes = data["scene"]["shapes"].as_array().unwrap();
    assert!(shapes.iter().all(|s| s["source"] == "skeleton"), "no mesh of the xArm7 is at hand");
    let on = |b: Option<usize>| shapes.iter().filter(move |s| s["body"].as_u64().map(|v| v as usize) == b);
    for b in std::iter::once(None).chain((0..nb).map(Some)) {
        assert_eq!(on(b).filter(|s| s["kind"] == "sphere").count(), 1, "body {b:?}");
        let mut ends = (0..nb).filter(|&c| model.parent(c) == b).map(|c| model.x_tree(c).r).collect::<Vec<_>>();
        ends.extend(model.link_frames().iter().filter(|(_, body, _)| *body == b).map(|(_, _, x)| x.r));
        ends.retain(|r| r.norm() > 1e-9);
        let cylinders: Vec<&Value> = on(b).filter(|s| s["kind"] == "cylinder").collect();
        assert_eq!(cylinders.len(), ends.len(), "body {b:?}: one segment per child joint and merged link");
        for (s, r) in cylinders.iter().zip(&ends) {
            let f = |k: &str| -> Vec<f64> { s[k].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect() };
            let (q, pos) = (f("quat"), f("pos"));
            let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]));
            assert!((s["dims"][1].as_f64().unwrap() - r.norm()).abs() < 1e-12, "body {b:?}: length");
            assert!((rot * nalgebra::Vector3::z() - r.normalize()).norm() < 1e-12, "body {b:?}: axis");
            assert!((nalgebra::Vector3::new(pos[0], pos[1], pos[2]) - r * 0.5).norm() < 1e-12, "body {b:?}: centre");
        }
    }
    assert!(html.contains("drawn as a stick figure"));
    // The 16 meshes it names (a visual and a collision mesh per link) are one note, not 16.
    let notes: Vec<&str> = data["scene"]["notes"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(notes.len(), 2, "{notes:?}");
    assert!(notes[0].starts_with("16 meshes cannot be resolved (no mesh search path given), not drawn"), "{}", notes[0]);
    assert!(notes[0].contains("link_base (visual), link1 (visual)") && notes[0].ends_with("and 4 more"), "{}", notes[0]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_run_writes_a_self_contained_report_whose_poses_are_fjms_kinematics() {
    let dir = scratch("html-run");
    let l = planar2(2.0, "");
    let rep = run(&l, &dir);
    assert!(rep.summary.files.contains(&"report.html".to_string()));
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    check_well_formed(&html);
    assert!(html.contains("planar2_tracking") && html.contains("rafsmc") && html.contains(html_report::COMMIT));
    assert!(html.contains(&format!("{:.4}", rep.summary.metrics.link_error.rms)), "the metrics table has the summary's numbers");
    let data = page_json(&html);
    assert_eq!(data["kind"], "run");
    assert_eq!(data["joints"], serde_json::json!(["shoulder", "elbow"]));
    check_poses(&data, 0, &rep, &l);
    // planar2 has no <visual>: its two boxes are drawn from <collision>, and the page says so.
    let shapes = data["scene"]["shapes"].as_array().unwrap();
    assert_eq!(shapes.len(), 2);
    assert!(shapes.iter().all(|s| s["source"] == "collision" && s["kind"] == "box"));
    assert!(html.contains("drawn from &lt;collision&gt;"));
    // Plot buckets: the first plot's first series is q_shoulder, min/max/mean of every
    // sample of its bucket (the whole run's, not the thinned record's that feeds the replay).
    let full = fjm_sim::evaluate(&l).unwrap().record;
    assert!(full.len() > rep.record.len(), "the replay's record is thinned: {} of {}", rep.record.len(), full.len());
    let p = &data["plots"][0];
    check_buckets(p, 0, &[&full], &|rec: &Record, k| rec.x(k)[0]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn chattering_that_flips_sign_every_sample_shows_its_whole_band() {
    // 2 s at 10 kHz: 20001 samples, more than the thinned record keeps, so it keeps every
    // other sample, all of one phase of the chattering; the plots must still show both.
    let dir = scratch("html-chatter");
    let l = planar2(2.0, "");
    let rep = run(&l, &dir);
    let full = chattering(fjm_sim::evaluate(&l).unwrap().record);
    let (trace, thinned) = sinks(&full);
    assert!(thinned.record.len() < full.len());
    assert!((0..thinned.record.len()).all(|k| thinned.record.u(k)[0] == 5.0), "the thinned record holds one phase only");
    let data = html_report::page_data(&l, &[ReportRun::new(&rep.summary, &thinned.record, &trace)], false).unwrap();
    let plots = data["plots"].as_array().unwrap();
    let by_title = |t: &str| plots.iter().find(|p| p["title"].as_str().unwrap().starts_with(t)).unwrap();
    let input = by_title("control input U");
    for i in 0..2 {
        let (lo, hi) = (f32s(input["series"][i]["lo"].as_str().unwrap()), f32s(input["series"][i]["hi"].as_str().unwrap()));
        // The last bucket holds sample 20000 alone (+5); every other spans −5 … 5.
        let b = lo.len() - 1;
        assert!(lo[..b].iter().all(|&v| v == -5.0) && hi[..b].iter().all(|&v| v == 5.0), "joint {i}: every bucket spans −5 … 5");
        assert_eq!((lo[b], hi[b]), (5.0, 5.0));
        check_buckets(input, i, &[&full], &|r: &Record, k| r.u(k)[i]);
    }
    let defl = by_title("joint deflection");
    for i in 0..2 {
        check_buckets(defl, i, &[&full], &|r: &Record, k| r.reduction[i] * r.x(k)[2 + i] - r.x(k)[i]);
        let (lo, hi) = (f32s(defl["series"][i]["lo"].as_str().unwrap()), f32s(defl["series"][i]["hi"].as_str().unwrap()));
        let b = lo.len() - 1;
        assert!(lo[..b].iter().zip(&hi[..b]).all(|(l, h)| h - l > 0.019), "joint {i}: the ±0.01 rad chattering is a band");
    }
    check_buckets(by_title("motor angles"), 2, &[&full], &|r: &Record, k| r.reduction[1] * r.x(k)[3]);
    check_buckets(by_title("error norms"), 0, &[&full], &|r: &Record, k| {
        (0..2).map(|i| (r.x(k)[i] - r.x_des(k)[i]).powi(2)).sum::<f64>().sqrt()
    });
    // The replay's deflection colour is scaled by the largest |deflection| of every sample.
    for i in 0..2 {
        let m = (0..full.len()).map(|k| (full.reduction[i] * full.x(k)[2 + i] - full.x(k)[i]).abs()).fold(0.0, f64::max);
        assert_eq!(data["deflection_max"][i].as_f64().unwrap(), m);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_compare_shares_its_buckets_between_runs_of_different_lengths() {
    // A whole run (20001 samples) and one that stopped after 3001: the short one's buckets
    // are the long one's, holding the same samples, and empty past its end.
    let dir = scratch("html-compare-buckets");
    let l = planar2(2.0, "");
    let rep = run(&l, &dir);
    let long = chattering(fjm_sim::evaluate(&l).unwrap().record);
    let short = truncated(long.clone(), 3001);
    let ((tl, hl), (ts, hs)) = (sinks(&long), sinks(&short));
    let runs = [
        ReportRun { label: "long", summary: &rep.summary, record: &hl.record, trace: &tl, gains_source: None },
        ReportRun { label: "short", summary: &rep.summary, record: &hs.record, trace: &ts, gains_source: None },
    ];
    let data = html_report::page_data(&l, &runs, true).unwrap();
    let plots = data["plots"].as_array().unwrap();
    assert_eq!(plots.len(), 4);
    let recs = [&long, &short];
    check_buckets(&plots[0], 0, &recs, &|r: &Record, k| (0..2).map(|i| (r.x(k)[i] - r.x_des(k)[i]).powi(2)).sum::<f64>().sqrt());
    check_buckets(&plots[2], 0, &recs, &deflection_norm);
    check_buckets(&plots[3], 0, &recs, &|r: &Record, k| r.u(k).iter().map(|u| u * u).sum::<f64>().sqrt());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_report_can_be_turned_off() {
    let dir = scratch("html-off");
    let rep = run(&planar2(0.05, "").with_scenario(planar2(0.05, "").scenario), &dir);
    assert!(dir.join("report.html").is_file());
    std::fs::remove_dir_all(&dir).ok();
    let mut l = planar2(0.05, "");
    l.scenario.output.report = false;
    let rep2 = run(&l, &dir);
    assert!(!dir.join("report.html").exists() && !rep2.summary.files.contains(&"report.html".to_string()));
    assert!(rep.summary.files.contains(&"report.html".to_string()));
    let off = execute(
        &planar2(0.05, ""),
        &ExecuteOptions { out_dir: dir.clone(), plots: Some(false), force: true, report: Some(false), ..Default::default() },
    )
    .unwrap();
    assert!(!dir.join("report.html").exists() && !off.summary.files.contains(&"report.html".to_string()));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_diverged_run_says_so_and_shows_what_it_has() {
    let dir = scratch("html-diverged");
    let l = planar2(0.2, "[disturbances]\nlink_uncertainty = [{ kind = \"state_norm\", c = -1e9 }, { kind = \"zero\" }]\n");
    let rep = run(&l, &dir);
    assert_eq!(rep.summary.status, Status::Diverged);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    check_well_formed(&html);
    assert!(html.contains("status bad") && html.contains("diverged: state"), "the header says it diverged");
    let data = page_json(&html);
    assert!(data["runs"][0]["diverged_at"].as_f64().unwrap() > 0.0);
    check_poses(&data, 0, &rep, &l);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_interrupted_run_says_so_and_shows_what_it_has() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    // Stopped before its second sample (the flag set before the start), and stopped while it
    // runs (a 100 s run, the flag set after 0.3 s of wall time).
    for delay in [None, Some(std::time::Duration::from_millis(300))] {
        let dir = scratch("html-interrupted");
        let l = planar2(100.0, "");
        let stop = Arc::new(AtomicBool::new(delay.is_none()));
        let setter = delay.map(|d| {
            let s = stop.clone();
            std::thread::spawn(move || {
                std::thread::sleep(d);
                s.store(true, Ordering::Relaxed);
            })
        });
        let opts = ExecuteOptions { out_dir: dir.clone(), plots: Some(false), force: true, stop: Some(stop), ..Default::default() };
        let rep = execute(&l, &opts).unwrap();
        if let Some(h) = setter {
            h.join().unwrap();
        }
        assert_eq!(rep.summary.status, Status::Interrupted);
        let samples = rep.summary.metrics.samples;
        assert!(if delay.is_none() { samples == 1 } else { samples > 1 && samples < 1_000_001 }, "{samples} samples");
        let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
        check_well_formed(&html);
        let said = format!("interrupted (results up to t = {} s)", fjm_sim::metrics::format_metric(rep.summary.metrics.duration));
        assert!(html.contains(&said), "the header says: {said}");
        let data = page_json(&html);
        check_poses(&data, 0, &rep, &l);
        let p = &data["plots"][0];
        assert_eq!(f64s(p["x"].as_str().unwrap()).len(), samples.div_ceil(p["per_bucket"].as_u64().unwrap() as usize));
        std::fs::remove_dir_all(&dir).ok();
    }
}

#[test]
fn a_compare_puts_the_controllers_side_by_side() {
    let dir = scratch("html-compare");
    let l = planar2(0.5, "");
    let mut reports = Vec::new();
    for kind in ["rafsmc", "pd"] {
        let mut sc = l.scenario.clone();
        sc.controller = fjm_control::ControllerSpec::default_for(kind).unwrap();
        let li = l.with_scenario(sc);
        reports.push((kind, run(&li, &dir.join(kind)), li));
    }
    let runs: Vec<ReportRun> = reports
        .iter()
        .map(|(k, r, _)| ReportRun { label: k, summary: &r.summary, record: &r.record, trace: &r.trace, gains_source: Some("defaults") })
        .collect();
    let path = html_report::write_compare(&dir, &l, &runs).unwrap();
    let html = std::fs::read_to_string(path).unwrap();
    check_well_formed(&html);
    let data = page_json(&html);
    assert_eq!(data["kind"], "compare");
    assert_eq!(data["runs"].as_array().unwrap().len(), 2);
    for (i, (_, r, li)) in reports.iter().enumerate() {
        assert_eq!(data["runs"][i]["label"], *["rafsmc", "pd"].get(i).unwrap());
        check_poses(&data, i, r, li);
    }
    // One series per controller in every plot.
    assert!(data["plots"].as_array().unwrap().iter().all(|p| p["series"].as_array().unwrap().len() == 2));
    assert!(html.contains("(gains: defaults)"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn obstacles_are_drawn_where_the_scenario_puts_them() {
    let dir = scratch("html-obstacles");
    let l = planar2(
        0.05,
        "[collision]\nobstacles = [{ kind = \"box\", name = \"floor\", size = [2.0, 2.0, 0.2], xyz = [0.0, 0.0, -0.6] }, { kind = \"sphere\", radius = 0.1, xyz = [0.0, 0.5, 0.5] }]\n",
    );
    run(&l, &dir);
    let data = page_json(&std::fs::read_to_string(dir.join("report.html")).unwrap());
    let o = data["scene"]["obstacles"].as_array().unwrap();
    assert_eq!(o.len(), 2);
    assert_eq!((o[0]["name"].as_str(), o[0]["kind"].as_str()), (Some("floor"), Some("box")));
    assert_eq!(o[0]["pos"], serde_json::json!([0.0, 0.0, -0.6]));
    assert_eq!(o[0]["dims"], serde_json::json!([2.0, 2.0, 0.2]));
    assert_eq!((o[1]["name"].as_str(), o[1]["kind"].as_str()), (Some("obstacle[1]"), Some("sphere")));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn visual_meshes_and_colours_reach_the_page() {
    // A one-joint robot with a red box visual, a visual STL mesh, a broken DAE mesh (skipped
    // with a note), an OBJ mesh (read by the collision mesh reader, like the STL) and a link
    // with collision geometry only.
    let dir = scratch("html-visuals");
    let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    std::fs::write(dir.join("tri.stl"), stl).unwrap();
    let planar = repo().join("robots/planar2/planar2.urdf");
    let urdf = std::fs::read_to_string(&planar).unwrap().replace(
        "<link name=\"link1\">",
        "<link name=\"link1\"><visual><geometry><box size=\"0.1 0.5 0.1\"/></geometry><material name=\"r\"><color rgba=\"1 0 0 1\"/></material></visual>\
         <visual><origin xyz=\"0 0.1 0\"/><geometry><mesh filename=\"tri.stl\" scale=\"0.5 0.5 0.5\"/></geometry></visual>\
         <visual><geometry><mesh filename=\"part.dae\"/></geometry></visual>\
         <visual><geometry><mesh filename=\"tet.obj\"/></geometry></visual>",
    );
    std::fs::write(dir.join("robot.urdf"), urdf).unwrap();
    let text = std::fs::read_to_string(repo().join("scenarios/planar2_tracking.toml"))
        .unwrap()
        .replace("duration = 10.0", "duration = 0.05")
        .replace("../robots/planar2/planar2.urdf", &dir.join("robot.urdf").display().to_string())
        .replace("../robots/planar2/planar2.drives.toml", &repo().join("robots/planar2/planar2.drives.toml").display().to_string());
    let l = LoadedScenario::from_toml_str(&text, "visual test", repo().join("scenarios")).unwrap();
    std::fs::write(dir.join("part.dae"), "<COLLADA/>").unwrap();
    std::fs::write(dir.join("tet.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n").unwrap();
    run(&l, &dir.join("out"));
    let html = std::fs::read_to_string(dir.join("out/report.html")).unwrap();
    let data = page_json(&html);
    let shapes = data["scene"]["shapes"].as_array().unwrap();
    let link1: Vec<&Value> = shapes.iter().filter(|s| s["link"] == "link1").collect();
    assert_eq!(link1.len(), 3, "box, STL and OBJ; the broken DAE is skipped");
    assert_eq!(link1[2]["kind"], "mesh");
    let tet = f32s(data["scene"]["meshes"][link1[2]["mesh"].as_u64().unwrap() as usize].as_str().unwrap());
    assert_eq!(tet.len(), 4 * 9, "four triangles");
    assert_eq!(link1[0]["rgba"], serde_json::json!([1.0, 0.0, 0.0, 1.0]));
    assert_eq!(link1[1]["kind"], "mesh");
    assert_eq!(link1[1]["dims"], serde_json::json!([0.5, 0.5, 0.5]));
    assert!(shapes.iter().filter(|s| s["link"] == "link2").all(|s| s["source"] == "collision"));
    let mesh = f32s(data["scene"]["meshes"][link1[1]["mesh"].as_u64().unwrap() as usize].as_str().unwrap());
    assert_eq!(mesh, vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    assert!(html.contains("part.dae") && html.contains("not a valid COLLADA file"), "the skipped mesh is named in the notes");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_ten_second_panda_run_stays_under_five_megabytes() {
    let dir = scratch("html-panda");
    let l = LoadedScenario::from_path(repo().join("scenarios/panda_sine_disturbed.toml")).unwrap();
    assert_eq!(l.scenario.timing.duration, 10.0);
    let rep = run(&l, &dir);
    let size = std::fs::metadata(dir.join("report.html")).unwrap().len();
    eprintln!("panda_sine_disturbed report.html: {size} bytes");
    assert!(size <= 5_000_000, "{size} bytes");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    check_well_formed(&html);
    let data = page_json(&html);
    assert_eq!(data["runs"][0]["samples"].as_array().unwrap().len(), 501);
    check_poses(&data, 0, &rep, &l);
    std::fs::remove_dir_all(&dir).ok();
}
