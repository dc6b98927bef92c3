//! The metrics every run reports, computed sample by sample ([`MetricsAccumulator`], memory
//! independent of the run's length) or from a whole [`Record`] ([`compute`]).
//!
//! Per sample k, with `e = x − x_des = [e_q, e_θ, ė_q, ė_θ]`:
//!
//! | metric | signal | unit |
//! |---|---|---|
//! | `link_error` | `‖e_q‖₂ = ‖q − q_d‖₂` | link rad |
//! | `motor_error` | `‖e_θ‖₂ = ‖θm − θm_d‖₂` | motor rad (raw) |
//! | `motor_error_link_side` | `‖r ∘ e_θ‖₂` | link rad |
//! | `deflection_error` | `‖(q − rθm) − (q_d − rθm_d)‖₂ = ‖e_q − r ∘ e_θ‖₂` | link rad |
//!
//! each with its RMS and maximum over the whole run and over `t ≥ transient`. The RMS is the
//! time average by the trapezoidal rule, `√((1/T) ∫ v² dt)` (exact for trigonometric
//! polynomials over whole periods); a single sample gives `|v₀|`.
//!
//! - input: `input_rms = √((1/T) ∫ ‖U‖₂² dt)`, `input_peak = max_k max_i |U_i|`;
//! - `chattering_index = Σ_k Σ_i |U_i(k+1) − U_i(k)| / T` (total variation of U per second);
//! - `saturation_fraction`: the fraction of samples at which some |U_i| is at its limit;
//! - reaching of s (diagnostics `s_0 …`), against a band `‖s‖₂ ≤ tol`: `reaching_time`, the
//!   first sample inside the band, and `sliding_fraction`, the fraction of the samples from
//!   then on that are inside it (under sign switching s reaches the band early and then
//!   chatters in and out of it: the fraction shows that); `staying_time`, the first sample
//!   time after which `‖s‖₂ ≤ tol` holds to the end. `tol` is absolute, or relative to
//!   `max ‖s‖₂`: to the running maximum `max_{τ≤t} ‖s(τ)‖₂` for `reaching_time` and
//!   `sliding_fraction` (so that they stream; the same band once ‖s‖ has peaked, which a run
//!   started off the surface does at t = 0), to the maximum over the whole run for
//!   `staying_time`;
//! - settling time: the first sample time after which `‖e_q‖₂ ≤ band` holds to the end;
//! - adaptive estimates (the internal states the controller's `SignalLayout` marks as α̂, β̂):
//!   final and peak values.
//!
//! A time that is never reached is `None` (`null` in JSON).

use std::collections::BTreeMap;

use fjm_plant::StateRef;
use serde::{Deserialize, Serialize};

use crate::run::{Record, Sample, SampleSink};

/// Options of [`compute`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsOptions {
    /// Start of the "after transient" window \[s\].
    pub transient: f64,
    /// Absolute tolerance on ‖s‖₂ (overrides the relative one).
    pub reaching_tolerance: Option<f64>,
    /// Tolerance relative to max ‖s‖₂.
    pub reaching_relative_tolerance: f64,
    /// Band on ‖e_q‖₂ \[rad\] for the settling time.
    pub settling_band: f64,
}

impl Default for MetricsOptions {
    fn default() -> Self {
        Self { transient: 2.0, reaching_tolerance: None, reaching_relative_tolerance: 1e-3, settling_band: 1e-3 }
    }
}

/// RMS and maximum of a non-negative signal, whole run and after the transient.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ErrorStats {
    /// RMS over the whole run.
    pub rms: f64,
    /// Maximum over the whole run.
    pub max: f64,
    /// RMS over `t ≥ transient` (`None` if no sample is there).
    pub rms_after_transient: Option<f64>,
    /// Maximum over `t ≥ transient`.
    pub max_after_transient: Option<f64>,
}

/// The sliding variables' reaching.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reaching {
    /// max ‖s‖₂.
    pub max_norm: f64,
    /// Final ‖s‖₂.
    pub final_norm: f64,
    /// RMS of ‖s‖₂ after the transient.
    pub rms_after_transient: Option<f64>,
    /// The tolerance used (relative: the final band, `rel · max ‖s‖₂`).
    pub tolerance: f64,
    /// First sample time with ‖s‖₂ inside the band (relative tolerance: against the running
    /// maximum of ‖s‖₂).
    pub reaching_time: Option<f64>,
    /// Fraction of the samples from `reaching_time` on (included) with ‖s‖₂ inside the band
    /// (same band as `reaching_time`).
    pub sliding_fraction: Option<f64>,
    /// First time after which ‖s‖₂ ≤ tolerance to the end.
    pub staying_time: Option<f64>,
}

/// Final and peak value of an adaptive estimate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Value at the last sample.
    #[serde(rename = "final")]
    pub final_value: f64,
    /// Largest value.
    pub peak: f64,
}

