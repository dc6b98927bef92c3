//! The metrics every run reports, computed sample by sample ([`MetricsAccumulator`], memory
//! independent of the run's length) or from a whole [`Record`](crate::run::Record) ([`compute`]).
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
//!
//! This file holds the result types and the metric → column mapping ([`Metrics::columns`]);
//! `online.rs` the [`MetricsAccumulator`], `accumulators.rs` its streaming parts,
//! `format.rs` how a metric is printed.

mod accumulators;
mod format;
mod online;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use accumulators::REACHING_CANDIDATES;
pub use format::{format_metric, format_optional_metric};
pub use online::{compute, error_stats, time_to_stay_below, total_variation_rate, MetricsAccumulator};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::Record;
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
}
