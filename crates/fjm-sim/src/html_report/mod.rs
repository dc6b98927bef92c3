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
//! when a bucket holds more than one sample), merged from a run's [`PlotTrace`], so the band
//! holds every sample's extremes (chattering that flips sign every sample shows as a band);
//! in a compare the runs share the buckets of the longest run. The replay keeps at most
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
use crate::plot::{Channel, PlotTrace};
use crate::run::Record;
use crate::scenario::LoadedScenario;
use crate::summary::{RunReport, Status, Summary};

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
    /// Its samples for the replay (e.g. the [`Thinned`](crate::run::Thinned) record: the
    /// replay takes at most [`scene::REPLAY_FPS`] frames per simulated second of it).
    pub record: &'a Record,
    /// The min/max/mean envelopes of every sample, which the plots show.
    pub trace: &'a PlotTrace,
    /// Where its gains come from (`scenario`, `[controllers.<name>]`, `defaults`), for compare.
    pub gains_source: Option<&'a str>,
}

impl<'a> ReportRun<'a> {
    /// A run of `fjm run`, labelled with its controller.
    pub fn new(summary: &'a Summary, record: &'a Record, trace: &'a PlotTrace) -> Self {
        Self { label: &summary.controller, summary, record, trace, gains_source: None }
    }

    /// [`ReportRun::new`] of a finished run.
    pub fn of(report: &'a RunReport) -> Self {
        Self::new(&report.summary, &report.record, &report.trace)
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
        for got in [r.record.n(), r.trace.layout().n()] {
            if got != n {
                return Err(HtmlReportError::Joints { run: r.label.to_string(), got, expected: n });
            }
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
        // The largest |deflection| of every sample (the trace's), not only of the frames.
        for (i, m) in deflection_max.iter_mut().enumerate() {
            let ch = r.trace.channel(Channel::Deflection(i));
            for b in 0..r.trace.bucket_times().len() {
                let (lo, hi, _, c) = r.trace.cell(b, ch);
                if c > 0 {
                    *m = m.max(lo.abs()).max(hi.abs());
                }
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
        "plots": if compare { compare_plots(runs) } else { run_plots(runs[0].trace) },
        "replay": { "fps": scene::REPLAY_FPS, "max_frames": scene::MAX_REPLAY_FRAMES, "plot_buckets": PLOT_BUCKETS },
    }))
}

/// Deflection `r θm − q` of joint i at sample k (link side).
fn deflection(rec: &Record, k: usize, i: usize) -> f64 {
    let n = rec.n();
    let x = StateRef::split(rec.x(k), n);
    rec.reduction[i] * x.theta[i] - x.q[i]
}

/// The page's time buckets, shared by every series of a plot (and, in a compare, by every
/// run): each is the time of its first sample; a bucket runs to the next one's time.
struct Grid {
    x: Vec<f64>,
    /// Samples per bucket (of the longest run).
    per: usize,
}

impl Grid {
    /// The buckets of `trace` merged `ceil(B / PLOT_BUCKETS)` at a time, so that there are at
    /// most [`PLOT_BUCKETS`].
    fn of(trace: &PlotTrace) -> Self {
        let t = trace.bucket_times();
        let f = t.len().div_ceil(PLOT_BUCKETS).max(1);
        Grid { x: t.iter().step_by(f).copied().collect(), per: trace.per_bucket() * f }
    }

    /// The grid of the run with the most samples (its buckets hold the most samples, and
    /// every other run's trace buckets fall inside them when the runs share a clock).
    fn longest(runs: &[ReportRun<'_>]) -> Self {
        runs.iter().max_by_key(|r| r.trace.samples()).map_or(Grid { x: Vec::new(), per: 1 }, |r| Grid::of(r.trace))
    }

    /// The page bucket holding a trace bucket that starts at `t`: the last one starting at
    /// or before it (the first for an earlier `t`).
    fn index(&self, t: f64) -> usize {
        self.x.partition_point(|&x| x <= t).saturating_sub(1)
    }
}

/// Which signal of a run's trace a series shows, and a factor applied to it (r for the
/// motor angles on the link side).
#[derive(Clone, Copy)]
struct Signal {
    channel: Channel,
    scale: f64,
}

impl From<Channel> for Signal {
    fn from(channel: Channel) -> Self {
        Signal { channel, scale: 1.0 }
    }
}

/// One series: label, run, colour index, dashed (a reference: line only), the signal.
struct SeriesSpec<'a> {
    label: String,
    run: usize,
    color: usize,
    dash: bool,
    trace: &'a PlotTrace,
    signal: Signal,
}

/// The series on the grid: each of the trace's buckets goes into the page bucket that
/// holds its first sample, so a page bucket's min and max are those of every sample in it
/// (not of a subsample) and its mean is their mean. Buckets without a finite value (after
/// a run's end, or all non-finite) are NaN.
fn series_json(s: &SeriesSpec<'_>, grid: &Grid) -> Value {
    let m = grid.x.len();
    let (mut lo, mut hi, mut sum, mut cnt) = (vec![f64::INFINITY; m], vec![f64::NEG_INFINITY; m], vec![0.0; m], vec![0u64; m]);
    let ch = s.trace.channel(s.signal.channel);
    for (b, &tb) in s.trace.bucket_times().iter().enumerate() {
        let (l, h, su, c) = s.trace.cell(b, ch);
        if c == 0 || m == 0 {
            continue;
        }
        let j = grid.index(tb);
        lo[j] = lo[j].min(l);
        hi[j] = hi[j].max(h);
        sum[j] += su;
        cnt[j] += u64::from(c);
    }
    let k = s.signal.scale;
    let (mut out_lo, mut out_hi, mut mid) = (Vec::with_capacity(m), Vec::with_capacity(m), Vec::with_capacity(m));
    for j in 0..m {
        let (a, b, c) = if cnt[j] > 0 {
            let (a, b) = if k < 0.0 { (k * hi[j], k * lo[j]) } else { (k * lo[j], k * hi[j]) };
            (a, b, k * sum[j] / cnt[j] as f64)
        } else {
            (f64::NAN, f64::NAN, f64::NAN)
        };
        out_lo.push(a as f32);
        out_hi.push(b as f32);
        mid.push(c as f32);
    }
    let band = grid.per > 1 && !s.dash;
    json!({
        "label": s.label, "run": s.run, "color": s.color, "dash": s.dash,
        "mid": b64::f32s(&mid),
        "lo": band.then(|| b64::f32s(&out_lo)),
        "hi": band.then(|| b64::f32s(&out_hi)),
    })
}

fn plot_json(title: &str, ylabel: &str, log: bool, grid: &Grid, series: &[SeriesSpec<'_>]) -> Value {
    json!({
        "title": title, "ylabel": ylabel, "log": log, "per_bucket": grid.per,
        "x": b64::f64s(&grid.x),
        "series": series.iter().map(|s| series_json(s, grid)).collect::<Vec<_>>(),
    })
}

/// One series per joint of `f(i)`, each followed by its dashed desired `des(i)`.
fn per_joint<'a>(tr: &'a PlotTrace, f: &dyn Fn(usize) -> Signal, des: Option<&dyn Fn(usize) -> Signal>) -> Vec<SeriesSpec<'a>> {
    let mut v = Vec::new();
    for (i, name) in tr.layout().joint_names.iter().enumerate() {
        v.push(SeriesSpec { label: name.clone(), run: 0, color: i, dash: false, trace: tr, signal: f(i) });
        if let Some(d) = des {
            v.push(SeriesSpec { label: format!("{name} desired"), run: 0, color: i, dash: true, trace: tr, signal: d(i) });
        }
    }
    v
}

