//! Plots of a run (PNG and SVG, plotters): link and motor states against the reference, the
//! sliding variables, the adaptive estimates, the input, and the error norms on a log scale;
//! and overlays of several runs for `fjm compare`.
//!
//! Long records are reduced to at most [`MAX_BUCKETS`] time buckets; each bucket is drawn as
//! its min/max envelope (a filled band) with the bucket mean as a line, so chattering stays
//! visible however many samples fall on one pixel.
//!
//! Per-joint figures hold at most [`MAX_JOINTS_PER_FIGURE`] joints (more: `links_1`,
//! `links_2`, …). Axes never follow non-finite or absurd values (beyond 1e100); an input
//! panel's range is not set by a spike at the start (the title says when it is clipped); in
//! the compare overlays a diverged run is marked and the axes follow the others.
//!
//! Text needs a TrueType font (plotters' `ab_glyph` backend has none built in): fjm ships
//! DejaVu Sans (`assets/DejaVuSans.ttf`, its licence beside it) inside the binary, so labels
//! are drawn on a bare machine. `$FJM_FONT` names another `.ttf` to use instead; with
//! `FJM_FONT=none` the plots are drawn without captions, tick labels and legends, each panel
//! framed, with the zero line ([`fonts_available`] says which).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use fjm_plant::StateRef;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::run::{Record, Sample, SampleSink};

/// At most this many time buckets per series.
pub const MAX_BUCKETS: usize = 1500;

/// Buckets a [`PlotTrace`] holds before it merges neighbours (twice [`MAX_BUCKETS`]).
const TRACE_BUCKETS: usize = 2 * MAX_BUCKETS;

/// The min/max/mean envelopes of every plotted signal of a run, built sample by sample in
/// memory independent of the run's length: at most `2 · MAX_BUCKETS` buckets of equal sample
/// count per signal; when they are full, neighbours merge pairwise (exact minima, maxima and
/// means) and a bucket holds twice as many samples. Feeds [`plot_trace`] and
/// [`plot_compare`].
///
/// Signals: x (4n), x_des (4n), the applied input (n), the diagnostics, the internal states,
/// the joint deflections `r θm − q` (n) and their norm `‖r ∘ θm − q‖₂`, the three error
/// norms `‖e_q‖₂`, `‖r ∘ e_θ‖₂`, `‖e_q − r ∘ e_θ‖₂`, and `‖U‖₂`. `report.html` plots from
/// these buckets too.
#[derive(Clone, Debug)]
pub struct PlotTrace {
    layout: Record,
    channels: usize,
    per: usize,
    in_last: usize,
    samples: usize,
    t: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    sum: Vec<f64>,
    count: Vec<u32>,
    scratch: Vec<f64>,
}

impl PlotTrace {
    /// An empty trace for samples with the names of `layout` (a [`Record`], possibly without
    /// samples). Allocates every buffer up front.
    pub fn new(layout: &Record) -> Self {
        let n = layout.n();
        let channels = 10 * n + layout.diagnostic_names.len() + layout.internal_names.len() + 5;
        let mut meta = layout.clone();
        for v in [&mut meta.t, &mut meta.x, &mut meta.x_des, &mut meta.u, &mut meta.diag, &mut meta.z] {
            *v = Vec::new();
        }
        Self {
            layout: meta,
            channels,
            per: 1,
            in_last: 0,
            samples: 0,
            t: Vec::with_capacity(TRACE_BUCKETS),
            lo: Vec::with_capacity(TRACE_BUCKETS * channels),
            hi: Vec::with_capacity(TRACE_BUCKETS * channels),
            sum: Vec::with_capacity(TRACE_BUCKETS * channels),
            count: Vec::with_capacity(TRACE_BUCKETS * channels),
            scratch: vec![0.0; channels],
        }
    }

    /// The trace of a whole record.
    pub fn from_record(rec: &Record) -> Self {
        let mut tr = Self::new(rec);
        for k in 0..rec.len() {
            tr.sample(&Sample { k, t: rec.t[k], x: rec.x(k), x_des: rec.x_des(k), u: rec.u(k), diag: rec.diag(k), z: rec.z(k) });
        }
        tr
    }

    /// The names and plant constants (a [`Record`] without samples).
    pub fn layout(&self) -> &Record {
        &self.layout
    }

    /// Samples seen.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// True before the first sample.
    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    fn merge_pairs(&mut self) {
        let c = self.channels;
        let buckets = self.t.len();
        for b in 0..buckets / 2 {
            let (i, j) = (2 * b, 2 * b + 1);
            self.t[b] = self.t[i];
            for ch in 0..c {
                let (a, d, o) = (i * c + ch, j * c + ch, b * c + ch);
                let (lo, hi) = (self.lo[a].min(self.lo[d]), self.hi[a].max(self.hi[d]));
                let (sum, count) = (self.sum[a] + self.sum[d], self.count[a] + self.count[d]);
                self.lo[o] = lo;
                self.hi[o] = hi;
                self.sum[o] = sum;
                self.count[o] = count;
            }
        }
        self.t.truncate(buckets / 2);
        for v in [&mut self.lo, &mut self.hi, &mut self.sum] {
            v.truncate(buckets / 2 * c);
        }
        self.count.truncate(buckets / 2 * c);
        self.per *= 2;
    }

    /// The envelope of channel `c`.
    fn envelope(&self, c: usize) -> Envelope {
        let mut e = Envelope { per_bucket: self.per, ..Default::default() };
        for b in 0..self.t.len() {
            let o = b * self.channels + c;
            if self.count[o] > 0 {
                e.t.push(self.t[b]);
                e.lo.push(self.lo[o]);
                e.hi.push(self.hi[o]);
                e.mid.push(self.sum[o] / f64::from(self.count[o]));
            }
        }
        e
    }