/// The metrics of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Control samples used.
    pub samples: usize,
    /// Time covered, last minus first sample \[s\].
    pub duration: f64,
    /// Start of the after-transient window \[s\].
    pub transient: f64,
    /// ‖q − q_d‖₂ \[rad\].
    pub link_error: ErrorStats,
    /// ‖θm − θm_d‖₂ in motor-side rad (raw).
    pub motor_error: ErrorStats,
    /// ‖r ∘ (θm − θm_d)‖₂ in link-side rad.
    pub motor_error_link_side: ErrorStats,
    /// ‖(q − rθm) − (q_d − rθm_d)‖₂ \[link rad\].
    pub deflection_error: ErrorStats,
    /// Per joint: RMS of |q_i − q_d,i| after the transient (whole run if no sample is there).
    pub link_rms_per_joint: Vec<f64>,
    /// √((1/T) ∫ ‖U‖₂² dt).
    pub input_rms: f64,
    /// max |U_i|.
    pub input_peak: f64,
    /// Per joint RMS of U_i.
    pub input_rms_per_joint: Vec<f64>,
    /// Per joint max |U_i|.
    pub input_peak_per_joint: Vec<f64>,
    /// Σ|ΔU| / T, all joints.
    pub chattering_index: f64,
    /// Per joint Σ|ΔU_i| / T.
    pub chattering_index_per_joint: Vec<f64>,
    /// Fraction of samples with some input at its limit.
    pub saturation_fraction: f64,
    /// Reaching of s, when the controller reports `s_*` diagnostics.
    pub sliding: Option<Reaching>,
    /// The band used for the settling time \[rad\].
    pub settling_band: f64,
    /// First time after which ‖e_q‖₂ ≤ band to the end.
    pub settling_time: Option<f64>,
    /// Adaptive estimates by name (`alpha_hat`, `beta_hat`), when the controller has them.
    pub estimates: BTreeMap<String, Estimate>,
}

/// One metric as a named column of a table or CSV (sweeps, `fjm compare`, `fjm run`'s table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Column {
    /// Column name in CSV files (`link_rms_after_transient`).
    pub name: &'static str,
    /// What it is, for people (`link error ‖q − q_d‖ RMS, t ≥ transient [rad]`).
    pub label: &'static str,
    /// Its value (`None`: not defined for this run, e.g. no sample after the transient).
    pub value: Option<f64>,
}

type Getter = fn(&Metrics) -> Option<f64>;

/// The one metric → column mapping: name, label, value.
const COLUMNS: [(&str, &str, Getter); 29] = [
    ("link_rms", "link error ‖q − q_d‖ RMS [rad]", |m| Some(m.link_error.rms)),
    ("link_max", "link error ‖q − q_d‖ max [rad]", |m| Some(m.link_error.max)),
    ("link_rms_after_transient", "link error ‖q − q_d‖ RMS, t ≥ transient [rad]", |m| m.link_error.rms_after_transient),
    ("link_max_after_transient", "link error ‖q − q_d‖ max, t ≥ transient [rad]", |m| m.link_error.max_after_transient),
    ("motor_rms", "motor error ‖θm − θm_d‖ RMS [motor rad]", |m| Some(m.motor_error.rms)),
    ("motor_rms_after_transient", "motor error ‖θm − θm_d‖ RMS, t ≥ transient [motor rad]", |m| {
        m.motor_error.rms_after_transient
    }),
    ("motor_rms_link_side", "motor error ‖r(θm − θm_d)‖ RMS [rad]", |m| Some(m.motor_error_link_side.rms)),
    ("motor_max_link_side", "motor error ‖r(θm − θm_d)‖ max [rad]", |m| Some(m.motor_error_link_side.max)),
    ("motor_rms_link_side_after_transient", "motor error ‖r(θm − θm_d)‖ RMS, t ≥ transient [rad]", |m| {
        m.motor_error_link_side.rms_after_transient
    }),
    ("motor_max_link_side_after_transient", "motor error ‖r(θm − θm_d)‖ max, t ≥ transient [rad]", |m| {
        m.motor_error_link_side.max_after_transient
    }),
    ("deflection_rms", "deflection error RMS [rad]", |m| Some(m.deflection_error.rms)),
    ("deflection_max", "deflection error max [rad]", |m| Some(m.deflection_error.max)),
    ("deflection_rms_after_transient", "deflection error RMS, t ≥ transient [rad]", |m| m.deflection_error.rms_after_transient),
    ("deflection_max_after_transient", "deflection error max, t ≥ transient [rad]", |m| m.deflection_error.max_after_transient),
    ("input_rms", "input RMS", |m| Some(m.input_rms)),
    ("input_peak", "input peak", |m| Some(m.input_peak)),
    ("chattering_index", "chattering index Σ|ΔU|/T [1/s]", |m| Some(m.chattering_index)),
    ("saturation_fraction", "saturation fraction", |m| Some(m.saturation_fraction)),
    ("reaching_time", "reaching time of s: first entry into the band [s]", |m| m.sliding.and_then(|s| s.reaching_time)),
    ("sliding_fraction", "fraction of samples with s in the band after reaching", |m| m.sliding.and_then(|s| s.sliding_fraction)),
    ("staying_time", "time after which s stays in the band [s]", |m| m.sliding.and_then(|s| s.staying_time)),
    ("reaching_tolerance", "tolerance on ‖s‖ of the reaching time", |m| m.sliding.map(|s| s.tolerance)),
    ("sliding_max_norm", "max ‖s‖", |m| m.sliding.map(|s| s.max_norm)),
    ("settling_time", "settling time [s]", |m| m.settling_time),
    ("alpha_hat_final", "α̂ final", |m| m.estimates.get("alpha_hat").map(|e| e.final_value)),
    ("alpha_hat_peak", "α̂ peak", |m| m.estimates.get("alpha_hat").map(|e| e.peak)),
    ("beta_hat_final", "β̂ final", |m| m.estimates.get("beta_hat").map(|e| e.final_value)),
    ("beta_hat_peak", "β̂ peak", |m| m.estimates.get("beta_hat").map(|e| e.peak)),
    ("samples", "control samples", |m| Some(m.samples as f64)),
];