fn run_plots(tr: &PlotTrace) -> Vec<Value> {
    let layout = tr.layout();
    let n = layout.n();
    let r = &layout.reduction;
    let grid = Grid::of(tr);
    let g = &grid;
    // The state is (q, θm, q̇, θ̇m): θm of joint i is component n + i.
    let motor = |c: fn(usize) -> Channel| move |i: usize| Signal { channel: c(n + i), scale: r[i] };
    let mut plots = vec![
        plot_json(
            "link angles q (dashed: desired)",
            "rad",
            false,
            g,
            &per_joint(tr, &|i| Channel::X(i).into(), Some(&|i| Channel::XDes(i).into())),
        ),
        plot_json(
            "motor angles, link side r·θm (dashed: desired)",
            "rad",
            false,
            g,
            &per_joint(tr, &motor(Channel::X), Some(&motor(Channel::XDes))),
        ),
        plot_json("joint deflection r·θm − q", "rad", false, g, &per_joint(tr, &|i| Channel::Deflection(i).into(), None)),
        plot_json(
            &format!("control input U [{}]", layout.input_units.first().map_or("", String::as_str)),
            &layout.input_units.first().cloned().unwrap_or_default(),
            false,
            g,
            &per_joint(tr, &|i| Channel::U(i).into(), None),
        ),
    ];
    let one = |label: &str, color: usize, channel: Channel| SeriesSpec {
        label: label.to_string(),
        run: 0,
        color,
        dash: false,
        trace: tr,
        signal: channel.into(),
    };
    let sl = layout.sliding_indices();
    if !sl.is_empty() {
        let s: Vec<SeriesSpec<'_>> = sl.iter().enumerate().map(|(c, &d)| one(&layout.diagnostic_names[d], c, Channel::Diag(d))).collect();
        plots.push(plot_json("sliding variables s", "rad/s", false, g, &s));
    }
    let est: Vec<SeriesSpec<'_>> =
        layout.estimate_indices().into_iter().enumerate().map(|(c, (z, name))| one(name, c + 2, Channel::Z(z))).collect();
    if !est.is_empty() {
        plots.push(plot_json("adaptive estimates", "", false, g, &est));
    }
    let names = ["‖q − q_d‖", "‖r(θm − θm_d)‖", "deflection error"];
    let errs: Vec<SeriesSpec<'_>> = (0..3).map(|e| one(names[e], e, Channel::ErrorNorm(e))).collect();
    plots.push(plot_json("error norms (log scale)", "rad", true, g, &errs));
    plots
}

fn compare_plots(runs: &[ReportRun<'_>]) -> Vec<Value> {
    let grid = Grid::longest(runs);
    let each = |channel: Channel| -> Vec<SeriesSpec<'_>> {
        runs.iter()
            .enumerate()
            .map(|(c, r)| SeriesSpec { label: r.label.to_string(), run: c, color: c, dash: false, trace: r.trace, signal: channel.into() })
            .collect()
    };
    vec![
        plot_json("link error ‖q − q_d‖ (log scale)", "rad", true, &grid, &each(Channel::ErrorNorm(0))),
        plot_json("motor error ‖r(θm − θm_d)‖ (log scale)", "rad", true, &grid, &each(Channel::ErrorNorm(1))),
        plot_json("deflection ‖r·θm − q‖", "rad", false, &grid, &each(Channel::DeflectionNorm)),
        plot_json("input ‖U‖₂", "", false, &grid, &each(Channel::InputNorm)),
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