    fn n(&self) -> usize {
        self.layout.n()
    }

    /// Envelope of state component j (of 4n).
    pub fn x(&self, j: usize) -> Envelope {
        self.envelope(j)
    }

    /// Envelope of desired-state component j (of 4n).
    pub fn x_des(&self, j: usize) -> Envelope {
        self.envelope(4 * self.n() + j)
    }

    /// Envelope of the applied input of joint i.
    pub fn u(&self, i: usize) -> Envelope {
        self.envelope(8 * self.n() + i)
    }

    /// Envelope of diagnostic j.
    pub fn diag(&self, j: usize) -> Envelope {
        self.envelope(9 * self.n() + j)
    }

    /// Envelope of internal state j.
    pub fn z(&self, j: usize) -> Envelope {
        self.envelope(9 * self.n() + self.layout.diagnostic_names.len() + j)
    }

    /// Envelope of the deflection `r θm − q` of joint i (link side).
    pub fn deflection(&self, i: usize) -> Envelope {
        self.envelope(self.channel(Channel::Deflection(i)))
    }

    /// Envelope of the deflection norm `‖r ∘ θm − q‖₂`.
    pub fn deflection_norm(&self) -> Envelope {
        self.envelope(self.channel(Channel::DeflectionNorm))
    }

    /// Envelope of error norm `which`: 0 `‖e_q‖₂`, 1 `‖r ∘ e_θ‖₂`, 2 deflection.
    pub fn error_norm(&self, which: usize) -> Envelope {
        self.envelope(self.channels - 4 + which)
    }

    /// Envelope of `‖U‖₂`.
    pub fn input_norm(&self) -> Envelope {
        self.envelope(self.channels - 1)
    }

    /// The index of a signal among the trace's channels.
    pub(crate) fn channel(&self, c: Channel) -> usize {
        let n = self.n();
        let (nd, nz) = (self.layout.diagnostic_names.len(), self.layout.internal_names.len());
        match c {
            Channel::X(j) => j,
            Channel::XDes(j) => 4 * n + j,
            Channel::U(i) => 8 * n + i,
            Channel::Diag(j) => 9 * n + j,
            Channel::Z(j) => 9 * n + nd + j,
            Channel::Deflection(i) => 9 * n + nd + nz + i,
            Channel::DeflectionNorm => 10 * n + nd + nz,
            Channel::ErrorNorm(w) => self.channels - 4 + w,
            Channel::InputNorm => self.channels - 1,
        }
    }

    /// Samples per bucket (a power of two).
    pub(crate) fn per_bucket(&self) -> usize {
        self.per
    }

    /// The time of each bucket's first sample.
    pub(crate) fn bucket_times(&self) -> &[f64] {
        &self.t
    }

    /// Bucket `b` of channel `c`: min, max, sum and count of its finite values.
    pub(crate) fn cell(&self, b: usize, c: usize) -> (f64, f64, f64, u32) {
        let o = b * self.channels + c;
        (self.lo[o], self.hi[o], self.sum[o], self.count[o])
    }
}

/// A signal of a [`PlotTrace`] (see [`PlotTrace::channel`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Channel {
    /// State component j (of 4n).
    X(usize),
    /// Desired-state component j (of 4n).
    XDes(usize),
    /// Applied input of joint i.
    U(usize),
    /// Diagnostic j.
    Diag(usize),
    /// Internal state j.
    Z(usize),
    /// Deflection `r θm − q` of joint i.
    Deflection(usize),
    /// `‖r ∘ θm − q‖₂`.
    DeflectionNorm,
    /// Error norm 0 `‖e_q‖₂`, 1 `‖r ∘ e_θ‖₂`, 2 deflection error.
    ErrorNorm(usize),
    /// `‖U‖₂`.
    InputNorm,
}

impl SampleSink for PlotTrace {
    fn sample(&mut self, s: &Sample<'_>) {
        let n = self.n();
        let c = self.channels;
        let r = &self.layout.reduction;
        let v = &mut self.scratch;
        v[..4 * n].copy_from_slice(s.x);
        v[4 * n..8 * n].copy_from_slice(s.x_des);
        v[8 * n..9 * n].copy_from_slice(s.u);
        let nd = s.diag.len();
        v[9 * n..9 * n + nd].copy_from_slice(s.diag);
        let nz = s.z.len();
        v[9 * n + nd..9 * n + nd + nz].copy_from_slice(s.z);
        let defl = 9 * n + nd + nz;
        let (mut a, mut b, mut d, mut e, mut f) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let (x, xd) = (StateRef::split(s.x, n), StateRef::split(s.x_des, n));
        for (i, &ri) in r.iter().enumerate().take(n) {
            let eq = x.q[i] - xd.q[i];
            let et = ri * (x.theta[i] - xd.theta[i]);
            let di = ri * x.theta[i] - x.q[i];
            v[defl + i] = di;
            a += eq * eq;
            b += et * et;
            d += (eq - et) * (eq - et);
            e += s.u[i] * s.u[i];
            f += di * di;
        }
        v[c - 5] = f.sqrt();
        v[c - 4] = a.sqrt();
        v[c - 3] = b.sqrt();
        v[c - 2] = d.sqrt();
        v[c - 1] = e.sqrt();
        if self.t.is_empty() || self.in_last == self.per {
            if self.t.len() == TRACE_BUCKETS {
                // Every bucket is full: after the merge too, so a new one starts.
                self.merge_pairs();
            }
            self.t.push(s.t);
            self.lo.extend(std::iter::repeat_n(f64::INFINITY, c));
            self.hi.extend(std::iter::repeat_n(f64::NEG_INFINITY, c));
            self.sum.extend(std::iter::repeat_n(0.0, c));
            self.count.extend(std::iter::repeat_n(0, c));
            self.in_last = 0;
        }
        let base = (self.t.len() - 1) * c;
        // Branch-free over equal-length slices (the compiler vectorises it): a non-finite
        // value leaves its channel's bucket as it was (min with +∞, max with −∞, + 0, + 0).
        let (lo, hi) = (&mut self.lo[base..base + c], &mut self.hi[base..base + c]);
        let (sum, count) = (&mut self.sum[base..base + c], &mut self.count[base..base + c]);
        for ((((&x, lo), hi), sum), count) in self.scratch[..c].iter().zip(lo).zip(hi).zip(sum).zip(count) {
            let ok = x.is_finite();
            *lo = lo.min(if ok { x } else { f64::INFINITY });
            *hi = hi.max(if ok { x } else { f64::NEG_INFINITY });
            *sum += if ok { x } else { 0.0 };
            *count += u32::from(ok);
        }
        self.in_last += 1;
        self.samples += 1;
    }
}