impl Metrics {
    /// Every metric as a [`Column`], in the order of sweep CSVs.
    pub fn columns(&self) -> impl Iterator<Item = Column> + '_ {
        COLUMNS.iter().map(move |(name, label, get)| Column { name, label, value: get(self) })
    }

    /// The names of [`Metrics::columns`], in order.
    pub fn column_names() -> impl Iterator<Item = &'static str> {
        COLUMNS.iter().map(|c| c.0)
    }

    /// The label of a column by name (`None` for an unknown name).
    pub fn column_label(name: &str) -> Option<&'static str> {
        COLUMNS.iter().find(|c| c.0 == name).map(|c| c.1)
    }

    /// One column by name (`None` for an unknown name).
    pub fn column(&self, name: &str) -> Option<Column> {
        self.columns().find(|c| c.name == name)
    }

    /// The value of a column (`None` for an unknown name or an undefined value).
    pub fn value(&self, name: &str) -> Option<f64> {
        self.column(name).and_then(|c| c.value)
    }
}

/// Running trapezoidal RMS of a signal: `√((1/T) ∫ v² dt)` over the samples pushed so far
/// (a single sample gives `|v₀|`; samples all at one time, the root mean square).
#[derive(Clone, Copy, Debug)]
struct Rms {
    count: usize,
    t0: f64,
    t_prev: f64,
    v_prev: f64,
    first_abs: f64,
    trapezoid: f64,
    sum_sq: f64,
}

impl Rms {
    const EMPTY: Rms = Rms { count: 0, t0: 0.0, t_prev: 0.0, v_prev: 0.0, first_abs: 0.0, trapezoid: 0.0, sum_sq: 0.0 };

    fn push(&mut self, t: f64, v: f64) {
        if self.count == 0 {
            self.t0 = t;
            self.first_abs = v.abs();
        } else {
            self.trapezoid += 0.5 * (self.v_prev * self.v_prev + v * v) * (t - self.t_prev);
        }
        self.sum_sq += v * v;
        self.t_prev = t;
        self.v_prev = v;
        self.count += 1;
    }

    fn value(&self) -> f64 {
        match self.count {
            0 => f64::NAN,
            1 => self.first_abs,
            n => {
                let span = self.t_prev - self.t0;
                if span <= 0.0 {
                    (self.sum_sq / n as f64).sqrt()
                } else {
                    (self.trapezoid / span).sqrt()
                }
            }
        }
    }
}

/// The maximum so far; NaN once a NaN was seen, −∞ before any sample.
fn max_with(m: f64, a: f64) -> f64 {
    if a.is_nan() || m.is_nan() {
        f64::NAN
    } else {
        m.max(a)
    }
}

/// RMS and maximum of one signal, whole run and after the transient.
#[derive(Clone, Copy, Debug)]
struct StatsAcc {
    whole: Rms,
    after: Rms,
    max: f64,
    max_after: f64,
}

impl StatsAcc {
    const EMPTY: StatsAcc = StatsAcc { whole: Rms::EMPTY, after: Rms::EMPTY, max: f64::NEG_INFINITY, max_after: f64::NEG_INFINITY };

    fn push(&mut self, t: f64, v: f64, after: bool) {
        self.whole.push(t, v);
        self.max = max_with(self.max, v);
        if after {
            self.after.push(t, v);
            self.max_after = max_with(self.max_after, v);
        }
    }

    fn stats(&self) -> ErrorStats {
        let after = self.after.count > 0;
        ErrorStats {
            rms: self.whole.value(),
            max: self.max,
            rms_after_transient: after.then(|| self.after.value()),
            max_after_transient: after.then_some(self.max_after),
        }
    }
}

/// "The first sample time after which `v ≤ tol` holds to the end", for a tolerance known in
/// advance: the time of the sample after the last one above it (NaN counts as above).
#[derive(Clone, Copy, Debug)]
struct StayBelow {
    tol: f64,
    first_t: Option<f64>,
    /// The last sample was above the band.
    above: bool,
    /// Time of the sample after the last one above the band.
    since: Option<f64>,
}

impl StayBelow {
    fn new(tol: f64) -> Self {
        Self { tol, first_t: None, above: false, since: None }
    }

    fn push(&mut self, t: f64, v: f64) {
        if self.first_t.is_none() {
            self.first_t = Some(t);
        }
        if self.above {
            self.since = Some(t);
        }
        self.above = v.is_nan() || v > self.tol;
    }

    fn time(&self) -> Option<f64> {
        if self.above {
            None
        } else {
            self.since.or(self.first_t)
        }
    }
}

/// The most samples [`MetricsAccumulator`] keeps as candidates for the reaching time with a
/// relative tolerance (see there).
pub const REACHING_CANDIDATES: usize = 1 << 16;

