//! The streaming primitives of [`MetricsAccumulator`](super::MetricsAccumulator): a running
//! trapezoidal RMS, error statistics over the run and after the transient, "stays below from
//! here on", and the reaching of ‖s‖ (with its bounded candidate stack). Each takes one
//! sample at a time and keeps O(1) state (the reaching stack at most
//! [`REACHING_CANDIDATES`]).

use super::{ErrorStats, Reaching};

/// Running trapezoidal RMS of a signal: `√((1/T) ∫ v² dt)` over the samples pushed so far
/// (a single sample gives `|v₀|`; samples all at one time, the root mean square).
#[derive(Clone, Copy, Debug)]
pub(super) struct Rms {
    pub(super) count: usize,
    t0: f64,
    t_prev: f64,
    v_prev: f64,
    first_abs: f64,
    trapezoid: f64,
    sum_sq: f64,
}

impl Rms {
    pub(super) const EMPTY: Rms = Rms { count: 0, t0: 0.0, t_prev: 0.0, v_prev: 0.0, first_abs: 0.0, trapezoid: 0.0, sum_sq: 0.0 };

    pub(super) fn push(&mut self, t: f64, v: f64) {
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

    pub(super) fn value(&self) -> f64 {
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
pub(super) fn max_with(m: f64, a: f64) -> f64 {
    if a.is_nan() || m.is_nan() {
        f64::NAN
    } else {
        m.max(a)
    }
}

/// RMS and maximum of one signal, whole run and after the transient.
#[derive(Clone, Copy, Debug)]
pub(super) struct StatsAcc {
    whole: Rms,
    after: Rms,
    max: f64,
    max_after: f64,
}

impl StatsAcc {
    pub(super) const EMPTY: StatsAcc =
        StatsAcc { whole: Rms::EMPTY, after: Rms::EMPTY, max: f64::NEG_INFINITY, max_after: f64::NEG_INFINITY };

    pub(super) fn push(&mut self, t: f64, v: f64, after: bool) {
        self.whole.push(t, v);
        self.max = max_with(self.max, v);
        if after {
            self.after.push(t, v);
            self.max_after = max_with(self.max_after, v);
        }
    }

    pub(super) fn stats(&self) -> ErrorStats {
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
pub(super) struct StayBelow {
    tol: f64,
    first_t: Option<f64>,
    /// The last sample was above the band.
    above: bool,
    /// Time of the sample after the last one above the band.
    since: Option<f64>,
}

impl StayBelow {
    pub(super) fn new(tol: f64) -> Self {
        Self { tol, first_t: None, above: false, since: None }
    }

    pub(super) fn push(&mut self, t: f64, v: f64) {
        if self.first_t.is_none() {
            self.first_t = Some(t);
        }
        if self.above {
            self.since = Some(t);
        }
        self.above = v.is_nan() || v > self.tol;
    }

    pub(super) fn time(&self) -> Option<f64> {
        if self.above {
            None
        } else {
            self.since.or(self.first_t)
        }
    }
}

/// The most samples [`MetricsAccumulator`](super::MetricsAccumulator) keeps as candidates for the reaching time with a
/// relative tolerance (see there).
pub const REACHING_CANDIDATES: usize = 1 << 16;

/// A candidate for the last sample above `rel · max ‖s‖` (not known before the end): a
/// sample larger than every later one, with the time and error of the sample after it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Candidate {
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
pub(super) struct ReachingAcc {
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
    pub(super) fn new(absolute: Option<f64>, relative: f64) -> Self {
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
    pub(super) fn push(&mut self, t: f64, s: f64, error: f64, after: bool) {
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
    pub(super) fn reaching(&self) -> Option<(Reaching, Option<f64>)> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