/// A plot that could not be drawn.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("plot `{}`: {message}", path.display())]
pub struct PlotError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

static FONT: OnceLock<bool> = OnceLock::new();

/// DejaVu Sans 2.37 (Bitstream Vera licence with the DejaVu changes: free to embed and
/// redistribute; `assets/DejaVuSans-LICENSE.txt`).
static EMBEDDED_FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers the font with plotters once (the embedded DejaVu Sans, or `$FJM_FONT`); false only
/// with `FJM_FONT=none`.
pub fn fonts_available() -> bool {
    *FONT.get_or_init(|| {
        let bytes: &'static [u8] = match std::env::var("FJM_FONT").ok().as_deref() {
            Some("none") => return false,
            Some(path) => match std::fs::read(path) {
                Ok(b) => Box::leak(b.into_boxed_slice()),
                Err(_) => EMBEDDED_FONT,
            },
            None => EMBEDDED_FONT,
        };
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
            || plotters::style::register_font("sans-serif", FontStyle::Normal, EMBEDDED_FONT).is_ok()
    })
}

/// A series reduced to buckets: time, min, max, mean.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Envelope {
    /// Bucket time (the first sample's).
    pub t: Vec<f64>,
    /// Minimum in the bucket.
    pub lo: Vec<f64>,
    /// Maximum in the bucket.
    pub hi: Vec<f64>,
    /// Mean of the bucket.
    pub mid: Vec<f64>,
    /// Samples per bucket (1: no reduction).
    pub per_bucket: usize,
}

impl Envelope {
    /// Buckets `v(t)` into at most `buckets` groups of equal sample count. Non-finite values
    /// are skipped.
    pub fn new(t: &[f64], v: &[f64], buckets: usize) -> Self {
        let len = t.len().min(v.len());
        let per = len.div_ceil(buckets.max(1)).max(1);
        let mut e = Envelope { per_bucket: per, ..Default::default() };
        let mut k = 0;
        while k < len {
            let end = (k + per).min(len);
            let (mut lo, mut hi, mut sum, mut cnt) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
            for &x in &v[k..end] {
                if x.is_finite() {
                    lo = lo.min(x);
                    hi = hi.max(x);
                    sum += x;
                    cnt += 1;
                }
            }
            if cnt > 0 {
                e.t.push(t[k]);
                e.lo.push(lo);
                e.hi.push(hi);
                e.mid.push(sum / cnt as f64);
            }
            k = end;
        }
        e
    }

    fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        Envelope {
            t: self.t.clone(),
            lo: self.lo.iter().map(|&v| f(v)).collect(),
            hi: self.hi.iter().map(|&v| f(v)).collect(),
            mid: self.mid.iter().map(|&v| f(v)).collect(),
            per_bucket: self.per_bucket,
        }
    }

    /// True if some bucket spans a visible range (relative to the series' range).
    fn has_band(&self) -> bool {
        let range = self.hi.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - self.lo.iter().cloned().fold(f64::INFINITY, f64::min);
        self.per_bucket > 1 && self.lo.iter().zip(&self.hi).any(|(l, h)| h - l > 1e-3 * range.max(1e-300))
    }
}

/// One curve of a panel.
#[derive(Clone, Debug)]
struct Series {
    label: String,
    color: RGBColor,
    env: Envelope,
    /// Thin line, no band (references).
    thin: bool,
    /// Counts for the panel's y range (false for a diverged run among others).
    ranging: bool,
    /// The run diverged at this time: drawn up to there and marked with a cross.
    diverged_at: Option<f64>,
}

impl Series {
    fn new(label: impl Into<String>, color: RGBColor, env: Envelope) -> Self {
        Series { label: label.into(), color, env, thin: false, ranging: true, diverged_at: None }
    }

    fn reference(env: Envelope) -> Self {
        Series { thin: true, ..Series::new("reference", REF, env) }
    }
}

/// One chart.
#[derive(Clone, Debug)]
struct Panel {
    title: String,
    y_desc: String,
    log: bool,
    series: Vec<Series>,
    /// The data range of the y axis (before padding) when not that of the series.
    y_range: Option<(f64, f64)>,
}

/// Values beyond this magnitude are absurd (an overflowing run) and never set an axis.
const ABSURD: f64 = 1e100;