/// A candidate for the last sample above `rel · max ‖s‖` (not known before the end): a
/// sample larger than every later one, with the time and error of the sample after it.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    value: f64,
    next_t: f64,
    next_error: f64,
}

/// The reaching time of ‖s‖ and the error norm at it, online.
///
/// With an absolute tolerance it is a [`StayBelow`]. With a tolerance relative to the final
/// `max ‖s‖₂`, the answer is the last sample above it: it is one of the samples larger than
/// every later one (a decreasing stack), and of those only the ones above `rel · (max so
/// far)` can still be it. That stack stays short for a signal that decays and then stays
/// small (a few thousand samples of the transient); past [`REACHING_CANDIDATES`] every other
/// candidate is dropped, and the time found may be up to one dropped candidate early.
#[derive(Clone, Debug)]
struct ReachingAcc {
    absolute: Option<f64>,
    relative: f64,
    max: f64,
    final_norm: f64,
    /// (time, error) of the first sample.
    first: Option<(f64, f64)>,
    after: Rms,
    /// The last sample's value while it is a candidate (its successor is not known yet).
    pending: Option<f64>,
    /// Relative tolerance: candidates, values strictly decreasing.
    stack: Vec<Candidate>,
    /// The last sample was NaN.
    nan_last: bool,
    /// (time, error) of the sample after the last NaN one.
    nan_since: Option<(f64, f64)>,
    /// A NaN was seen (then only NaN samples are above a NaN tolerance).
    any_nan: bool,
    /// Absolute tolerance: the last sample is above it.
    abs_last: bool,
    /// Absolute tolerance: (time, error) of the sample after the last one above it.
    abs_since: Option<(f64, f64)>,
    /// (time, error) of the first sample inside the band (running maximum).
    entry: Option<(f64, f64)>,
    /// Samples from the entry on, and how many of them were inside the band.
    after_entry: usize,
    inside_after_entry: usize,
}

impl ReachingAcc {
    fn new(absolute: Option<f64>, relative: f64) -> Self {
        Self {
            absolute,
            relative,
            max: f64::NEG_INFINITY,
            final_norm: f64::NAN,
            first: None,
            after: Rms::EMPTY,
            pending: None,
            stack: Vec::with_capacity(if absolute.is_some() { 0 } else { 1024 }),
            nan_last: false,
            nan_since: None,
            any_nan: false,
            abs_last: false,
            abs_since: None,
            entry: None,
            after_entry: 0,
            inside_after_entry: 0,
        }
    }

    /// Sample of time `t`, ‖s‖ = `s`, and the error norm the prediction needs.
    fn push(&mut self, t: f64, s: f64, error: f64, after: bool) {
        if self.first.is_none() {
            self.first = Some((t, error));
        }
        self.final_norm = s;
        self.max = max_with(self.max, s);
        if after {
            self.after.push(t, s);
        }
        if self.nan_last {
            self.nan_since = Some((t, error));
        }
        self.nan_last = s.is_nan();
        self.any_nan |= s.is_nan();
        // Entry and time in the band: against the band known at this sample.
        let band = self.absolute.unwrap_or(self.relative * self.max);
        let inside = s <= band;
        if self.entry.is_none() && inside {
            self.entry = Some((t, error));
        }
        if self.entry.is_some() {
            self.after_entry += 1;
            self.inside_after_entry += usize::from(inside);
        }
        if let Some(tol) = self.absolute {
            if self.abs_last {
                self.abs_since = Some((t, error));
            }
            self.abs_last = s.is_nan() || s > tol;
            return;
        }
        if let Some(value) = self.pending.take() {
            self.stack.push(Candidate { value, next_t: t, next_error: error });
        }
        let floor = self.relative * self.max;
        if self.any_nan || !floor.is_finite() {
            // The tolerance is NaN or infinite: no finite sample can be above it.
            self.stack.clear();
            return;
        }
        while self.stack.last().is_some_and(|c| c.value <= s) {
            self.stack.pop();
        }
        // Candidates at or below rel · (max so far) can never be above the final tolerance.
        let keep = self.stack.partition_point(|c| c.value > floor);
        self.stack.truncate(keep);
        if s > floor {
            self.pending = Some(s);
        }
        if self.stack.len() >= REACHING_CANDIDATES {
            let mut i = 0;
            self.stack.retain(|_| {
                i += 1;
                i % 2 == 0
            });
        }
    }

    /// The reaching and the error at the reaching time (the first entry into the band).
    fn reaching(&self) -> Option<(Reaching, Option<f64>)> {
        let first = self.first?;
        let tolerance = self.absolute.unwrap_or(self.relative * self.max);
        // (time, error) of the sample after the last one above the tolerance (the first
        // sample if none is); None if the last sample is above it.
        let at: Option<(f64, f64)> = if self.absolute.is_some() {
            (!self.abs_last).then(|| self.abs_since.unwrap_or(first))
        } else if self.any_nan || tolerance.is_nan() {
            (!self.nan_last).then(|| self.nan_since.unwrap_or(first))
        } else if self.pending.is_some() {
            None
        } else {
            Some(self.stack.iter().rev().find(|c| c.value > tolerance).map_or(first, |c| (c.next_t, c.next_error)))
        };
        Some((
            Reaching {
                max_norm: self.max,
                final_norm: self.final_norm,
                rms_after_transient: (self.after.count > 0).then(|| self.after.value()),
                tolerance,
                reaching_time: self.entry.map(|e| e.0),
                sliding_fraction: self.entry.map(|_| self.inside_after_entry as f64 / self.after_entry as f64),
                staying_time: at.map(|a| a.0),
            },
            self.entry.map(|e| e.1),
        ))
    }
}

