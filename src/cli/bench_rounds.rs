//! Interleaved timing for `fjm bench`: every quantity is timed once per round (A B C … A B C …)
//! and the statistics are taken over rounds, so that a change of machine load moves all the
//! quantities of a round together instead of biasing whichever was timed last.
//!
//! * A **round** times one chunk of the states (`--chunk`, 50 by default) for each quantity in
//!   turn; round r takes the next chunk and starts at quantity `r mod Q` (the order rotates, so
//!   no quantity is always first after another). `--rounds` passes over all the chunks. Short
//!   rounds (tens of µs per quantity) keep most of them clear of the time slices that other
//!   processes take on a shared machine. One untimed pass warms the caches first.
//! * Per quantity: the **median** over rounds of (time / calls) in ns per call, and the
//!   **spread**, the interquartile range over the median (`(Q3 − Q1) / Q2`).
//! * Per quantity and reference (ABA): the **ratio per round** (its pass time over the
//!   reference's in the same round), then the median and spread of those ratios. A load that
//!   changes between rounds cancels in every ratio; one that changes inside a round spoils
//!   that round's ratios only, and the median ignores a minority of spoiled rounds.
//! * A run is **disturbed** when a spread exceeds [`DISTURBED_SPREAD`]: the times (or, worse,
//!   the ratios) moved from round to round by more than that, and the output says so.
//!
//! The clock is injected ([`Clock`]) so that the tests drive the scheduler and the estimator
//! with a synthetic time and a synthetic load.

use std::time::Instant;

/// A spread (IQR / median) above this marks a quantity's times or ratios as disturbed.
pub const DISTURBED_SPREAD: f64 = 0.10;

/// A source of time in ns (monotone).
pub trait Clock {
    /// The current time in ns since an arbitrary origin.
    fn now_ns(&mut self) -> f64;
}

/// The wall clock ([`Instant`]).
pub struct WallClock(Instant);

impl WallClock {
    /// A clock starting now.
    pub fn new() -> Self {
        Self(Instant::now())
    }
}

impl Default for WallClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for WallClock {
    fn now_ns(&mut self) -> f64 {
        self.0.elapsed().as_nanos() as f64
    }
}

/// One timed quantity: a name and a call taking the index of the state.
pub struct Timed<'a> {
    /// Report name (`aba`, `rafsmc_step`, …).
    pub name: String,
    /// One call at state k.
    pub call: Box<dyn FnMut(usize) + 'a>,
}

impl<'a> Timed<'a> {
    /// A quantity named `name` timing `call`.
    pub fn new(name: impl Into<String>, call: impl FnMut(usize) + 'a) -> Self {
        Self { name: name.into(), call: Box::new(call) }
    }
}

/// ns per call of every quantity in every round: `samples[q][r]`, after one untimed pass of
/// each quantity over all states. The states are split into chunks of at most `chunk`
/// (`0..chunk`, `chunk..2·chunk`, …); round r times chunk `r mod chunks` for every quantity,
/// in the order `r mod Q, r+1 mod Q, …`, each between two readings of `clock`; `passes`
/// passes over all the chunks make `passes · chunks` rounds. Short rounds keep most of them
/// clear of the time slices other processes take.
pub fn time_rounds(quantities: &mut [Timed<'_>], count: usize, chunk: usize, passes: usize, clock: &mut dyn Clock) -> Vec<Vec<f64>> {
    let nq = quantities.len();
    for q in quantities.iter_mut() {
        for k in 0..count {
            (q.call)(k);
        }
    }
    let chunk = chunk.clamp(1, count.max(1));
    let chunks = count.div_ceil(chunk);
    let rounds = passes * chunks;
    let mut samples = vec![Vec::with_capacity(rounds); nq];
    for r in 0..rounds {
        let c = r % chunks;
        let (lo, hi) = (c * chunk, ((c + 1) * chunk).min(count));
        for j in 0..nq {
            let q = (r + j) % nq;
            let call = &mut quantities[q].call;
            let t0 = clock.now_ns();
            for k in lo..hi {
                call(k);
            }
            let t1 = clock.now_ns();
            samples[q].push((t1 - t0) / (hi - lo).max(1) as f64);
        }
    }
    samples
}

/// The `p`-quantile (0 ≤ p ≤ 1) of `v`, linear between order statistics; NaN if empty.
pub fn quantile(v: &[f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let pos = p.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    s[lo] + (pos - lo as f64) * (s[hi] - s[lo])
}

/// Median and spread (IQR / median) of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stat {
    /// The median.
    pub median: f64,
    /// (Q3 − Q1) / median (0 for a constant sample).
    pub spread: f64,
}

impl Stat {
    /// The statistics of `v`.
    pub fn of(v: &[f64]) -> Self {
        let median = quantile(v, 0.5);
        let iqr = quantile(v, 0.75) - quantile(v, 0.25);
        Self { median, spread: if median != 0.0 { iqr / median.abs() } else { 0.0 } }
    }

    /// The spread exceeds [`DISTURBED_SPREAD`].
    pub fn disturbed(&self) -> bool {
        self.spread > DISTURBED_SPREAD
    }
}

/// What `fjm bench` reports of one quantity.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Its name.
    pub name: String,
    /// ns per call over rounds.
    pub time: Stat,
    /// The ratio to the reference quantity, per round, over rounds (`None` without one).
    pub ratio: Option<Stat>,
}

