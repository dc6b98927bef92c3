//! The page's data: what `report.html` embeds as JSON (robot scene, replay frames, plots
//! merged from the runs' [`PlotTrace`]s, metrics).

use std::path::PathBuf;

use fjm_plant::StateRef;
use serde_json::{json, Value};

use super::{b64, scene, HtmlReportError, ReportRun, PLOT_BUCKETS};
use crate::plot::{Channel, PlotTrace};
use crate::run::Record;
use crate::scenario::LoadedScenario;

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