/// The metrics of a run computed sample by sample, in memory independent of the run's length
/// (the one list that can grow, the candidates for a reaching time with a relative tolerance,
/// is capped at [`REACHING_CANDIDATES`]). [`compute`] on a whole [`Record`] is this, fed every
/// sample.
#[derive(Clone, Debug)]
pub struct MetricsAccumulator {
    opts: MetricsOptions,
    n: usize,
    reduction: Vec<f64>,
    input_limits: Vec<f64>,
    sliding: Vec<usize>,
    estimates: Vec<(usize, String)>,
    /// Scale of each state component in the error norm at the reaching time (4n).
    error_scale: Vec<f64>,
    samples: usize,
    t_first: f64,
    t_last: f64,
    link: StatsAcc,
    motor: StatsAcc,
    motor_link: StatsAcc,
    deflection: StatsAcc,
    joint_after: Vec<Rms>,
    joint_whole: Vec<Rms>,
    unorm: Rms,
    u_rms: Vec<Rms>,
    u_peak: Vec<f64>,
    u_prev: Vec<f64>,
    u_tv: Vec<f64>,
    saturated: usize,
    reaching: Option<ReachingAcc>,
    settling: StayBelow,
    estimate_values: Vec<(f64, f64)>,
    s0: Option<f64>,
}

impl MetricsAccumulator {
    /// An accumulator for runs with the names and plant constants of `layout` (a [`Record`],
    /// possibly without samples). `error_scale` (4n, default all 1) weighs the state error
    /// whose norm at the reaching time [`MetricsAccumulator::error_at_reaching`] returns.
    ///
    /// # Panics
    /// If `error_scale` is given and not 4n long.
    pub fn new(layout: &Record, opts: &MetricsOptions, error_scale: Option<Vec<f64>>) -> Self {
        let n = layout.n();
        let error_scale = error_scale.unwrap_or_else(|| vec![1.0; 4 * n]);
        assert_eq!(error_scale.len(), 4 * n, "error_scale: expected 4n = {}", 4 * n);
        let sliding = layout.sliding_indices();
        let estimates: Vec<(usize, String)> = layout.estimate_indices().into_iter().map(|(j, name)| (j, name.to_string())).collect();
        Self {
            opts: *opts,
            n,
            reduction: layout.reduction.clone(),
            input_limits: layout.input_limits.clone(),
            reaching: (!sliding.is_empty()).then(|| ReachingAcc::new(opts.reaching_tolerance, opts.reaching_relative_tolerance)),
            sliding,
            estimate_values: vec![(f64::NAN, f64::NEG_INFINITY); estimates.len()],
            estimates,
            error_scale,
            samples: 0,
            t_first: 0.0,
            t_last: 0.0,
            link: StatsAcc::EMPTY,
            motor: StatsAcc::EMPTY,
            motor_link: StatsAcc::EMPTY,
            deflection: StatsAcc::EMPTY,
            joint_after: vec![Rms::EMPTY; n],
            joint_whole: vec![Rms::EMPTY; n],
            unorm: Rms::EMPTY,
            u_rms: vec![Rms::EMPTY; n],
            u_peak: vec![f64::NEG_INFINITY; n],
            u_prev: vec![0.0; n],
            u_tv: vec![0.0; n],
            saturated: 0,
            settling: StayBelow::new(opts.settling_band),
            s0: None,
        }
    }

    /// Adds one control sample. Does not allocate (except, rarely, to grow the reaching-time
    /// candidates, see the type's doc).
    pub fn push(&mut self, t: f64, x: &[f64], x_des: &[f64], u: &[f64], diag: &[f64], z: &[f64]) {
        let n = self.n;
        let r = &self.reduction;
        if self.samples == 0 {
            self.t_first = t;
        }
        self.t_last = t;
        let after = t >= self.opts.transient - 1e-12;
        let (mut a, mut b, mut c, mut d, mut e) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut sat = false;
        let (xs, xs_des) = (StateRef::split(x, n), StateRef::split(x_des, n));
        for i in 0..n {
            let eq = xs.q[i] - xs_des.q[i];
            let et = xs.theta[i] - xs_des.theta[i];
            a += eq * eq;
            b += et * et;
            c += (r[i] * et) * (r[i] * et);
            let ed = eq - r[i] * et;
            d += ed * ed;
            e += u[i] * u[i];
            self.joint_whole[i].push(t, eq.abs());
            if after {
                self.joint_after[i].push(t, eq.abs());
            }
            self.u_rms[i].push(t, u[i]);
            self.u_peak[i] = max_with(self.u_peak[i], u[i].abs());
            if self.samples > 0 {
                self.u_tv[i] += (u[i] - self.u_prev[i]).abs();
            }
            self.u_prev[i] = u[i];
            let l = self.input_limits[i];
            if l.is_finite() && u[i].abs() >= l * (1.0 - 1e-12) {
                sat = true;
            }
        }
        let link = a.sqrt();
        self.link.push(t, link, after);
        self.motor.push(t, b.sqrt(), after);
        self.motor_link.push(t, c.sqrt(), after);
        self.deflection.push(t, d.sqrt(), after);
        self.unorm.push(t, e.sqrt());
        self.saturated += usize::from(sat);
        self.settling.push(t, link);
        if let Some(reach) = self.reaching.as_mut() {
            let s = self.sliding.iter().map(|&i| diag[i].powi(2)).sum::<f64>().sqrt();
            if self.s0.is_none() {
                self.s0 = Some(s);
            }
            let err: f64 = (0..4 * n).map(|j| (self.error_scale[j] * (x[j] - x_des[j])).powi(2)).sum::<f64>().sqrt();
            reach.push(t, s, err, after);
        }
        for ((j, _), (fin, peak)) in self.estimates.iter().zip(&mut self.estimate_values) {
            *fin = z[*j];
            *peak = max_with(*peak, z[*j]);
        }
        self.samples += 1;
    }