/// Per-quantity statistics of `samples` (from [`time_rounds`]); ratios to `samples[reference]`.
pub fn summarize(names: &[String], samples: &[Vec<f64>], reference: Option<usize>) -> Vec<Summary> {
    names
        .iter()
        .zip(samples)
        .map(|(name, s)| {
            let ratio = reference.map(|r| {
                let per_round: Vec<f64> = s.iter().zip(&samples[r]).map(|(a, b)| a / b).collect();
                Stat::of(&per_round)
            });
            Summary { name: name.clone(), time: Stat::of(s), ratio }
        })
        .collect()
}

/// The warnings of a disturbed run (empty for a steady one): one line naming the quantities
/// whose times spread more than [`DISTURBED_SPREAD`], one for the ratios.
pub fn disturbance_warnings(summaries: &[Summary]) -> Vec<String> {
    let list = |v: Vec<(&str, f64)>| v.iter().map(|(n, s)| format!("{n} {:.0} %", 100.0 * s)).collect::<Vec<_>>().join(", ");
    let times: Vec<(&str, f64)> = summaries.iter().filter(|s| s.time.disturbed()).map(|s| (s.name.as_str(), s.time.spread)).collect();
    let ratios: Vec<(&str, f64)> =
        summaries.iter().filter_map(|s| s.ratio.filter(Stat::disturbed).map(|r| (s.name.as_str(), r.spread))).collect();
    let mut w = Vec::new();
    if !times.is_empty() {
        w.push(format!(
            "disturbed run: times spread (IQR / median) above {:.0} % between rounds: {}; absolute times are suspect",
            100.0 * DISTURBED_SPREAD,
            list(times)
        ));
    }
    if !ratios.is_empty() {
        w.push(format!(
            "disturbed run: ratios spread above {:.0} % between rounds: {}; these ratios are suspect too",
            100.0 * DISTURBED_SPREAD,
            list(ratios)
        ));
    }
    w
}

#[cfg(test)]
mod tests {
    use std::cell::{Cell, RefCell};
    use std::rc::Rc;

    use super::*;

    /// A synthetic clock reading a shared virtual time that the timed calls advance.
    struct Virtual(Rc<Cell<f64>>);
    impl Clock for Virtual {
        fn now_ns(&mut self) -> f64 {
            self.0.get()
        }
    }

