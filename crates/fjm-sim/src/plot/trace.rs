//! [`PlotTrace`]: the min/max/mean envelopes of every plotted signal, built sample by sample
//! in bounded memory; [`Envelope`], one signal reduced to buckets.

use fjm_plant::StateRef;

use crate::run::{Record, Sample, SampleSink};

/// At most this many time buckets per series.
pub const MAX_BUCKETS: usize = 1500;

/// Buckets a [`PlotTrace`] holds before it merges neighbours (twice [`MAX_BUCKETS`]).
const TRACE_BUCKETS: usize = 2 * MAX_BUCKETS;

/// The min/max/mean envelopes of every plotted signal of a run, built sample by sample in
/// memory independent of the run's length: at most `2 · MAX_BUCKETS` buckets of equal sample
/// count per signal; when they are full, neighbours merge pairwise (exact minima, maxima and
/// means) and a bucket holds twice as many samples. Feeds [`plot_trace`](super::plot_trace) and
/// [`plot_compare`](super::plot_compare).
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
        let (lo, hi) = (&mut self.lo[base..base + c], &mut self.hi[base..base + c]);
        let (sum, count) = (&mut self.sum[base..base + c], &mut self.count[base..base + c]);
        update_bucket_dispatch(&self.scratch[..c], lo, hi, sum, count);
        self.in_last += 1;
        self.samples += 1;
    }
}

/// One sample into one bucket per channel: min, max, sum and count of the finite values
/// (branch-free over equal-length slices, so the compiler vectorises it; a non-finite value
/// leaves its channel's bucket as it was: min with +∞, max with −∞, + 0, + 0).
#[inline(always)]
fn update_bucket(xs: &[f64], lo: &mut [f64], hi: &mut [f64], sum: &mut [f64], count: &mut [u32]) {
    for ((((&x, lo), hi), sum), count) in xs.iter().zip(lo).zip(hi).zip(sum).zip(count) {
        let ok = x.is_finite();
        *lo = lo.min(if ok { x } else { f64::INFINITY });
        *hi = hi.max(if ok { x } else { f64::NEG_INFINITY });
        *sum += if ok { x } else { 0.0 };
        *count += u32::from(ok);
    }
}

/// [`update_bucket`] compiled for AVX2 (four lanes instead of SSE2's two): the same IEEE
/// operations per channel, so bit-identical buckets (tested; the sign of a zero extreme, which
/// Rust's `min`/`max` leave open, aside).
#[cfg(all(target_arch = "x86_64", not(target_feature = "avx2")))]
#[target_feature(enable = "avx2")]
fn update_bucket_avx2(xs: &[f64], lo: &mut [f64], hi: &mut [f64], sum: &mut [f64], count: &mut [u32]) {
    update_bucket(xs, lo, hi, sum, count);
}

/// [`update_bucket`] in the widest form this CPU runs (the AVX2 copy when the build does not
/// assume AVX2 and the CPU has it; std caches the CPUID check).
#[allow(unsafe_code)] // the one call of a `#[target_feature]` function, after its CPUID check
fn update_bucket_dispatch(xs: &[f64], lo: &mut [f64], hi: &mut [f64], sum: &mut [f64], count: &mut [u32]) {
    #[cfg(all(target_arch = "x86_64", not(target_feature = "avx2")))]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked on the line above), the only requirement of
        // `update_bucket_avx2`.
        return unsafe { update_bucket_avx2(xs, lo, hi, sum, count) };
    }
    update_bucket(xs, lo, hi, sum, count);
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

    pub(super) fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        Envelope {
            t: self.t.clone(),
            lo: self.lo.iter().map(|&v| f(v)).collect(),
            hi: self.hi.iter().map(|&v| f(v)).collect(),
            mid: self.mid.iter().map(|&v| f(v)).collect(),
            per_bucket: self.per_bucket,
        }
    }

    /// True if some bucket spans a visible range (relative to the series' range).
    pub(super) fn has_band(&self) -> bool {
        let range = self.hi.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - self.lo.iter().cloned().fold(f64::INFINITY, f64::min);
        self.per_bucket > 1 && self.lo.iter().zip(&self.hi).any(|(l, h)| h - l > 1e-3 * range.max(1e-300))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dispatched_bucket_update_is_bit_identical_to_the_baseline() {
        // 0..=37 channels (every remainder of 2- and 4-lane loops), finite and non-finite values.
        // The test profile (opt-level 1) vectorises neither copy: there this checks the dispatch
        // and the update; `cargo test --release -p fjm-sim --lib trace` checks the vector code.
        let xs: Vec<f64> = (0..37)
            .map(|k| match k % 9 {
                3 => f64::NAN,
                5 => f64::INFINITY,
                7 => -0.0,
                _ => (k as f64 * 0.77).sin() * 10f64.powi(k % 7 - 3),
            })
            .collect();
        for c in 0..=xs.len() {
            let start: Vec<f64> = (0..c).map(|k| (k as f64 * 1.9).cos()).collect();
            let (mut lo_a, mut hi_a, mut sum_a, mut n_a) = (start.clone(), start.clone(), start.clone(), vec![3u32; c]);
            let (mut lo_b, mut hi_b, mut sum_b, mut n_b) = (start.clone(), start.clone(), start, vec![3u32; c]);
            for _ in 0..3 {
                update_bucket(&xs[..c], &mut lo_a, &mut hi_a, &mut sum_a, &mut n_a);
                update_bucket_dispatch(&xs[..c], &mut lo_b, &mut hi_b, &mut sum_b, &mut n_b);
            }
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!((bits(&lo_a), bits(&hi_a), bits(&sum_a), &n_a), (bits(&lo_b), bits(&hi_b), bits(&sum_b), &n_b), "{c} channels");
        }
    }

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
}