    /// Samples pushed so far.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// ‖s‖₂ at the first sample (controllers with sliding variables).
    pub fn initial_sliding_norm(&self) -> Option<f64> {
        self.s0
    }

    /// The weighted error norm `‖scale ∘ (x − x_des)‖₂` at the reaching time (`None` if s
    /// never reached its band or the controller has no sliding variables).
    pub fn error_at_reaching(&self) -> Option<f64> {
        self.reaching.as_ref().and_then(|r| r.reaching()).and_then(|(_, e)| e)
    }

    /// The metrics of the samples so far.
    pub fn metrics(&self) -> Metrics {
        let len = self.samples;
        let span = self.t_last - self.t_first;
        let link_rms_per_joint =
            self.joint_after.iter().zip(&self.joint_whole).map(|(a, w)| if a.count > 0 { a.value() } else { w.value() }).collect();
        let input_peak_per_joint = self.u_peak.clone();
        let chattering_index_per_joint: Vec<f64> = self
            .u_tv
            .iter()
            .map(|tv| {
                if len < 2 {
                    0.0
                } else if span > 0.0 {
                    tv / span
                } else {
                    0.0
                }
            })
            .collect();
        Metrics {
            samples: len,
            duration: if len > 0 { span } else { 0.0 },
            transient: self.opts.transient,
            link_error: self.link.stats(),
            motor_error: self.motor.stats(),
            motor_error_link_side: self.motor_link.stats(),
            deflection_error: self.deflection.stats(),
            link_rms_per_joint,
            input_rms: self.unorm.value(),
            input_peak: input_peak_per_joint.iter().fold(f64::NEG_INFINITY, |m, &a| max_with(m, a)),
            input_rms_per_joint: self.u_rms.iter().map(Rms::value).collect(),
            input_peak_per_joint,
            chattering_index: chattering_index_per_joint.iter().sum(),
            chattering_index_per_joint,
            saturation_fraction: if len > 0 { self.saturated as f64 / len as f64 } else { 0.0 },
            sliding: self.reaching.as_ref().and_then(|r| r.reaching()).map(|(r, _)| r),
            settling_band: self.opts.settling_band,
            settling_time: self.settling.time(),
            estimates: self
                .estimates
                .iter()
                .zip(&self.estimate_values)
                .map(|((_, name), &(f, p))| (name.clone(), Estimate { final_value: f, peak: p }))
                .collect(),
        }
    }
}

/// The stats of a signal `v` sampled at `t`.
pub fn error_stats(t: &[f64], v: &[f64], transient: f64) -> ErrorStats {
    let mut acc = StatsAcc::EMPTY;
    for (&ti, &vi) in t.iter().zip(v) {
        acc.push(ti, vi, ti >= transient - 1e-12);
    }
    acc.stats()
}

/// First sample time after which `v ≤ tol` holds to the end (`None` if the last sample is
/// above it).
pub fn time_to_stay_below(t: &[f64], v: &[f64], tol: f64) -> Option<f64> {
    let mut acc = StayBelow::new(tol);
    for (&ti, &vi) in t.iter().zip(v) {
        acc.push(ti, vi);
    }
    acc.time()
}

/// Total variation per second, `Σ |v(k+1) − v(k)| / T`.
pub fn total_variation_rate(t: &[f64], v: &[f64]) -> f64 {
    if v.len() < 2 {
        return 0.0;
    }
    let span = t[t.len() - 1] - t[0];
    let tv: f64 = v.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    if span > 0.0 {
        tv / span
    } else {
        0.0
    }
}

impl SampleSink for MetricsAccumulator {
    fn sample(&mut self, s: &Sample<'_>) {
        self.push(s.t, s.x, s.x_des, s.u, s.diag, s.z);
    }
}

/// Computes the metrics of a record (through [`MetricsAccumulator`]).
pub fn compute(rec: &Record, opts: &MetricsOptions) -> Metrics {
    let mut acc = MetricsAccumulator::new(rec, opts, None);
    for k in 0..rec.len() {
        acc.push(rec.t[k], rec.x(k), rec.x_des(k), rec.u(k), rec.diag(k), rec.z(k));
    }
    acc.metrics()
}