/// The y range of envelopes: over those marked `true` (all if none is), finite values of
/// magnitude ≤ [`ABSURD`] only; `None` if there are none.
fn value_range<'a>(envs: impl IntoIterator<Item = (&'a Envelope, bool)> + Clone) -> Option<(f64, f64)> {
    let any = envs.clone().into_iter().any(|(_, r)| r);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (e, r) in envs {
        if any && !r {
            continue;
        }
        for &v in e.lo.iter().chain(&e.hi) {
            if v.is_finite() && v.abs() <= ABSURD {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// A y range that leaves out a spike at the start of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
struct RobustRange {
    lo: f64,
    hi: f64,
    /// The range leaves out values of the start: the farthest one and its time.
    clipped: Option<(f64, f64)>,
}

/// The y range of `v(t)` that is not set by the start of the run alone: the hull of the
/// 0.5 % and 99.5 % quantiles over the run and the full range after its first 1 %. Values
/// of the start outside it (rarer than 0.5 % of the samples) are clipped, unless the full
/// range is at most 1.25 times as wide (then it is used as is). The range may be a single
/// value (an input constant after the spike); the drawing pads it. Non-finite and absurd values
/// are ignored; `None` without any other.
fn robust_range(t: &[f64], v: &[f64]) -> Option<RobustRange> {
    let pts: Vec<(f64, f64)> = t.iter().zip(v).map(|(&t, &v)| (t, v)).filter(|(_, v)| v.is_finite() && v.abs() <= ABSURD).collect();
    let (t0, t1) = (pts.first()?.0, pts.last()?.0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(_, v) in &pts {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    let full = RobustRange { lo, hi, clipped: None };
    let mut sorted: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let m = sorted.len();
    let q = |sorted: &mut Vec<f64>, p: f64| {
        let k = ((p * (m - 1) as f64).round() as usize).min(m - 1);
        *sorted.select_nth_unstable_by(k, f64::total_cmp).1
    };
    let (mut rlo, mut rhi) = (q(&mut sorted, 0.005), q(&mut sorted, 0.995));
    let late = t0 + 0.01 * (t1 - t0);
    for &(_, v) in pts.iter().filter(|p| p.0 >= late) {
        rlo = rlo.min(v);
        rhi = rhi.max(v);
    }
    if hi - lo <= 1.25 * (rhi - rlo) {
        return Some(full);
    }
    let out = |v: f64| (rlo - v).max(v - rhi);
    let far = pts.iter().copied().max_by(|a, b| out(a.1).total_cmp(&out(b.1))).map(|(t, v)| (v, t));
    Some(RobustRange { lo: rlo, hi: rhi, clipped: far })
}

/// A short decimal for titles and legends.
fn short(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.3e}")
    } else {
        format!("{}", (v * 1e4).round() / 1e4)
    }
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];
const REF: RGBColor = RGBColor(0, 0, 0);

fn pe<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError { path: path.to_path_buf(), message: e.to_string() }
}

/// Log10 with a floor (for the log-scale panels).
fn log10_floor(floor: f64) -> impl Fn(f64) -> f64 {
    move |v| v.max(floor).log10()
}

fn draw_panels<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str, panels: &[Panel], path: &Path) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let text = fonts_available();
    root.fill(&WHITE).map_err(pe(path))?;
    let body = if text { root.titled(title, ("sans-serif", 22)).map_err(pe(path))? } else { root.clone() };
    let areas = body.split_evenly((panels.len(), 1));
    let t_max = panels.iter().flat_map(|p| p.series.iter()).filter_map(|s| s.env.t.last().copied()).fold(0.0f64, f64::max);
    let t_min = panels.iter().flat_map(|p| p.series.iter()).filter_map(|s| s.env.t.first().copied()).fold(t_max, f64::min);
    let t_range = if t_max > t_min { t_min..t_max } else { t_min..t_min + 1.0 };
    for (area, panel) in areas.iter().zip(panels) {
        let (mut lo, mut hi) =
            panel.y_range.or_else(|| value_range(panel.series.iter().map(|s| (&s.env, s.ranging)))).unwrap_or((0.0, 1.0));
        if panel.log {
            lo = lo.floor();
            hi = hi.ceil();
            if hi <= lo {
                hi = lo + 1.0;
            }
        } else {
            let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * hi.abs().max(1e-12) };
            lo -= pad;
            hi += pad;
        }
        if lo >= hi {
            hi = lo + 1.0;
        }
        let mut builder = ChartBuilder::on(area);
        builder.margin(8).margin_right(20);
        if text {
            builder.caption(&panel.title, ("sans-serif", 16)).x_label_area_size(40).y_label_area_size(78);
        }
        let mut chart = builder.build_cartesian_2d(t_range.clone(), lo..hi).map_err(pe(path))?;
        let log_fmt = |v: &f64| {
            if (v - v.round()).abs() < 1e-9 {
                format!("1e{}", v.round() as i64)
            } else {
                format!("{:.1e}", 10f64.powf(*v))
            }
        };
        let span = hi - lo;
        let lin_fmt = move |v: &f64| {
            let a = v.abs();
            if a <= 1e-9 * span {
                "0".to_string()
            } else if !(1e-2..1e4).contains(&a) {
                format!("{v:.1e}")
            } else {
                format!("{}", (v * 1e4).round() / 1e4)
            }
        };
        {
            let mut mesh = chart.configure_mesh();
            mesh.light_line_style(RGBColor(238, 238, 238)).max_light_lines(4);
            if text {
                mesh.x_desc("t [s]").y_desc(panel.y_desc.as_str()).label_style(("sans-serif", 13)).axis_desc_style(("sans-serif", 14));
                if panel.log {
                    mesh.y_labels(((hi - lo) as usize + 1).min(12)).y_label_formatter(&log_fmt);
                } else {
                    mesh.y_labels(6).y_label_formatter(&lin_fmt);
                }
            } else {
                mesh.x_labels(0).y_labels(0);
            }
            mesh.draw().map_err(pe(path))?;
        }
        if !text {
            // No tick labels: at least frame the panel and mark y = 0.
            let (t0, t1) = (t_range.start, t_range.end);
            chart
                .draw_series(std::iter::once(Rectangle::new([(t0, lo), (t1, hi)], RGBColor(120, 120, 120).stroke_width(1))))
                .map_err(pe(path))?;
            if !panel.log && lo < 0.0 && hi > 0.0 {
                chart
                    .draw_series(std::iter::once(PathElement::new(vec![(t0, 0.0), (t1, 0.0)], RGBColor(180, 180, 180).stroke_width(1))))
                    .map_err(pe(path))?;
            }
        }
        for s in &panel.series {
            // Values beyond the axis (a diverged run, a clipped start) are drawn at its edge.
            let env = &s.env.map(|v| v.clamp(lo, hi));
            if !s.thin && env.has_band() {
                let mut poly: Vec<(f64, f64)> = env.t.iter().copied().zip(env.hi.iter().copied()).collect();
                poly.extend(env.t.iter().copied().zip(env.lo.iter().copied()).rev());
                chart.draw_series(std::iter::once(Polygon::new(poly, s.color.mix(0.35).filled()))).map_err(pe(path))?;
            }
            let style = if s.thin { REF.stroke_width(1) } else { s.color.stroke_width(2) };
            let color = if s.thin { REF } else { s.color };
            let line = chart.draw_series(LineSeries::new(env.t.iter().copied().zip(env.mid.iter().copied()), style)).map_err(pe(path))?;
            if text {
                line.label(s.label.as_str()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
            }
            if let (Some(td), Some(&last)) = (s.diverged_at, env.mid.last()) {
                let at = (td.clamp(t_range.start, t_range.end), last);
                chart.draw_series(std::iter::once(Cross::new(at, 7, color.stroke_width(3)))).map_err(pe(path))?;
            }
        }
        if text && panel.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(pe(path))?;
        }
    }
    root.present().map_err(pe(path))?;
    Ok(())
}

