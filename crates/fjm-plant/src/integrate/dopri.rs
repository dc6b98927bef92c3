//! [`DormandPrince`]: the embedded Dormand–Prince 5(4) pair with error control, its
//! tableau, [`AdaptiveOptions`] and [`AdaptiveStats`].

use super::{axpy, first_non_finite, IntegrationError};

/// Settings of [`DormandPrince`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// First trial step (`None`: chosen from the initial slope, Hairer's rule).
    pub h_init: Option<f64>,
    /// Smallest step allowed.
    pub h_min: f64,
    /// Largest step allowed.
    pub h_max: f64,
    /// Maximum number of step attempts.
    pub max_steps: usize,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        Self { rtol: 1e-8, atol: 1e-10, h_init: None, h_min: 1e-12, h_max: f64::INFINITY, max_steps: 10_000_000 }
    }
}

/// Counters of an adaptive run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AdaptiveStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, table II.5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// e = b(5th) − b*(4th)
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Embedded Dormand–Prince 5(4) with error control (local extrapolation: the 5th-order
/// solution is propagated). Error norm `√(mean((e_i / (atol + rtol·max(|x_i|, |x_new,i|)))²))`;
/// step factor `0.9 · err^(−1/5)` clamped to [0.2, 5]. A trial step with a non-finite
/// result is rejected and retried 10× smaller; only at `h_min` does it become
/// [`IntegrationError::NonFinite`].
#[derive(Clone, Debug)]
pub struct DormandPrince {
    opts: AdaptiveOptions,
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    x_new: Vec<f64>,
    stats: AdaptiveStats,
}

impl DormandPrince {
    /// Stages for a state of dimension `nx`.
    pub fn new(nx: usize, opts: AdaptiveOptions) -> Self {
        Self { opts, k: std::array::from_fn(|_| vec![0.0; nx]), tmp: vec![0.0; nx], x_new: vec![0.0; nx], stats: AdaptiveStats::default() }
    }

    /// The options.
    pub fn options(&self) -> &AdaptiveOptions {
        &self.opts
    }

    /// Counters of the last run.
    pub fn stats(&self) -> AdaptiveStats {
        self.stats
    }

    /// Integrates from `(t0, x)` to `t_end`, calling `observer(t, x)` after every accepted
    /// step (not at `t0`). On success `x` holds `x(t_end)`.
    ///
    /// # Errors
    /// [`IntegrationError`]; `x` then holds the last accepted state.
    pub fn integrate<F, O>(
        &mut self,
        f: &mut F,
        t0: f64,
        t_end: f64,
        x: &mut [f64],
        mut observer: O,
    ) -> Result<AdaptiveStats, IntegrationError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
        O: FnMut(f64, &[f64]),
    {
        self.integrate_to(f, t0, &[t_end], x, |t, x, _| observer(t, x), true)
    }

    /// Integrates from `(t0, x)` through the increasing output times `times`, landing exactly
    /// on each (steps are shortened, not the step-size controller's proposal), and calls
    /// `observer(t, x)` at each of them only.
    ///
    /// # Errors
    /// As [`DormandPrince::integrate`].
    pub fn integrate_to_times<F, O>(
        &mut self,
        f: &mut F,
        t0: f64,
        times: &[f64],
        x: &mut [f64],
        mut observer: O,
    ) -> Result<AdaptiveStats, IntegrationError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
        O: FnMut(f64, &[f64]),
    {
        self.integrate_to(
            f,
            t0,
            times,
            x,
            |t, x, at_output| {
                if at_output {
                    observer(t, x)
                }
            },
            false,
        )
    }

    fn integrate_to<F, O>(
        &mut self,
        f: &mut F,
        t0: f64,
        times: &[f64],
        x: &mut [f64],
        mut observer: O,
        every_step: bool,
    ) -> Result<AdaptiveStats, IntegrationError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
        O: FnMut(f64, &[f64], bool),
    {
        let nx = self.k[0].len();
        assert_eq!(x.len(), nx, "Dormand–Prince: expected nx = {nx}, got {}", x.len());
        self.stats = AdaptiveStats::default();
        let o = self.opts;
        let mut t = t0;
        let Some(&t_last) = times.last() else { return Ok(self.stats) };
        if t_last <= t0 {
            return Ok(self.stats);
        }
        f(t, x, &mut self.k[0]);
        self.stats.evaluations += 1;
        let mut h = o.h_init.unwrap_or_else(|| self.initial_step(f, t, x)).clamp(o.h_min, o.h_max);
        let mut next = 0;
        while next < times.len() && times[next] <= t0 {
            next += 1;
        }
        let mut attempts = 0usize;
        while next < times.len() {
            let target = times[next];
            attempts += 1;
            if attempts > o.max_steps {
                return Err(IntegrationError::TooManySteps { t, max_steps: o.max_steps });
            }
            // Land exactly on the output time (avoid a sliver step just before it).
            let lands = t + h >= target - 1e-12 * target.abs().max(1.0);
            let h_step = if lands { target - t } else { h };
            let err = self.trial(f, t, h_step, x);
            if !err.is_finite() {
                self.stats.rejected += 1;
                if h_step <= o.h_min {
                    let index = first_non_finite(&self.x_new).unwrap_or(0);
                    return Err(IntegrationError::NonFinite { t: t + h_step, index });
                }
                h = (0.1 * h_step).max(o.h_min);
                continue;
            }
            if err <= 1.0 {
                self.stats.accepted += 1;
                t = if lands { target } else { t + h_step };
                x.copy_from_slice(&self.x_new);
                // FSAL: k7 = f(t + h, x_new) is the next k1.
                self.k.swap(0, 6);
                if lands {
                    next += 1;
                }
                observer(t, x, lands || every_step);
                let fac = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
                // A step shortened to land on an output time does not shrink the proposal.
                h = if lands { h.max(h_step * fac) } else { h_step * fac };
                h = h.clamp(o.h_min, o.h_max);
            } else {
                self.stats.rejected += 1;
                if h_step <= o.h_min {
                    return Err(IntegrationError::StepTooSmall { t, h: h_step * (0.9 * err.powf(-0.2)).max(0.2), h_min: o.h_min });
                }
                h = (h_step * (0.9 * err.powf(-0.2)).max(0.2)).max(o.h_min);
            }
        }
        Ok(self.stats)
    }

    /// Hairer's starting step from `‖x‖`, `‖f(x)‖` and one explicit Euler probe.
    fn initial_step<F: FnMut(f64, &[f64], &mut [f64])>(&mut self, f: &mut F, t: f64, x: &[f64]) -> f64 {
        let o = self.opts;
        let nx = x.len().max(1) as f64;
        let sc = |xi: f64| o.atol + o.rtol * xi.abs();
        let d0 = (x.iter().map(|&xi| (xi / sc(xi)).powi(2)).sum::<f64>() / nx).sqrt();
        let d1 = (x.iter().zip(&self.k[0]).map(|(&xi, &fi)| (fi / sc(xi)).powi(2)).sum::<f64>() / nx).sqrt();
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        axpy(&mut self.tmp, x, h0, &self.k[0]);
        f(t + h0, &self.tmp, &mut self.k[1]);
        self.stats.evaluations += 1;
        let d2 = (x.iter().zip(self.k[1].iter().zip(&self.k[0])).map(|(&xi, (&f1, &f0))| ((f1 - f0) / sc(xi)).powi(2)).sum::<f64>() / nx)
            .sqrt()
            / h0;
        let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(0.2) };
        let h = (100.0 * h0).min(h1);
        if h.is_finite() && h > 0.0 {
            h
        } else {
            1e-6
        }
    }

    /// One trial step: fills `x_new` and `k[1..7]` (k[0] = f(t, x) on entry); returns the
    /// scaled error norm (NaN/∞ if the trial is non-finite).
    fn trial<F: FnMut(f64, &[f64], &mut [f64])>(&mut self, f: &mut F, t: f64, h: f64, x: &[f64]) -> f64 {
        let nx = x.len();
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let tmp = &mut self.tmp;
        for i in 0..nx {
            tmp[i] = x[i] + h * A21 * k1[i];
        }
        f(t + C2 * h, tmp, k2);
        for i in 0..nx {
            tmp[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        f(t + C3 * h, tmp, k3);
        for i in 0..nx {
            tmp[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        f(t + C4 * h, tmp, k4);
        for i in 0..nx {
            tmp[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        f(t + C5 * h, tmp, k5);
        for i in 0..nx {
            tmp[i] = x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        f(t + h, tmp, k6);
        for i in 0..nx {
            self.x_new[i] = x[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        f(t + h, &self.x_new, k7);
        self.stats.evaluations += 6;
        let o = self.opts;
        let mut acc = 0.0;
        for i in 0..nx {
            let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = o.atol + o.rtol * x[i].abs().max(self.x_new[i].abs());
            acc += (e / sc).powi(2);
        }
        if first_non_finite(&self.x_new).is_some() || first_non_finite(k7).is_some() {
            return f64::NAN;
        }
        (acc / nx.max(1) as f64).sqrt()
    }
}
