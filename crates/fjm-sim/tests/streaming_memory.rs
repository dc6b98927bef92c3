//! Streaming runs use memory independent of their length: a counting allocator measures the
//! peak heap bytes of a RAFSMC run on planar2 whose samples go to the streaming sinks of
//! `fjm run` (decimated trajectory file, online metrics, plot envelopes, the `--mat` rows), for N and 10N
//! control samples, and finds no growth; the same run into a `Record` grows (the counter
//! works). One test in this file, so no other test thread allocates meanwhile.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::{planar2, scratch};
use fjm_control::{ConsistentReference, LinkTrajectory, Reference, Signal};
use fjm_sim::mat::MatStream;
use fjm_sim::output::TrajectoryWriter;
use fjm_sim::plot::PlotTrace;
use fjm_sim::{Clock, MetricsAccumulator, MetricsOptions, Simulation};

struct Counting;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(by: usize) {
    let now = CURRENT.fetch_add(by, Ordering::Relaxed) + by;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

// SAFETY: forwards to the system allocator; only counts bytes.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        grew(l.size());
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        CURRENT.fetch_sub(l.size(), Ordering::Relaxed);
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if n >= l.size() {
            grew(n - l.size());
        } else {
            CURRENT.fetch_sub(l.size() - n, Ordering::Relaxed);
        }
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

fn simulation(intervals: usize) -> Simulation {
    let m = planar2();
    let traj = LinkTrajectory::Signals {
        joints: vec![
            Signal::Sine { amplitude: 0.5, omega: 1.0, phase: 0.0, offset: 0.0 },
            Signal::Sine { amplitude: 0.4, omega: 1.3, phase: 0.5, offset: 0.0 },
        ],
    };
    let mut reference = Box::new(ConsistentReference::new(traj, m.rigid(), m.reduction(), m.stiffness(), m.link_damping()));
    let (mut x0, mut xd0) = (vec![0.0; 8], vec![0.0; 8]);
    reference.sample(0.0, &mut x0, &mut xd0);
    x0[0] += 0.05;
    let spec = fjm_control::ControllerSpec::default_for("rafsmc").unwrap();
    let controller = fjm_control::build_controller(&spec, &m, &[0.0, 0.3], Some(5e-4), &[]).unwrap();
    let ts = 5e-4;
    Simulation {
        plant: m.clone(),
        nominal: m,
        reference,
        controller,
        disturbances: None,
        x0,
        clock: Clock { ts, h: ts / 2.0, substeps: 2, intervals, integrator: Default::default() },
    }
}

/// Peak heap bytes above the start of a streaming run of `intervals` control periods.
fn streaming_peak(intervals: usize) -> usize {
    let dir = scratch(&format!("stream-mem-{intervals}"));
    let mut sim = simulation(intervals);
    let base = CURRENT.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let layout = sim.layout();
    let mut traj = TrajectoryWriter::create(&dir.join("trajectory.csv"), &layout, 10).unwrap();
    let mut acc = MetricsAccumulator::new(&layout, &MetricsOptions { transient: 0.5, ..Default::default() }, None);
    let mut trace = PlotTrace::new(&layout);
    // `--mat` with every sample: 4 001 rows stay in its first chunk, 40 001 fill nine.
    let mut mat = MatStream::create(&dir.join("results.mat"), &layout, 1).unwrap();
    let out = sim.run_into(None, &mut (&mut traj, &mut (&mut acc, &mut (&mut trace, &mut mat))), None);
    assert!(out.divergence.is_none() && !out.interrupted);
    assert_eq!(out.samples, intervals + 1);
    assert_eq!(traj.finish().unwrap(), (intervals + 1).div_ceil(10) + usize::from(!intervals.is_multiple_of(10)));
    let m = acc.metrics();
    assert!(m.link_error.rms_after_transient.unwrap() < 1e-2, "{m:?}");
    let peak = PEAK.load(Ordering::Relaxed) - base;
    drop((trace, acc, layout, mat));
    std::fs::remove_dir_all(&dir).ok();
    peak
}

/// Peak heap bytes of the same run kept whole in a `Record`.
fn record_peak(intervals: usize) -> usize {
    let mut sim = simulation(intervals);
    let base = CURRENT.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let res = sim.run();
    assert_eq!(res.record.len(), intervals + 1);
    PEAK.load(Ordering::Relaxed) - base
}

#[test]
fn streaming_memory_does_not_grow_with_the_number_of_samples() {
    let n = 4_000;
    let short = streaming_peak(n);
    let long = streaming_peak(10 * n);
    eprintln!("peak heap: streaming {short} B for {n} samples, {long} B for {} samples", 10 * n);
    assert!(long <= short + 4096, "streaming peak grew from {short} to {long} bytes");
    let (rs, rl) = (record_peak(n), record_peak(10 * n));
    eprintln!("peak heap: record {rs} B for {n} samples, {rl} B for {} samples", 10 * n);
    // A Record holds ≥ 9 · 4n + … f64 per sample: the counter sees the growth.
    assert!(rl > rs + 9 * n * 8 * 8, "the counter did not see a record grow: {rs} → {rl}");
}
