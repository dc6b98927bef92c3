//! The loop body does not allocate: a counting global allocator sees the same number of
//! allocations for a run of N and of 4N control periods (setup only; fjm-testkit's counter,
//! this thread only).

mod common;

use common::{planar2, MotorPd};
use fjm_control::{ConsistentReference, LinkTrajectory, Reference, Signal};
use fjm_plant::{Channel, Disturbances, Term};
use fjm_sim::{Clock, SampleSink, Simulation};

fjm_testkit::counting_allocator!();

fn simulation(intervals: usize, controller: Box<dyn fjm_control::Controller>, ts: f64) -> Simulation {
    let m = planar2();
    let traj = LinkTrajectory::Signals {
        joints: vec![Signal::Sine { amplitude: 0.5, omega: 1.0, phase: 0.0, offset: 0.0 }, Signal::Constant { value: 0.3 }],
    };
    let mut reference = Box::new(ConsistentReference::new(traj, m.rigid(), m.reduction(), m.stiffness(), m.link_damping()));
    // error_norm makes the loop sample the reference at every RK4 stage.
    let d = Disturbances::none(2)
        .with(Channel::LinkUncertainty, 1, Term::ErrorNorm { c: 0.1, scale_motor_by_reduction: true } + Term::sine(0.1, 1.0, 0.0))
        .padded(2);
    let (mut x0, mut xd0) = (vec![0.0; 8], vec![0.0; 8]);
    reference.sample(0.0, &mut x0, &mut xd0);
    x0[0] += 0.01;
    Simulation {
        plant: m.clone(),
        nominal: m,
        reference,
        controller,
        disturbances: Some(d),
        x0,
        clock: Clock { ts, h: ts / 2.0, substeps: 2, intervals, integrator: Default::default() },
    }
}

fn allocations(intervals: usize, controller: Box<dyn fjm_control::Controller>, ts: f64) -> usize {
    let mut sim = simulation(intervals, controller, ts);
    let mut res = None;
    let n = fjm_testkit::alloc::allocations(|| res = Some(sim.run()));
    let res = res.unwrap();
    assert!(res.divergence.is_none());
    assert_eq!(res.record.len(), intervals + 1);
    n
}

#[test]
fn the_loop_does_not_allocate_per_step() {
    let short = allocations(100, Box::new(MotorPd::new(2, 0.05, 2e-3)), 1e-3);
    let long = allocations(400, Box::new(MotorPd::new(2, 0.05, 2e-3)), 1e-3);
    assert_eq!(short, long, "allocations grow with the number of steps");
}

#[test]
fn the_loop_with_rafsmc_does_not_allocate_per_step() {
    let build = || {
        let m = planar2();
        fjm_control::build_controller(&fjm_control::ControllerSpec::default_for("rafsmc").unwrap(), &m, &[0.0, 0.3], Some(1e-4), &[])
            .unwrap()
    };
    let (a, b) = (build(), build());
    assert_eq!(allocations(100, a, 1e-4), allocations(400, b, 1e-4));
}

#[test]
fn the_stepper_and_its_plant_step_do_not_allocate() {
    // 50 intervals, 300 steps: the stepper starts again from x(0) five times.
    let mut sim = simulation(50, Box::new(MotorPd::new(2, 0.05, 2e-3)), 1e-3);
    let x0 = sim.x0.clone();
    let mut sink = fjm_sim::run::Thinned::new(sim.layout());
    let mut st = sim.stepper().unwrap();
    st.step(&mut sink).unwrap();
    let n = fjm_testkit::alloc::allocations(|| {
        for _ in 0..300 {
            st.step(&mut sink).unwrap();
        }
        for k in 0..20 {
            st.plant_step(k, &x0, &[0.1, -0.1]).unwrap();
        }
    });
    assert_eq!(n, 0, "the stepper allocated {n} times");
    assert!(st.x().iter().all(|v| v.is_finite()));
}

#[test]
fn the_sinks_of_a_run_do_not_allocate_per_sample() {
    // What `fjm run` feeds besides the files: the plot trace (the PNGs' and report.html's
    // envelopes) and the thinned record (the replay). 40 000 samples make the trace merge
    // its buckets four times and the thinned record halve itself twice.
    let sim = simulation(10, Box::new(MotorPd::new(2, 0.05, 2e-3)), 1e-3);
    let layout = sim.layout();
    let mut trace = fjm_sim::plot::PlotTrace::new(&layout);
    let mut thinned = fjm_sim::run::Thinned::new(layout.clone());
    let (x, xd, u) = ([0.1, 0.2, 0.3, 0.4, 0.0, 0.0, 0.0, 0.0], [0.0; 8], [1.0, -1.0]);
    let (diag, z) = (vec![0.5; layout.diagnostic_names.len()], vec![0.0; layout.internal_names.len()]);
    let mut sinks = (&mut trace, &mut thinned);
    let n = fjm_testkit::alloc::allocations(|| {
        for k in 0..40_000 {
            let s = fjm_sim::Sample { k, t: k as f64 * 1e-3, x: &x, x_des: &xd, u: &u, diag: &diag, z: &z };
            sinks.sample(&s);
        }
    });
    assert_eq!(n, 0, "the sinks allocated {n} times");
    assert_eq!(trace.samples(), 40_000);
    assert_eq!(trace.deflection(0).per_bucket, 16);
    assert!(thinned.record.len() <= fjm_sim::run::THINNED_SAMPLES);
}

#[test]
fn the_mat_stream_does_not_allocate_per_sample() {
    // `fjm run --mat`: rows go to a temporary file in fixed chunks, so a run's memory does
    // not grow with its length. 40 000 samples decimated by 3 fill many chunks.
    let sim = simulation(10, Box::new(MotorPd::new(2, 0.05, 2e-3)), 1e-3);
    let layout = sim.layout();
    let dir = fjm_testkit::cli::scratch("mat-stream-no-alloc");
    let path = dir.join("results.mat");
    let mut mat = fjm_sim::mat::MatStream::create(&path, &layout, 3).unwrap();
    let (xd, u) = ([0.0; 8], [1.0, -1.0]);
    let (diag, z) = (vec![0.5; layout.diagnostic_names.len()], vec![0.0; layout.internal_names.len()]);
    let samples = 40_000;
    let n = fjm_testkit::alloc::allocations(|| {
        for k in 0..samples {
            let x = [k as f64, 0.2, 0.3, 0.4, 0.0, 0.0, 0.0, 0.0];
            let s = fjm_sim::Sample { k, t: k as f64 * 1e-3, x: &x, x_des: &xd, u: &u, diag: &diag, z: &z };
            mat.sample(&s);
        }
    });
    assert_eq!(n, 0, "the MAT stream allocated {n} times");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "one temporary column file while the run goes");
    drop(mat);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "the temporary column file is removed");
    std::fs::remove_dir_all(&dir).unwrap();
}
