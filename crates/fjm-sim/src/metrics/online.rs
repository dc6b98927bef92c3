//! [`MetricsAccumulator`]: every metric of a run, one sample at a time (the
//! [`SampleSink`] of the run loop), and [`compute`] over a whole [`Record`]; the same
//! statistics over slices for callers that hold the samples.

use fjm_plant::StateRef;

use super::accumulators::{max_with, ReachingAcc, Rms, StatsAcc, StayBelow};
use super::{ErrorStats, Estimate, Metrics, MetricsOptions};
use crate::run::{Record, Sample, SampleSink};

/// The metrics of a run computed sample by sample, in memory independent of the run's length
/// (the one list that can grow, the candidates for a reaching time with a relative tolerance,
/// is capped at [`REACHING_CANDIDATES`](super::REACHING_CANDIDATES)). [`compute`] on a whole [`Record`] is this, fed every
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
