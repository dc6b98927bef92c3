//! `report.html`: one self-contained page per run (and per compare) that opens from disk
//! with no network: the header (scenario, robot, controller and gains, status, wall time,
//! fjm version and commit), the metrics table, interactive plots (uPlot) and a 3-D replay
//! (three.js) of the robot's URDF geometry posed by [`fjm_dynamics::forward_kinematics`]
//! from the recorded link angles, with the desired motion as a translucent ghost, the
//! obstacles and the joint deflections. `docs/report.md` describes the page.
//!
//! The libraries are vendored in `crates/fjm-sim/assets/vendor/` (version in the folder name,
//! licence beside them) and embedded in the binary; the page's own script and style are
//! `assets/report/`. Numbers travel as base64 of little-endian floats: f64 for the replay's
//! poses (the page draws exactly fjm's poses), f32 for the plots.
//!
//! Size: plots are reduced to at most [`PLOT_BUCKETS`] time buckets (mean line, min/max band
//! when a bucket holds more than one sample); the replay keeps at most
//! [`scene::REPLAY_FPS`] frames per simulated second ([`scene::replay_frames`]); meshes are
//! embedded up to [`scene::MESH_BUDGET_BYTES`].

mod b64;
pub mod scene;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fjm_plant::StateRef;
use serde_json::{json, Value};

use crate::metrics::{format_metric as num, format_optional_metric as opt, Metrics};
use crate::output::atomic_write;
use crate::report::{RunReport, Status, Summary};
use crate::run::Record;
use crate::scenario::LoadedScenario;

/// At most this many time buckets per plotted series.
pub const PLOT_BUCKETS: usize = 2000;

/// The report's file name.
pub const FILE_NAME: &str = "report.html";

/// The commit fjm was built from (`unknown` outside a git checkout).
pub const COMMIT: &str = env!("FJM_COMMIT");