fn write_figure(dir: &Path, stem: &str, title: &str, panels: &[Panel], files: &mut Vec<PathBuf>) -> Result<(), PlotError> {
    if panels.is_empty() {
        return Ok(());
    }
    let h = (260 * panels.len() as u32 + 40).max(320);
    let png = dir.join(format!("{stem}.png"));
    {
        let root = BitMapBackend::new(&png, (1100, h)).into_drawing_area();
        draw_panels(&root, title, panels, &png)?;
    }
    let svg = dir.join(format!("{stem}.svg"));
    {
        let root = SVGBackend::new(&svg, (1100, h)).into_drawing_area();
        draw_panels(&root, title, panels, &svg)?;
    }
    files.push(png);
    files.push(svg);
    Ok(())
}

/// At most this many joints per figure of per-joint panels (`links`, `motors`, `input`).
pub const MAX_JOINTS_PER_FIGURE: usize = 8;

/// The joints of each per-joint figure: one group up to [`MAX_JOINTS_PER_FIGURE`] joints,
/// else ⌈n / max⌉ groups of nearly equal size.
fn joint_groups(n: usize) -> Vec<std::ops::Range<usize>> {
    let k = n.div_ceil(MAX_JOINTS_PER_FIGURE).max(1);
    (0..k).map(|g| g * n / k..(g + 1) * n / k).collect()
}

/// Per-joint panels as one figure `stem` (up to [`MAX_JOINTS_PER_FIGURE`] joints) or several,
/// `stem_1`, `stem_2`, … (titled with their joints).
fn write_per_joint(dir: &Path, stem: &str, title: &str, panels: &[Panel], files: &mut Vec<PathBuf>) -> Result<(), PlotError> {
    let groups = joint_groups(panels.len());
    if groups.len() == 1 {
        return write_figure(dir, stem, title, panels, files);
    }
    let n = panels.len();
    for (g, r) in groups.iter().enumerate() {
        let t = format!("{title}, joints {}–{} of {n}", r.start + 1, r.end);
        write_figure(dir, &format!("{stem}_{}", g + 1), &t, &panels[r.clone()], files)?;
    }
    Ok(())
}

fn log_floor(vals: &[&[f64]]) -> f64 {
    let max = vals.iter().flat_map(|v| v.iter()).cloned().filter(|v| v.is_finite()).fold(0.0f64, f64::max);
    let min_pos = vals.iter().flat_map(|v| v.iter()).cloned().filter(|v| v.is_finite() && *v > 0.0).fold(f64::INFINITY, f64::min);
    if max <= 0.0 {
        1e-16
    } else {
        min_pos.max(max * 1e-12).max(1e-300)
    }
}

/// Draws the plots of one run into `dir` (`links`, `motors`, `sliding`, `adaptive`, `input`,
/// `errors`, each `.png` and `.svg`); returns the files written. The per-joint figures
/// (`links`, `motors`, `input`) hold at most [`MAX_JOINTS_PER_FIGURE`] joints: with more, they
/// are `links_1`, `links_2`, …. An input panel's y range leaves out a spike at the start
/// (see `robust_range`) and says so in its title.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn plot_run(dir: &Path, rec: &Record, title: &str) -> Result<Vec<PathBuf>, PlotError> {
    plot_trace(dir, &PlotTrace::from_record(rec), title)
}

/// The (time, value) points of an envelope's minima and maxima.
fn points(e: &Envelope) -> (Vec<f64>, Vec<f64>) {
    let t = e.t.iter().flat_map(|&t| [t, t]).collect();
    let v = e.lo.iter().zip(&e.hi).flat_map(|(&a, &b)| [a, b]).collect();
    (t, v)
}