/// A metric as the run table, the compare table and `report.html` print it: 4 decimals for
/// magnitudes in [1e-2, 1e4) and for 0, 3 significant decimals in exponent form otherwise,
/// non-finite values as Rust prints them.
pub fn format_metric(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

/// [`format_metric`], with `–` for a metric that has no value (e.g. no sample after the
/// transient).
pub fn format_optional_metric(v: Option<f64>) -> String {
    v.map_or_else(|| "–".to_string(), format_metric)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A 1-joint record with q_d = 0, θm_d = 0 and the given signals.
    fn record(t: &[f64], q: impl Fn(f64) -> f64, th: impl Fn(f64) -> f64, u: impl Fn(f64) -> f64, r: f64) -> Record {
        let mut rec = Record {
            controller: "test".into(),
            joint_names: vec!["j".into()],
            diagnostic_names: vec!["s_0".into(), "K".into()],
            internal_names: vec!["alpha_hat".into()],
            signals: fjm_control::SignalLayout { sliding: 0..1, gain: Some(1), estimates: vec![(fjm_control::EstimateKind::Alpha, 0)] },
            reduction: vec![r],
            input_limits: vec![1.0],
            ..Default::default()
        };
        for &ti in t {
            rec.t.push(ti);
            rec.x.extend([q(ti), th(ti), 0.0, 0.0]);
            rec.x_des.extend([0.0; 4]);
            rec.u.push(u(ti));
            rec.diag.extend([(-ti).exp(), 1.0]);
            rec.z.push(ti.min(3.0));
        }
        rec
    }

    fn grid(t_end: f64, n: usize) -> Vec<f64> {
        (0..=n).map(|k| t_end * k as f64 / n as f64).collect()
    }

    #[test]
    fn rms_of_a_sine_over_whole_periods_is_amplitude_over_sqrt2() {
        let t = grid(4.0 * PI, 400);
        let rec = record(&t, |t| 0.3 * t.sin(), |_| 0.0, |_| 0.0, 1.0);
        let m = compute(&rec, &MetricsOptions { transient: 2.0 * PI, ..Default::default() });
        // ‖e_q‖ = 0.3 |sin t|: RMS 0.3/√2 exactly by the trapezoidal rule.
        assert!((m.link_error.rms - 0.3 / 2f64.sqrt()).abs() < 1e-12, "{}", m.link_error.rms);
        assert!((m.link_error.rms_after_transient.unwrap() - 0.3 / 2f64.sqrt()).abs() < 1e-12);
        assert!((m.link_error.max - 0.3).abs() < 1e-12);
        assert_eq!(m.motor_error.rms, 0.0);
    }

    #[test]
    fn motor_errors_raw_scaled_and_deflection() {
        let t = grid(1.0, 10);
        // e_q = 0.01, e_θ = 2 with r = 0.01: raw 2, link side 0.02, deflection |0.01 − 0.02|.
        let rec = record(&t, |_| 0.01, |_| 2.0, |_| 0.0, 0.01);
        let m = compute(&rec, &MetricsOptions::default());
        assert!((m.motor_error.rms - 2.0).abs() < 1e-12);
        assert!((m.motor_error_link_side.rms - 0.02).abs() < 1e-12);
        assert!((m.deflection_error.max - 0.01).abs() < 1e-12);
        assert_eq!(m.link_error.rms_after_transient, None, "no sample after t = 2");
    }

    #[test]
    fn chattering_index_of_a_sine_is_four_amplitudes_per_period() {
        // U = 0.5 sin(2π t) over 3 periods, samples at the peaks: TV = 3 · 4 · 0.5 over 3 s.
        let t = grid(3.0, 1200);
        let rec = record(&t, |_| 0.0, |_| 0.0, |t| 0.5 * (2.0 * PI * t).sin(), 1.0);
        let m = compute(&rec, &MetricsOptions::default());
        assert!((m.chattering_index - 2.0).abs() < 1e-9, "{}", m.chattering_index);
        assert!((m.input_rms - 0.5 / 2f64.sqrt()).abs() < 1e-12);
        assert!((m.input_peak - 0.5).abs() < 1e-12);
        assert_eq!(m.saturation_fraction, 0.0);
    }

    #[test]
    fn saturation_fraction_counts_samples_at_the_limit() {
        // U = clamp(2 sin t, −1, 1) on [0, 2π]: |2 sin t| ≥ 1 on 2/3 of the period.
        let t = grid(2.0 * PI, 6000);
        let rec = record(&t, |_| 0.0, |_| 0.0, |t| (2.0 * t.sin()).clamp(-1.0, 1.0), 1.0);
        let m = compute(&rec, &MetricsOptions::default());
        assert!((m.saturation_fraction - 2.0 / 3.0).abs() < 1e-3, "{}", m.saturation_fraction);
    }

    #[test]
    fn reaching_and_settling_times() {
        // ‖s‖ = e^{−t}, max 1: tol 1e-3 is reached at t = ln 1000 (first sample after it).
        let t = grid(10.0, 10000);
        let rec = record(&t, |t| 0.1 * (-2.0 * t).exp(), |_| 0.0, |_| 0.0, 1.0);
        let m = compute(&rec, &MetricsOptions { settling_band: 1e-3, ..Default::default() });
        let s = m.sliding.unwrap();
        assert!((s.reaching_time.unwrap() - 1000f64.ln()).abs() < 1.1e-3, "{:?}", s.reaching_time);
        // 0.1 e^{−2t} ≤ 1e-3 from t = ln(100)/2.
        assert!((m.settling_time.unwrap() - 100f64.ln() / 2.0).abs() < 1.1e-3);
        let abs = compute(&rec, &MetricsOptions { reaching_tolerance: Some(0.5), ..Default::default() });
        assert!((abs.sliding.unwrap().reaching_time.unwrap() - 2f64.ln()).abs() < 1.1e-3);
    }

    #[test]
    fn a_signal_that_leaves_the_band_at_the_end_never_settles() {
        let t = grid(1.0, 10);
        assert_eq!(time_to_stay_below(&t, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], 0.5), None);
        assert_eq!(time_to_stay_below(&t, &[0.0; 11], 0.5), Some(0.0));
    }

    #[test]
    fn estimates_final_and_peak() {
        let t = grid(5.0, 50);
        let rec = record(&t, |_| 0.0, |_| 0.0, |_| 0.0, 1.0);
        let m = compute(&rec, &MetricsOptions::default());
        let a = m.estimates["alpha_hat"];
        assert_eq!((a.final_value, a.peak), (3.0, 3.0));
    }

    #[test]
    fn online_reaching_is_the_sample_after_the_last_one_above_the_final_tolerance() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = move || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..200 {
            let len = 1 + (rnd() * 400.0) as usize;
            let t: Vec<f64> = (0..len).map(|k| k as f64 * 0.01).collect();
            // Decaying with noise and late bumps; sometimes growing at the end.
            let v: Vec<f64> = (0..len)
                .map(|k| {
                    let base = (-(k as f64) / (5.0 + 50.0 * rnd())).exp() * (1.0 + 0.5 * rnd());
                    base + if rnd() < 0.03 { 0.05 * rnd() } else { 0.0 } + if case % 7 == 0 && k + 3 > len { 1.0 } else { 0.0 }
                })
                .collect();
            let e: Vec<f64> = (0..len).map(|_| rnd()).collect();
            for (abs, rel) in [(None, 1e-2), (None, 1e-3), (Some(0.02), 0.0)] {
                let mut acc = ReachingAcc::new(abs, rel);
                for k in 0..len {
                    acc.push(t[k], v[k], e[k], true);
                }
                let (r, err) = acc.reaching().unwrap();
                let tol = abs.unwrap_or(rel * v.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
                let expect = match v.iter().rposition(|&a| a > tol) {
                    None => Some(0),
                    Some(k) if k + 1 < len => Some(k + 1),
                    Some(_) => None,
                };
                assert_eq!(r.staying_time, expect.map(|k| t[k]), "case {case} {abs:?} {rel}");
                assert_eq!(r.tolerance, tol);
                // Entry and fraction: against the band known at each sample.
                let mut peak = f64::NEG_INFINITY;
                let inside: Vec<bool> = v
                    .iter()
                    .map(|&a| {
                        peak = peak.max(a);
                        a <= abs.unwrap_or(rel * peak)
                    })
                    .collect();
                let entry = inside.iter().position(|&b| b);
                assert_eq!(r.reaching_time, entry.map(|k| t[k]), "case {case} {abs:?} {rel}");
                assert_eq!(err, entry.map(|k| e[k]), "case {case}");
                let fraction = entry.map(|k| inside[k..].iter().filter(|&&b| b).count() as f64 / (len - k) as f64);
                assert_eq!(r.sliding_fraction, fraction, "case {case}");
            }
        }
    }

    #[test]
    fn chattering_after_an_early_entry_is_a_fraction_not_a_late_reaching() {
        // ‖s‖ falls from 1 into the band 1e-3 at sample 10, then every fourth sample jumps out.
        let mut acc = ReachingAcc::new(None, 1e-3);
        for k in 0..1000 {
            let v = if k < 10 {
                1.0 - 0.1 * k as f64
            } else if k % 4 == 0 {
                2e-3
            } else {
                1e-4
            };
            acc.push(k as f64 * 0.01, v, 0.0, true);
        }
        let r = acc.reaching().unwrap().0;
        assert!((r.reaching_time.unwrap() - 0.10).abs() < 1e-12, "{:?}", r.reaching_time);
        // From sample 10 on: 990 samples, 247 of them (k = 12, 16, …, 996) outside.
        assert!((r.sliding_fraction.unwrap() - 743.0 / 990.0).abs() < 1e-12, "{:?}", r.sliding_fraction);
        assert!((r.staying_time.unwrap() - 9.97).abs() < 1e-9, "{:?}", r.staying_time);
    }

    #[test]
    fn reaching_candidates_stay_few_for_a_decaying_norm() {
        let mut acc = ReachingAcc::new(None, 1e-3);
        for k in 0..200_000 {
            let t = k as f64 * 1e-4;
            acc.push(t, (-t / 0.05).exp() + 1e-9 * (k % 3) as f64, 0.0, true);
        }
        // Values above 1e-3 · max last ln(1000) · 0.05 s ≈ 3454 samples.
        assert!(acc.stack.len() < 3500, "{}", acc.stack.len());
        let reach = acc.reaching().unwrap().0;
        for t in [reach.reaching_time.unwrap(), reach.staying_time.unwrap()] {
            assert!((t - 1000f64.ln() * 0.05).abs() < 2e-4, "{t}");
        }
    }
}