const THREE_CORE: &str = include_str!("../../assets/vendor/three-0.176.0/three.core.min.js");
const THREE_MODULE: &str = include_str!("../../assets/vendor/three-0.176.0/three.module.min.js");
const ORBIT_CONTROLS: &str = include_str!("../../assets/vendor/three-0.176.0/OrbitControls.js");
const THREE_LICENSE: &str = include_str!("../../assets/vendor/three-0.176.0/LICENSE");
const UPLOT_JS: &str = include_str!("../../assets/vendor/uplot-1.6.32/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("../../assets/vendor/uplot-1.6.32/uPlot.min.css");
const UPLOT_LICENSE: &str = include_str!("../../assets/vendor/uplot-1.6.32/LICENSE");
const REPORT_JS: &str = include_str!("../../assets/report/report.js");
const REPORT_CSS: &str = include_str!("../../assets/report/report.css");

/// The vendored libraries: name, version.
pub const LIBRARIES: [(&str, &str); 2] = [("three.js", "0.176.0"), ("uPlot", "1.6.32")];

/// Why `report.html` could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HtmlReportError {
    /// The robot could not be loaded for its geometry.
    #[error("report.html: cannot load the robot `{}`: {message}", path.display())]
    Robot {
        /// The URDF.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// The runs given do not fit the robot (another number of joints).
    #[error("report.html: run `{run}` has {got} joints, the robot {expected}")]
    Joints {
        /// The run's label.
        run: String,
        /// Joints of the run.
        got: usize,
        /// Joints of the robot.
        expected: usize,
    },
    /// The file could not be written.
    #[error("report.html: {0}")]
    Io(#[from] std::io::Error),
}

/// One run on the page.
#[derive(Clone, Copy, Debug)]
pub struct ReportRun<'a> {
    /// Its name on the page (the controller).
    pub label: &'a str,
    /// Its summary.
    pub summary: &'a Summary,
    /// Its samples.
    pub record: &'a Record,
    /// Where its gains come from (`scenario`, `[controllers.<name>]`, `defaults`), for compare.
    pub gains_source: Option<&'a str>,
}

impl<'a> ReportRun<'a> {
    /// A run of `fjm run`, labelled with its controller.
    pub fn new(summary: &'a Summary, record: &'a Record) -> Self {
        Self { label: &summary.controller, summary, record, gains_source: None }
    }

    /// [`ReportRun::new`] of a finished run.
    pub fn of(report: &'a RunReport) -> Self {
        Self::new(&report.summary, &report.record)
    }
}

/// Writes `dir/report.html` for one run (`fjm run`); returns its path.
///
/// # Errors
/// [`HtmlReportError`].
pub fn write_run(dir: &Path, loaded: &LoadedScenario, run: ReportRun<'_>) -> Result<PathBuf, HtmlReportError> {
    write(dir, loaded, &[run], false)
}

/// Writes `dir/report.html` for the runs of `fjm compare` side by side; returns its path.
///
/// # Errors
/// [`HtmlReportError`].
pub fn write_compare(dir: &Path, loaded: &LoadedScenario, runs: &[ReportRun<'_>]) -> Result<PathBuf, HtmlReportError> {
    write(dir, loaded, runs, true)
}

fn write(dir: &Path, loaded: &LoadedScenario, runs: &[ReportRun<'_>], compare: bool) -> Result<PathBuf, HtmlReportError> {
    let html = render(loaded, runs, compare)?;
    let path = dir.join(FILE_NAME);
    atomic_write(&path, html.as_bytes())?;
    Ok(path)
}

/// The page's data (what `report.html` embeds as JSON): for tests and tools.
///
/// # Errors
/// [`HtmlReportError::Robot`], [`HtmlReportError::Joints`].
pub fn page_data(loaded: &LoadedScenario, runs: &[ReportRun<'_>], compare: bool) -> Result<Value, HtmlReportError> {
    let urdf = loaded.urdf_path();
    let options = fjm_urdf::LoadOptions { repair_inertia: loaded.scenario.robot.repair_inertia, ..Default::default() };
    let robot =
        fjm_urdf::load_urdf_with(&urdf, options).map_err(|e| HtmlReportError::Robot { path: urdf.clone(), message: e.to_string() })?;
    let model = &robot.model;
    let n = model.nv();
    for r in runs {
        if r.record.n() != n {
            return Err(HtmlReportError::Joints { run: r.label.to_string(), got: r.record.n(), expected: n });
        }
    }
    let collision = loaded.scenario.collision.as_ref();
    let mesh_paths: Vec<PathBuf> = collision.map(|c| c.mesh_paths.iter().map(|p| loaded.base_dir.join(p)).collect()).unwrap_or_default();
    let scene = scene::scene(&robot, &mesh_paths, collision.map_or(&[][..], |c| &c.obstacles));
    let mut deflection_max = vec![0.0f64; n];
    let mut run_data = Vec::new();
    for r in runs {
        let rec = r.record;
        let frames = scene::replay_frames(&rec.t);
        let defl: Vec<f64> = frames.iter().flat_map(|&k| (0..n).map(move |i| deflection(rec, k, i))).collect();
        for (j, d) in defl.iter().enumerate() {
            if d.is_finite() {
                deflection_max[j % n] = deflection_max[j % n].max(d.abs());
            }
        }
        let t: Vec<f64> = frames.iter().map(|&k| rec.t[k]).collect();
        let q: Vec<f64> = frames.iter().flat_map(|&k| rec.x(k)[..n].to_vec()).collect();
        run_data.push(json!({
            "label": r.label,
            "status": r.summary.status,
            "diverged_at": r.summary.error.as_ref().map(|e| e.divergence.time()),
            "samples": frames,
            "t": b64::f64s(&t),
            "q": b64::f64s(&q),
            "poses": scene::body_poses_b64(model, rec, &frames, false),
            "poses_des": scene::body_poses_b64(model, rec, &frames, true),
            "deflection": b64::f64s(&defl),
        }));
    }
    let first = runs.first().map(|r| r.summary);
    Ok(json!({
        "title": loaded.scenario.name,
        "kind": if compare { "compare" } else { "run" },
        "joints": model.joint_names(),
        "t_end": runs.iter().filter_map(|r| r.record.t.last()).cloned().fold(0.0, f64::max),
        "transient": first.map_or(0.0, |s| s.metrics.transient),
        "deflection_max": deflection_max,
        "runs": run_data,
        "scene": scene,
        "plots": if compare { compare_plots(runs) } else { run_plots(runs[0].record) },
        "replay": { "fps": scene::REPLAY_FPS, "max_frames": scene::MAX_REPLAY_FRAMES, "plot_buckets": PLOT_BUCKETS },
    }))
}

/// Deflection `r θm − q` of joint i at sample k (link side).
fn deflection(rec: &Record, k: usize, i: usize) -> f64 {
    let n = rec.n();
    let x = StateRef::split(rec.x(k), n);
    rec.reduction[i] * x.theta[i] - x.q[i]
}

/// Bucket ranges of `len` samples, at most [`PLOT_BUCKETS`].
fn buckets(len: usize) -> (Vec<std::ops::Range<usize>>, usize) {
    let per = len.div_ceil(PLOT_BUCKETS).max(1);
    ((0..len).step_by(per).map(|s| s..(s + per).min(len)).collect(), per)
}

/// One series: label, run index, colour index, dashed, values by sample.
struct SeriesSpec<'a> {
    label: String,
    run: usize,
    color: usize,
    dash: bool,
    len: usize,
    value: Box<dyn Fn(usize) -> f64 + 'a>,
}

fn series_json(s: &SeriesSpec<'_>, ranges: &[std::ops::Range<usize>], per: usize) -> Value {
    let (mut lo, mut hi, mut mid) = (Vec::new(), Vec::new(), Vec::new());
    for r in ranges {
        let (mut l, mut h, mut sum, mut cnt) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
        for k in r.clone().filter(|&k| k < s.len) {
            let v = (s.value)(k);
            if v.is_finite() {
                l = l.min(v);
                h = h.max(v);
                sum += v;
                cnt += 1;
            }
        }
        let (a, b, c) = if cnt > 0 { (l, h, sum / cnt as f64) } else { (f64::NAN, f64::NAN, f64::NAN) };
        lo.push(a as f32);
        hi.push(b as f32);
        mid.push(c as f32);
    }
    let band = per > 1 && !s.dash;
    json!({
        "label": s.label, "run": s.run, "color": s.color, "dash": s.dash,
        "mid": b64::f32s(&mid),
        "lo": band.then(|| b64::f32s(&lo)),
        "hi": band.then(|| b64::f32s(&hi)),
    })
}

fn plot_json(title: &str, ylabel: &str, log: bool, t: &[f64], series: &[SeriesSpec<'_>]) -> Value {
    let (ranges, per) = buckets(t.len());
    let x: Vec<f64> = ranges.iter().map(|r| t[r.start]).collect();
    json!({
        "title": title, "ylabel": ylabel, "log": log, "per_bucket": per,
        "x": b64::f64s(&x),
        "series": series.iter().map(|s| series_json(s, &ranges, per)).collect::<Vec<_>>(),
    })
}

fn norm(v: impl Iterator<Item = f64>) -> f64 {
    v.map(|x| x * x).sum::<f64>().sqrt()
}

/// ‖q − q_d‖, ‖r(θm − θm_d)‖, ‖(rθm − q) − (rθm_d − q_d)‖ at sample k.
fn error_norms(rec: &Record, k: usize) -> [f64; 3] {
    let n = rec.n();
    let (x, d) = (StateRef::split(rec.x(k), n), StateRef::split(rec.x_des(k), n));
    let r = &rec.reduction;
    [
        norm((0..n).map(|i| x.q[i] - d.q[i])),
        norm((0..n).map(|i| r[i] * (x.theta[i] - d.theta[i]))),
        norm((0..n).map(|i| (r[i] * x.theta[i] - x.q[i]) - (r[i] * d.theta[i] - d.q[i]))),
    ]
}

type SampleFn<'a> = &'a dyn Fn(usize, usize) -> f64;

/// One series per joint of `f(k, i)`, each followed by its dashed desired `des(k, i)`.
fn per_joint<'a>(rec: &'a Record, f: SampleFn<'a>, des: Option<SampleFn<'a>>) -> Vec<SeriesSpec<'a>> {
    let len = rec.len();
    let mut v = Vec::new();
    for (i, name) in rec.joint_names.iter().enumerate() {
        v.push(SeriesSpec { label: name.clone(), run: 0, color: i, dash: false, len, value: Box::new(move |k| f(k, i)) });
        if let Some(d) = des {
            v.push(SeriesSpec { label: format!("{name} desired"), run: 0, color: i, dash: true, len, value: Box::new(move |k| d(k, i)) });
        }
    }
    v
}

fn run_plots(rec: &Record) -> Vec<Value> {
    let n = rec.n();
    let len = rec.len();
    let r = &rec.reduction;
    let mut plots = vec![
        plot_json(
            "link angles q (dashed: desired)",
            "rad",
            false,
            &rec.t,
            &per_joint(rec, &|k, i| rec.x(k)[i], Some(&|k, i| rec.x_des(k)[i])),
        ),
        plot_json(
            "motor angles, link side r·θm (dashed: desired)",
            "rad",
            false,
            &rec.t,
            &per_joint(
                rec,
                &|k, i| r[i] * StateRef::split(rec.x(k), n).theta[i],
                Some(&|k, i| r[i] * StateRef::split(rec.x_des(k), n).theta[i]),
            ),
        ),
        plot_json("joint deflection r·θm − q", "rad", false, &rec.t, &per_joint(rec, &|k, i| deflection(rec, k, i), None)),
        plot_json(
            &format!("control input U [{}]", rec.input_units.first().map_or("", String::as_str)),
            &rec.input_units.first().cloned().unwrap_or_default(),
            false,
            &rec.t,
            &per_joint(rec, &|k, i| rec.u(k)[i], None),
        ),
    ];
    let sl = rec.sliding_indices();
    if !sl.is_empty() {
        let s: Vec<SeriesSpec<'_>> = sl
            .iter()
            .enumerate()
            .map(|(c, &d)| SeriesSpec {
                label: rec.diagnostic_names[d].clone(),
                run: 0,
                color: c,
                dash: false,
                len,
                value: Box::new(move |k| rec.diag(k)[d]),
            })
            .collect();
        plots.push(plot_json("sliding variables s", "rad/s", false, &rec.t, &s));
    }
    let est: Vec<SeriesSpec<'_>> = rec
        .estimate_indices()
        .into_iter()
        .enumerate()
        .map(|(c, (z, name))| SeriesSpec {
            label: name.to_string(),
            run: 0,
            color: c + 2,
            dash: false,
            len,
            value: Box::new(move |k| rec.z(k)[z]),
        })
        .collect();
    if !est.is_empty() {
        plots.push(plot_json("adaptive estimates", "", false, &rec.t, &est));
    }
    let names = ["‖q − q_d‖", "‖r(θm − θm_d)‖", "deflection error"];
    let errs: Vec<SeriesSpec<'_>> = (0..3)
        .map(|e| SeriesSpec {
            label: names[e].to_string(),
            run: 0,
            color: e,
            dash: false,
            len,
            value: Box::new(move |k| error_norms(rec, k)[e]),
        })
        .collect();
    plots.push(plot_json("error norms (log scale)", "rad", true, &rec.t, &errs));
    plots
}

fn compare_plots(runs: &[ReportRun<'_>]) -> Vec<Value> {
    let Some(longest) = runs.iter().max_by_key(|r| r.record.len()) else { return Vec::new() };
    let t = &longest.record.t;
    let each = |f: fn(&Record, usize) -> f64| -> Vec<SeriesSpec<'_>> {
        runs.iter()
            .enumerate()
            .map(|(c, r)| {
                let rec = r.record;
                SeriesSpec {
                    label: r.label.to_string(),
                    run: c,
                    color: c,
                    dash: false,
                    len: rec.len(),
                    value: Box::new(move |k| f(rec, k)),
                }
            })
            .collect()
    };
    vec![
        plot_json("link error ‖q − q_d‖ (log scale)", "rad", true, t, &each(|r, k| error_norms(r, k)[0])),
        plot_json("motor error ‖r(θm − θm_d)‖ (log scale)", "rad", true, t, &each(|r, k| error_norms(r, k)[1])),
        plot_json("deflection ‖r·θm − q‖", "rad", false, t, &each(|r, k| norm((0..r.n()).map(|i| deflection(r, k, i))))),
        plot_json("input ‖U‖₂", "", false, t, &each(|r, k| norm(r.u(k).iter().copied()))),
    ]
}

/// HTML-escapes text.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

fn status_text(s: &Summary) -> String {
    let word = serde_json::to_value(s.status).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_else(|| "?".into());
    match (&s.error, s.status) {
        (Some(e), _) => format!("{word}: {}", e.message),
        (None, Status::Ok) => word,
        (None, _) => format!("{word} (results up to t = {} s)", num(s.metrics.duration)),
    }
}

/// The controller's gains as `key = value` pairs (the scenario's `[controller]` table).
fn gains_text(s: &Summary) -> String {
    match serde_json::to_value(&s.scenario.controller) {
        Ok(Value::Object(m)) => m
            .iter()
            .filter(|(k, _)| k.as_str() != "kind")
            .map(|(k, v)| format!("{k} = {}", v.to_string().replace(',', ", ")))
            .collect::<Vec<_>>()
            .join("; "),
        _ => String::new(),
    }
}

fn header_html(loaded: &LoadedScenario, runs: &[ReportRun<'_>], notes: &[String]) -> String {
    let mut h = String::new();
    let sc = &loaded.scenario;
    let first = runs[0].summary;
    let _ = writeln!(h, "<h1>{} <span class=\"kind\">{}</span></h1>", esc(&sc.name), if runs.len() > 1 { "compare" } else { "run" });
    let _ = writeln!(h, "<table class=\"facts\">");
    let urdf = first.robot.urdf.file_name().map_or_else(|| first.robot.urdf.display().to_string(), |f| f.to_string_lossy().to_string());
    let _ = writeln!(
        h,
        "<tr><th>robot</th><td>{} ({} joints: {})</td></tr>",
        esc(&urdf),
        first.robot.joints.len(),
        esc(&first.robot.joints.join(", "))
    );
    let c = &first.clock;
    let _ = writeln!(
        h,
        "<tr><th>timing</th><td>{} s at {} Hz control, {} h = {:e} s, metrics after t ≥ {} s</td></tr>",
        num(c.intervals as f64 * c.ts),
        num(1.0 / c.ts),
        c.integrator.label(),
        c.h,
        first.metrics.transient
    );
    for r in runs {
        let s = r.summary;
        let cls = if s.status == Status::Ok { "ok" } else { "bad" };
        let gains = gains_text(s);
        let src = r.gains_source.map(|g| format!(" (gains: {})", esc(g))).unwrap_or_default();
        let _ = writeln!(
            h,
            "<tr><th>{}</th><td><b>{}</b>{src}: {}<br><span class=\"status {cls}\">{}</span> · wall time {} s</td></tr>",
            if runs.len() > 1 { "run" } else { "controller" },
            esc(r.label),
            esc(&gains),
            esc(&status_text(s)),
            num(s.wall_time_s)
        );
        if let Some(col) = &s.collision {
            let text = match &col.first_contact {
                Some(f) => {
                    format!("first contact at t = {} s: {} – {}, depth {} m", num(f.t), f.links[0], f.links[1], num(f.penetration_depth))
                }
                None => format!("no contact in {} checks; min clearance {}", col.checks, opt(col.min_clearance)),
            };
            let _ = writeln!(h, "<tr><th>collision</th><td>{}</td></tr>", esc(&text));
        }
    }
    let _ = writeln!(h, "<tr><th>fjm</th><td>{} · commit {}</td></tr>", esc(&first.version), esc(COMMIT));
    if !notes.is_empty() {
        let _ = writeln!(
            h,
            "<tr><th>notes</th><td><ul>{}</ul></td></tr>",
            notes.iter().map(|n| format!("<li>{}</li>", esc(n))).collect::<String>()
        );
    }
    h.push_str("</table>\n");
    h
}

fn metrics_html(runs: &[ReportRun<'_>]) -> String {
    let mut h = String::from("<table class=\"metrics\" id=\"metrics-table\">\n<thead><tr><th></th>");
    for r in runs {
        let _ = write!(h, "<th colspan=\"2\">{}</th>", esc(r.label));
    }
    h.push_str("</tr><tr><th></th>");
    for r in runs {
        let _ = write!(h, "<th>whole run</th><th>t ≥ {} s</th>", r.summary.metrics.transient);
    }
    h.push_str("</tr></thead>\n<tbody>\n");
    type Row<'b> = (&'b str, Box<dyn Fn(&Summary) -> (String, String)>);
    let rows: Vec<Row<'_>> = vec![
        ("link error ‖q − q_d‖ RMS [rad]", Box::new(|s| (num(s.metrics.link_error.rms), opt(s.metrics.link_error.rms_after_transient)))),
        ("link error max [rad]", Box::new(|s| (num(s.metrics.link_error.max), opt(s.metrics.link_error.max_after_transient)))),
        (
            "motor error ‖r(θm − θm_d)‖ RMS [rad]",
            Box::new(|s| (num(s.metrics.motor_error_link_side.rms), opt(s.metrics.motor_error_link_side.rms_after_transient))),
        ),
        (
            "motor error max [rad]",
            Box::new(|s| (num(s.metrics.motor_error_link_side.max), opt(s.metrics.motor_error_link_side.max_after_transient))),
        ),
        (
            "deflection error RMS [rad]",
            Box::new(|s| (num(s.metrics.deflection_error.rms), opt(s.metrics.deflection_error.rms_after_transient))),
        ),
        (
            "deflection error max [rad]",
            Box::new(|s| (num(s.metrics.deflection_error.max), opt(s.metrics.deflection_error.max_after_transient))),
        ),
        ("input RMS", Box::new(|s| (num(s.metrics.input_rms), String::new()))),
        ("input peak", Box::new(|s| (num(s.metrics.input_peak), String::new()))),
        ("chattering index Σ|ΔU|/T [1/s]", Box::new(|s| (num(s.metrics.chattering_index), String::new()))),
        ("saturation fraction", Box::new(|s| (num(s.metrics.saturation_fraction), String::new()))),
        ("settling time [s]", Box::new(|s| (opt(s.metrics.settling_time), format!("(band {})", s.metrics.settling_band)))),
        ("samples", Box::new(|s| (s.metrics.samples.to_string(), String::new()))),
        ("duration [s]", Box::new(|s| (num(s.metrics.duration), String::new()))),
    ];
    // The reaching rows by their column (label and value from fjm_sim::Metrics::columns).
    let at = rows.iter().position(|(l, _)| l.starts_with("settling time")).unwrap_or(rows.len());
    let mut rows = rows;
    for (k, name) in ["reaching_time", "sliding_fraction", "staying_time"].into_iter().enumerate() {
        let label = Metrics::column_label(name).unwrap_or(name);
        rows.insert(at + k, (label, Box::new(move |s: &Summary| (opt(s.metrics.value(name)), String::new()))));
    }
    for (label, f) in &rows {
        let _ = write!(h, "<tr><th>{}</th>", esc(label));
        for r in runs {
            let (a, b) = f(r.summary);
            let _ = write!(h, "<td>{}</td><td>{}</td>", esc(&a), esc(&b));
        }
        h.push_str("</tr>\n");
    }
    let mut names: Vec<&String> = runs.iter().flat_map(|r| r.summary.metrics.estimates.keys()).collect();
    names.sort();
    names.dedup();
    for name in names {
        let _ = write!(h, "<tr><th>{} final / peak</th>", esc(name));
        for r in runs {
            match r.summary.metrics.estimates.get(name) {
                Some(e) => {
                    let _ = write!(h, "<td>{}</td><td>{}</td>", num(e.final_value), num(e.peak));
                }
                None => h.push_str("<td>–</td><td></td>"),
            }
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody></table>\n");
    h
}

/// Text for a `<script>` element: `</` written as `<\/` (the same string to JavaScript and
/// JSON, and no premature end of the element).
fn script_text(s: &str) -> String {
    s.replace("</", "<\\/")
}

/// The whole page.
///
/// # Errors
/// As [`page_data`].
pub fn render(loaded: &LoadedScenario, runs: &[ReportRun<'_>], compare: bool) -> Result<String, HtmlReportError> {
    if runs.is_empty() {
        return Err(HtmlReportError::Joints { run: "(none)".into(), got: 0, expected: 0 });
    }
    let data = page_data(loaded, runs, compare)?;
    let notes: Vec<String> =
        data["scene"]["notes"].as_array().map(|a| a.iter().filter_map(|v| v.as_str().map(str::to_string)).collect()).unwrap_or_default();
    let mut h = String::with_capacity(4_000_000);
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    let _ = writeln!(h, "<title>fjm report: {}</title>", esc(&loaded.scenario.name));
    let _ = writeln!(h, "<meta name=\"generator\" content=\"fjm {} ({})\">", esc(&runs[0].summary.version), esc(COMMIT));
    let _ = writeln!(h, "<style>\n{UPLOT_CSS}\n{REPORT_CSS}\n</style>\n</head>\n<body>");
    // Collects errors before anything else runs, so a test can read them.
    h.push_str("<script>window.fjmErrors=[];addEventListener('error',e=>fjmErrors.push(String(e.message||e)));addEventListener('unhandledrejection',e=>fjmErrors.push(String(e.reason)));{const ce=console.error.bind(console);console.error=(...a)=>{fjmErrors.push(a.map(String).join(' '));ce(...a);};}</script>\n");
    let _ = writeln!(h, "<header>\n{}</header>", header_html(loaded, runs, &notes));
    let _ = writeln!(h, "<section id=\"replay\"><h2>3-D replay</h2><div id=\"replay-ui\"></div><div id=\"views\"></div><div id=\"deflection\"></div><noscript>The replay and the plots need JavaScript.</noscript></section>");
    let _ = writeln!(h, "<section id=\"metrics\"><h2>Metrics</h2>\n{}</section>", metrics_html(runs));
    h.push_str("<section id=\"plots\"><h2>Plots</h2><p class=\"hint\">Drag to zoom, shift-drag to pan, double-click to reset, click a legend entry to hide it; click a plot to move the replay there.</p><div id=\"charts\"></div></section>\n");
    let libs: String = LIBRARIES.iter().map(|(n, v)| format!("{n} {v}")).collect::<Vec<_>>().join(", ");
    let _ = writeln!(
        h,
        "<footer>Written by fjm. Embedded libraries: {}. <details><summary>Licences</summary><h3>three.js</h3><pre>{}</pre><h3>uPlot</h3><pre>{}</pre></details></footer>",
        esc(&libs),
        esc(THREE_LICENSE),
        esc(UPLOT_LICENSE)
    );
    let json = serde_json::to_string(&data).map_err(std::io::Error::other)?;
    let _ = writeln!(h, "<script type=\"application/json\" id=\"fjm-data\">{}</script>", script_text(&json));
    for (id, src) in [("three-core", THREE_CORE), ("three-module", THREE_MODULE), ("three-orbit", ORBIT_CONTROLS)] {
        let _ = writeln!(h, "<script type=\"text/plain\" id=\"{id}\">{}</script>", script_text(src));
    }
    let _ = writeln!(h, "<script>{}</script>", script_text(UPLOT_JS));
    let _ = writeln!(h, "<script type=\"module\">{}</script>", script_text(REPORT_JS));
    h.push_str("</body>\n</html>\n");
    Ok(h)
}