/// [`plot_run`] from a [`PlotTrace`] (what `fjm run` builds while it runs).
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn plot_trace(dir: &Path, tr: &PlotTrace, title: &str) -> Result<Vec<PathBuf>, PlotError> {
    let mut files = Vec::new();
    if tr.is_empty() {
        return Ok(files);
    }
    let rec = tr.layout();
    let n = rec.n();
    let joint = |i: usize| rec.joint_names[i].clone();
    let links: Vec<Panel> = (0..n)
        .map(|i| Panel {
            title: format!("link angle {}", joint(i)),
            y_desc: "q [rad]".into(),
            log: false,
            series: vec![Series::new(format!("q_{}", joint(i)), PALETTE[0], tr.x(i)), Series::reference(tr.x_des(i))],
            y_range: None,
        })
        .collect();
    write_per_joint(dir, "links", &format!("{title}: link angles"), &links, &mut files)?;
    let motors: Vec<Panel> = (0..n)
        .map(|i| Panel {
            title: format!("motor angle {} (motor side, r = {})", joint(i), rec.reduction[i]),
            y_desc: "θm [rad]".into(),
            log: false,
            series: vec![Series::new(format!("thm_{}", joint(i)), PALETTE[1], tr.x(n + i)), Series::reference(tr.x_des(n + i))],
            y_range: None,
        })
        .collect();
    write_per_joint(dir, "motors", &format!("{title}: motor angles"), &motors, &mut files)?;
    let sl = rec.sliding_indices();
    if !sl.is_empty() {
        let panel = Panel {
            title: "sliding variables".into(),
            y_desc: "s [rad/s]".into(),
            log: false,
            series: sl
                .iter()
                .enumerate()
                .map(|(c, &j)| Series::new(rec.diagnostic_names[j].clone(), PALETTE[c % PALETTE.len()], tr.diag(j)))
                .collect(),
            y_range: None,
        };
        write_figure(dir, "sliding", &format!("{title}: sliding variables"), &[panel], &mut files)?;
    }
    let est: Vec<usize> = rec.estimate_indices().into_iter().map(|(j, _)| j).collect();
    if !est.is_empty() {
        let panel = Panel {
            title: "adaptive estimates".into(),
            y_desc: "estimate".into(),
            log: false,
            series: est
                .iter()
                .enumerate()
                .map(|(c, &j)| Series::new(rec.internal_names[j].clone(), PALETTE[(c + 2) % PALETTE.len()], tr.z(j)))
                .collect(),
            y_range: None,
        };
        write_figure(dir, "adaptive", &format!("{title}: adaptive estimates"), &[panel], &mut files)?;
    }
    let inputs: Vec<Panel> = (0..n)
        .map(|i| {
            let u = tr.u(i);
            let (t, v) = points(&u);
            let range = robust_range(&t, &v);
            let clip = range.and_then(|r| r.clipped).map(|(v, t)| format!(" (start clipped: {} at t = {} s)", short(v), short(t)));
            Panel {
                title: format!("input {}{}", joint(i), clip.unwrap_or_default()),
                y_desc: format!("U [{}]", rec.input_units.get(i).map_or("", String::as_str)),
                log: false,
                series: vec![Series::new(format!("u_{}", joint(i)), PALETTE[3], u)],
                y_range: range.map(|r| (r.lo, r.hi)),
            }
        })
        .collect();
    write_per_joint(dir, "input", &format!("{title}: control input (min/max envelope)"), &inputs, &mut files)?;
    let [eq, et, ed] = [tr.error_norm(0), tr.error_norm(1), tr.error_norm(2)];
    let floor = log_floor(&[&eq.lo, &eq.hi, &et.lo, &et.hi, &ed.lo, &ed.hi]);
    let lg = log10_floor(floor);
    let panel = Panel {
        title: "tracking errors (link side)".into(),
        y_desc: "error [rad], log10".into(),
        log: true,
        series: vec![
            Series::new("‖q − q_d‖", PALETTE[0], eq.map(&lg)),
            Series::new("‖r(θm − θm_d)‖", PALETTE[1], et.map(&lg)),
            Series::new("deflection error", PALETTE[2], ed.map(&lg)),
        ],
        y_range: None,
    };
    write_figure(dir, "errors", &format!("{title}: error norms"), &[panel], &mut files)?;
    Ok(files)
}

/// The buckets of an envelope whose values are all finite and not absurd.
fn sane(e: &Envelope) -> Envelope {
    let ok = |v: f64| v.abs() <= ABSURD;
    let mut out = Envelope { per_bucket: e.per_bucket, ..Default::default() };
    for (((&t, &lo), &hi), &mid) in e.t.iter().zip(&e.lo).zip(&e.hi).zip(&e.mid) {
        if ok(lo) && ok(hi) && ok(mid) {
            out.t.push(t);
            out.lo.push(lo);
            out.hi.push(hi);
            out.mid.push(mid);
        }
    }
    out
}

/// One run of [`plot_compare`].
#[derive(Clone, Copy, Debug)]
pub struct CompareRun<'a> {
    /// Legend label (the controller name).
    pub label: &'a str,
    /// Its samples (up to the divergence when it diverged), as envelopes.
    pub trace: &'a PlotTrace,
    /// When it diverged ([`crate::Divergence::time`]), if it did.
    pub diverged_at: Option<f64>,
}