    /// Quantities whose call costs `cost[q] · load(t, calls)` ns at virtual time t after
    /// `calls` calls of any quantity.
    fn synthetic<'a>(time: &Rc<Cell<f64>>, costs: &[f64], load: &'a dyn Fn(f64, usize) -> f64) -> Vec<Timed<'a>> {
        let calls = Rc::new(Cell::new(0));
        costs
            .iter()
            .enumerate()
            .map(|(q, &c)| {
                let (time, calls) = (time.clone(), calls.clone());
                Timed::new(format!("q{q}"), move |_k| {
                    time.set(time.get() + c * load(time.get(), calls.get()));
                    calls.set(calls.get() + 1);
                })
            })
            .collect()
    }

    #[test]
    fn rounds_interleave_every_quantity_chunk_by_chunk_with_a_rotating_start() {
        let log = RefCell::new(Vec::new());
        let mut qs: Vec<Timed> = (0..3)
            .map(|q| {
                let log = &log;
                Timed::new(format!("q{q}"), move |k| log.borrow_mut().push((q, k)))
            })
            .collect();
        let time = Rc::new(Cell::new(0.0));
        // 5 states in chunks of 2: [0, 1], [2, 3], [4]; 2 passes = 6 rounds.
        let samples = time_rounds(&mut qs, 5, 2, 2, &mut Virtual(time));
        drop(qs);
        let log = log.into_inner();
        // Warm-up: each quantity over all states.
        let warm: Vec<(usize, usize)> = (0..3).flat_map(|q| (0..5).map(move |k| (q, k))).collect();
        assert_eq!(&log[..15], &warm[..]);
        let chunks: [&[usize]; 3] = [&[0, 1], &[2, 3], &[4]];
        let mut rest = &log[15..];
        for r in 0..6 {
            for j in 0..3 {
                let states = chunks[r % 3];
                let (pass, tail) = rest.split_at(states.len());
                assert!(pass.iter().all(|&(q, _)| q == (r + j) % 3), "round {r}, slot {j}: {pass:?}");
                assert_eq!(pass.iter().map(|&(_, k)| k).collect::<Vec<_>>(), states);
                rest = tail;
            }
        }
        assert!(rest.is_empty());
        assert_eq!(samples.len(), 3);
        assert!(samples.iter().all(|s| s.len() == 6));
    }

    #[test]
    fn per_round_ratios_cancel_a_load_that_steps_up_mid_run() {
        // A build starts at t = 0.5 ms (in round 6 of 51) and makes every call 5× slower.
        let costs = [1000.0, 4300.0, 1700.0];
        let load = |t: f64, _calls: usize| if t < 0.5e6 { 1.0 } else { 5.0 };
        let time = Rc::new(Cell::new(0.0));
        let mut qs = synthetic(&time, &costs, &load);
        let samples = time_rounds(&mut qs, 10, 10, 51, &mut Virtual(time.clone()));
        let names: Vec<String> = qs.iter().map(|q| q.name.clone()).collect();
        let s = summarize(&names, &samples, Some(0));
        for (q, c) in costs.iter().enumerate() {
            let r = s[q].ratio.expect("a reference was given");
            assert!((r.median - c / costs[0]).abs() < 1e-12, "{}: ratio {} vs {}", s[q].name, r.median, c / costs[0]);
            assert!(!r.disturbed(), "ratio spread {}", r.spread);
            // The times themselves did move: most rounds ran at 5×, the early ones at 1×.
            assert!((s[q].time.median - 5.0 * c).abs() < 1e-9 * c);
        }

        // The same load timed one quantity after another (the old scheme) biases the ratio.
        let time = Rc::new(Cell::new(0.0));
        let mut qs = synthetic(&time, &costs, &load);
        let mut clock = Virtual(time.clone());
        let sequential: Vec<f64> = qs
            .iter_mut()
            .map(|q| {
                let t = time_rounds(std::slice::from_mut(q), 10, 10, 51, &mut clock);
                Stat::of(&t[0]).median
            })
            .collect();
        assert!((sequential[1] / sequential[0] - costs[1] / costs[0]).abs() > 1.0, "{sequential:?}");
    }

    #[test]
    fn a_load_changing_every_round_is_flagged_in_the_times_not_the_ratios() {
        let costs = [1000.0, 2000.0];
        // 1× and 3× in alternate rounds (20 calls each): every round sees one load.
        let load = |_t: f64, calls: usize| if (calls / 20).is_multiple_of(2) { 1.0 } else { 3.0 };
        let time = Rc::new(Cell::new(0.0));
        let mut qs = synthetic(&time, &costs, &load);
        let samples = time_rounds(&mut qs, 10, 10, 41, &mut Virtual(time.clone()));
        let names: Vec<String> = qs.iter().map(|q| q.name.clone()).collect();
        let s = summarize(&names, &samples, Some(0));
        assert!(s[1].time.disturbed(), "spread {}", s[1].time.spread);
        let w = disturbance_warnings(&s);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("times spread") && w[0].contains("q1 "), "{w:?}");

        // A steady machine: no warning at all.
        let steady = |_t: f64, _calls: usize| 1.0;
        let time = Rc::new(Cell::new(0.0));
        let mut qs = synthetic(&time, &costs, &steady);
        let samples = time_rounds(&mut qs, 10, 10, 41, &mut Virtual(time.clone()));
        let s = summarize(&names, &samples, Some(0));
        assert!(disturbance_warnings(&s).is_empty());
        assert_eq!(s[1].ratio.unwrap().median, 2.0);
    }

    #[test]
    fn quantiles_and_spread() {
        let v = [5.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert_eq!(quantile(&v, 0.25), 2.0);
        assert_eq!(quantile(&v, 0.75), 4.0);
        assert_eq!(quantile(&[1.0, 2.0], 0.5), 1.5);
        assert!(quantile(&[], 0.5).is_nan());
        let s = Stat::of(&v);
        assert_eq!((s.median, s.spread), (3.0, 2.0 / 3.0));
        assert!(s.disturbed());
        assert!(!Stat::of(&[10.0, 10.2, 10.1, 10.0]).disturbed());
    }
}