/// Overlays of several runs (`compare_errors`, `compare_input`): the link and deflection
/// error norms on a log scale, and ‖U‖₂; returns the files written.
///
/// A diverged run is drawn up to its divergence, marked with a cross there and labelled
/// "(diverged at t = …)"; the axes are set by the runs that did not diverge (by all if every
/// run diverged), values beyond them are drawn at the edge. Non-finite values are skipped,
/// absurd ones (beyond 1e100) never set an axis. The input axis leaves out a spike at the
/// start, as in [`plot_run`].
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn plot_compare(dir: &Path, runs: &[CompareRun<'_>], title: &str) -> Result<Vec<PathBuf>, PlotError> {
    let mut files = Vec::new();
    let runs: Vec<&CompareRun> = runs.iter().filter(|r| !r.trace.is_empty()).collect();
    if runs.is_empty() {
        return Ok(files);
    }
    let all_diverged = runs.iter().all(|r| r.diverged_at.is_some());
    let ranging = |r: &CompareRun| all_diverged || r.diverged_at.is_none();
    let label = |r: &CompareRun| match r.diverged_at {
        Some(t) => format!("{} (diverged at t = {} s)", r.label, short(t)),
        None => r.label.to_string(),
    };
    let norms: Vec<[Envelope; 3]> =
        runs.iter().map(|r| [sane(&r.trace.error_norm(0)), sane(&r.trace.error_norm(1)), sane(&r.trace.error_norm(2))]).collect();
    let floor_of: Vec<&[f64]> = runs
        .iter()
        .zip(&norms)
        .filter(|(r, _)| ranging(r))
        .flat_map(|(_, a)| [a[0].lo.as_slice(), a[0].hi.as_slice(), a[2].lo.as_slice(), a[2].hi.as_slice()])
        .collect();
    let lg = log10_floor(log_floor(&floor_of));
    let mk = |which: usize, name: &str| Panel {
        title: name.into(),
        y_desc: "[rad], log10".into(),
        log: true,
        series: runs
            .iter()
            .zip(&norms)
            .enumerate()
            .map(|(c, (r, nm))| Series {
                ranging: ranging(r),
                diverged_at: r.diverged_at,
                ..Series::new(label(r), PALETTE[c % PALETTE.len()], nm[which].map(&lg))
            })
            .collect(),
        y_range: None,
    };
    write_figure(
        dir,
        "compare_errors",
        &format!("{title}: error norms"),
        &[mk(0, "link error ‖q − q_d‖"), mk(2, "deflection error")],
        &mut files,
    )?;
    let mut y_range: Option<(f64, f64)> = None;
    let series: Vec<Series> = runs
        .iter()
        .enumerate()
        .map(|(c, r)| {
            let env = r.trace.input_norm();
            let (t, v) = points(&env);
            if ranging(r) {
                if let Some(rr) = robust_range(&t, &v) {
                    y_range = Some(y_range.map_or((rr.lo, rr.hi), |(lo, hi)| (lo.min(rr.lo), hi.max(rr.hi))));
                }
            }
            Series { ranging: ranging(r), diverged_at: r.diverged_at, ..Series::new(label(r), PALETTE[c % PALETTE.len()], env) }
        })
        .collect();
    let full = value_range(series.iter().map(|s| (&s.env, s.ranging)));
    let clipped = matches!((full, y_range), (Some((a, b)), Some((lo, hi))) if a < lo || b > hi);
    let input = Panel {
        title: if clipped { "‖U‖₂ (start clipped)".into() } else { "‖U‖₂".into() },
        y_desc: "‖U‖".into(),
        log: false,
        series,
        y_range,
    };
    write_figure(dir, "compare_input", &format!("{title}: input norm (min/max envelope)"), &[input], &mut files)?;
    Ok(files)
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_shipped_font_registers_without_any_system_font() {
        if std::env::var("FJM_FONT").is_err() {
            assert!(fonts_available(), "the embedded DejaVu Sans must register");
            assert!(EMBEDDED_FONT.len() > 100_000 && EMBEDDED_FONT[..4] == [0, 1, 0, 0], "a TrueType file");
        }
    }
    use super::*;

    #[test]
    fn envelope_keeps_extremes() {
        let t: Vec<f64> = (0..10_000).map(|k| k as f64 * 1e-3).collect();
        let v: Vec<f64> = (0..10_000).map(|k| if k % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let e = Envelope::new(&t, &v, 100);
        assert_eq!(e.t.len(), 100);
        assert!(e.lo.iter().all(|&l| l == -1.0) && e.hi.iter().all(|&h| h == 1.0));
        assert!(e.has_band());
        let few = Envelope::new(&t[..50], &v[..50], 100);
        assert_eq!((few.per_bucket, few.t.len()), (1, 50));
        assert!(!few.has_band());
    }

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("fjm-plot-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// A record of n joints and `len` samples at 1 kHz: q = sin t, θm = 0, references 0,
    /// u = `u(k)` on every joint, errors scaled by `grow(k)`.
    fn record(n: usize, len: usize, u: impl Fn(usize) -> f64, grow: impl Fn(usize) -> f64) -> Record {
        let mut r = Record {
            controller: "test".into(),
            joint_names: (0..n).map(|i| format!("j{i}")).collect(),
            reduction: vec![1.0; n],
            input_limits: vec![f64::INFINITY; n],
            input_units: vec!["N·m".into(); n],
            ..Record::default()
        };
        for k in 0..len {
            let t = k as f64 * 1e-3;
            r.t.push(t);
            for c in 0..4 * n {
                r.x.push(if c < n { grow(k) * (1.0 + t.sin()) } else { 0.0 });
                r.x_des.push(0.0);
            }
            r.u.extend(std::iter::repeat_n(u(k), n));
        }
        r
    }

    /// Width and height of a PNG (its IHDR chunk).
    fn png_size(p: &Path) -> (u32, u32) {
        let b = std::fs::read(p).unwrap();
        let be = |o: usize| u32::from_be_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
        (be(16), be(20))
    }

    #[test]
    fn the_axis_range_comes_from_the_runs_that_did_not_diverge() {
        let t: Vec<f64> = (0..100).map(|k| k as f64).collect();
        let ok = Envelope::new(&t, &t.iter().map(|x| x.sin()).collect::<Vec<_>>(), 50);
        let blown = Envelope::new(&t, &t.iter().map(|x| 10f64.powf(*x * 0.6)).collect::<Vec<_>>(), 50);
        let (lo, hi) = value_range([(&ok, true), (&blown, false)]).unwrap();
        assert!(lo >= -1.0 && hi <= 1.0 && hi > 0.9, "{lo} {hi}");
        // All diverged: from all, but absurd values (> 1e100) never set it.
        let (lo, hi) = value_range([(&ok, false), (&blown, false)]).unwrap();
        assert!(lo >= -1.0 && hi > 1e50 && hi <= ABSURD, "{lo} {hi}");
        // Non-finite values are skipped; nothing finite: no range.
        let nan = Envelope {
            t: vec![0.0, 1.0],
            lo: vec![f64::NAN, f64::NEG_INFINITY],
            hi: vec![f64::INFINITY, 1e300],
            mid: vec![0.0; 2],
            per_bucket: 1,
        };
        assert_eq!(value_range([(&nan, true)]), None);
        assert_eq!(value_range([(&nan, true), (&ok, false)]), None, "only the ranging series count");
    }

    #[test]
    fn the_input_range_ignores_a_spike_at_the_start() {
        let t: Vec<f64> = (0..10_000).map(|k| k as f64 * 1e-3).collect();
        let mut u: Vec<f64> = t.iter().map(|x| (3.0 * x).sin()).collect();
        u[0] = 500.0;
        u[1] = -80.0;
        let r = robust_range(&t, &u).unwrap();
        assert!(r.lo >= -1.0 && r.hi <= 1.0 && r.hi > 0.99, "{r:?}");
        assert_eq!(r.clipped, Some((500.0, 0.0)));
        // Without a spike, or with one inside the range: the full range, nothing clipped.
        u[0] = 0.0;
        u[1] = 0.5;
        let r = robust_range(&t, &u).unwrap();
        assert_eq!((r.clipped, r.hi), (None, u.iter().cloned().fold(f64::MIN, f64::max)));
        // A late extreme (chattering, saturation) is never clipped.
        u[9000] = 40.0;
        assert_eq!(robust_range(&t, &u).unwrap().hi, 40.0);
        // Non-finite and absurd values are ignored.
        u[5] = f64::NAN;
        u[6] = 1e200;
        assert_eq!(robust_range(&t, &u).unwrap().hi, 40.0);
        assert_eq!(robust_range(&t[..2], &[f64::NAN, f64::INFINITY]), None);
        // Constant after the spike: the range is that constant (the drawing pads it).
        let mut c = vec![2.0; 1000];
        c[0] = -300.0;
        let r = robust_range(&t[..1000], &c).unwrap();
        assert_eq!((r.lo, r.hi, r.clipped), (2.0, 2.0, Some((-300.0, 0.0))));
    }

    #[test]
    fn many_joints_are_split_into_figures_of_bounded_height() {
        assert_eq!(joint_groups(2), vec![0..2]);
        assert_eq!(joint_groups(8), vec![0..8]);
        assert_eq!(joint_groups(20), vec![0..6, 6..13, 13..20]);
        assert_eq!(joint_groups(44).len(), 6);
        assert!(joint_groups(44).iter().all(|g| g.len() <= MAX_JOINTS_PER_FIGURE));
        let dir = scratch("many");
        let rec = record(20, 200, |k| if k == 0 { 1e3 } else { 1.0 }, |_| 1.0);
        let files = plot_run(&dir, &rec, "many").unwrap();
        for stem in ["links", "motors", "input"] {
            assert!(!dir.join(format!("{stem}.png")).exists(), "{stem}");
            for g in 1..=3 {
                let p = dir.join(format!("{stem}_{g}.png"));
                assert!(files.contains(&p) && dir.join(format!("{stem}_{g}.svg")).is_file(), "{}", p.display());
                let (w, h) = png_size(&p);
                assert!(w == 1100 && h <= 260 * MAX_JOINTS_PER_FIGURE as u32 + 40, "{stem}_{g}: {w}×{h}");
            }
            assert!(!dir.join(format!("{stem}_4.png")).exists());
        }
        // Few joints keep the single file names.
        let few = scratch("few");
        plot_run(&few, &record(2, 50, |_| 1.0, |_| 1.0), "few").unwrap();
        for f in ["links", "motors", "input", "errors"] {
            assert!(few.join(format!("{f}.png")).is_file() && few.join(format!("{f}.svg")).is_file(), "{f}");
        }
        std::fs::remove_dir_all(&dir).ok();
        std::fs::remove_dir_all(&few).ok();
    }

    #[test]
    fn a_diverged_run_does_not_break_the_compare_plots() {
        let dir = scratch("diverged");
        let good = record(2, 300, |k| (k as f64 * 0.01).sin(), |k| 1e-3 / (1.0 + k as f64));
        // Grows to 1e56 and beyond, with an infinite and a NaN sample at the end.
        let mut bad = record(2, 120, |k| 10f64.powf(k as f64 * 0.5), |k| 10f64.powf(k as f64 * 0.5));
        let last = bad.x.len() - 8;
        bad.x[last] = f64::INFINITY;
        *bad.u.last_mut().unwrap() = f64::NAN;
        let runs = [
            CompareRun { label: "good", trace: &PlotTrace::from_record(&good), diverged_at: None },
            CompareRun { label: "bad", trace: &PlotTrace::from_record(&bad), diverged_at: Some(0.12) },
        ];
        let files = plot_compare(&dir, &runs, "cmp").unwrap();
        for f in ["compare_errors.png", "compare_errors.svg", "compare_input.png", "compare_input.svg"] {
            assert!(files.contains(&dir.join(f)) && dir.join(f).metadata().unwrap().len() > 1000, "{f}");
        }
        // Every run diverged: still drawn.
        let runs = [CompareRun { label: "bad", trace: &PlotTrace::from_record(&bad), diverged_at: Some(0.12) }];
        let all = dir.join("all");
        std::fs::create_dir_all(&all).unwrap();
        assert_eq!(plot_compare(&all, &runs, "cmp").unwrap().len(), 4);
        std::fs::remove_dir_all(&dir).ok();
    }
}
