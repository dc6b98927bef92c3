//! The sampled-data loop: sample times, zero-order hold, the internal-state update, x̂ at the
//! RK4 stage times, divergence handling.

mod common;

use common::{planar2, Clockwork, MotorPd};
use fjm_control::{ConsistentReference, LinkTrajectory, Reference, Signal};
use fjm_plant::{Channel, DisturbanceInputs, Disturbances, FjmModel, PlantWorkspace, Rk4, Term};
use fjm_sim::{compute_metrics, Clock, Divergence, MetricsOptions, Simulation};

fn trajectory() -> LinkTrajectory {
    LinkTrajectory::Signals {
        joints: vec![
            Signal::Sine { amplitude: 0.5, omega: 1.0, phase: 0.0, offset: 0.0 },
            Signal::Sine { amplitude: 0.4, omega: 1.3, phase: 0.5, offset: 0.0 },
        ],
    }
}

fn reference(m: &FjmModel) -> Box<dyn Reference> {
    Box::new(ConsistentReference::new(trajectory(), m.rigid(), m.reduction(), m.stiffness(), m.link_damping()))
}

fn start(m: &FjmModel) -> Vec<f64> {
    let mut r = reference(m);
    let (mut x, mut xd) = (vec![0.0; m.nx()], vec![0.0; m.nx()]);
    r.sample(0.0, &mut x, &mut xd);
    x
}

fn clock(ts: f64, substeps: usize, intervals: usize) -> Clock {
    Clock { ts, h: ts / substeps as f64, substeps, intervals, integrator: Default::default() }
}

#[test]
fn samples_are_at_k_ts_and_internal_states_advance_by_ts_zdot() {
    let m = planar2();
    let mut sim = Simulation {
        plant: m.clone(),
        nominal: m.clone(),
        reference: reference(&m),
        controller: Box::new(Clockwork { n: 2, slope: 0.0, nan_after: f64::INFINITY }),
        disturbances: None,
        x0: start(&m),
        clock: clock(1e-3, 4, 50),
    };
    let res = sim.run();
    assert!(res.divergence.is_none());
    let rec = &res.record;
    assert_eq!(rec.len(), 51, "samples at k = 0 … N");
    for k in 0..rec.len() {
        assert_eq!(rec.t[k], k as f64 * 1e-3);
        // z(0) = t0 = 0, z_{k+1} = z_k + Ts · 1
        assert!((rec.z(k)[0] - rec.t[k]).abs() < 1e-15, "z at sample {k}");
    }
    assert_eq!(rec.state_names()[..4], ["q_shoulder", "q_elbow", "thm_shoulder", "thm_elbow"]);
}

/// The same loop written out by hand: input held over the control period, RK4 substeps, the
/// reference sampled at every stage time for `x̂`.
#[test]
fn the_loop_equals_a_hand_written_sampled_data_integration() {
    let m = planar2();
    let d = Disturbances::none(2)
        .with(Channel::LinkUncertainty, 0, Term::ErrorNorm { c: 3.0, scale_motor_by_reduction: true })
        .with(Channel::MotorDisturbance, 1, Term::sine(0.01, 5.0, 0.0))
        .padded(2);
    let ck = clock(2e-3, 5, 40);
    let x0 = {
        let mut x = start(&m);
        x[0] += 0.05;
        x
    };
    let slope = 0.3;
    let mut sim = Simulation {
        plant: m.clone(),
        nominal: m.clone(),
        reference: reference(&m),
        controller: Box::new(Clockwork { n: 2, slope, nan_after: f64::INFINITY }),
        disturbances: Some(d.clone()),
        x0: x0.clone(),
        clock: ck,
    };
    let res = sim.run();
    assert!(res.divergence.is_none());

    let mut r = reference(&m);
    let mut ws = PlantWorkspace::new(&m);
    let mut rk = Rk4::new(8);
    let mut x = x0;
    let (mut xd, mut xdd, mut xhat) = (vec![0.0; 8], vec![0.0; 8], vec![0.0; 8]);
    for k in 0..ck.intervals {
        assert_eq!(res.record.x(k), &x[..], "state at sample {k}");
        let u = [slope * ck.time(k); 2];
        assert_eq!(res.record.u(k), &u[..]);
        for j in 0..ck.substeps {
            let mut f = |tau: f64, xs: &[f64], out: &mut [f64]| {
                r.sample(tau, &mut xd, &mut xdd);
                for i in 0..8 {
                    xhat[i] = xs[i] - xd[i];
                }
                m.derivatives(&mut ws, tau, xs, &u, &DisturbanceInputs { disturbances: Some(&d), x_hat: Some(&xhat) }, out);
            };
            rk.step(&mut f, (k * ck.substeps + j) as f64 * ck.h, ck.h, &mut x).unwrap();
        }
    }
    assert_eq!(res.record.x(ck.intervals), &x[..]);
}

#[test]
fn motor_pd_tracks_the_consistent_reference() {
    let m = planar2();
    let mut x0 = start(&m);
    x0[0] += 0.02;
    let mut sim = Simulation {
        plant: m.clone(),
        nominal: m.clone(),
        reference: reference(&m),
        controller: Box::new(MotorPd::new(2, 0.05, 2e-3)),
        disturbances: None,
        x0,
        clock: clock(1e-3, 5, 1000),
    };
    let res = sim.run();
    assert!(res.divergence.is_none(), "{:?}", res.divergence);
    let met = compute_metrics(&res.record, &MetricsOptions { transient: 0.5, ..Default::default() });
    assert!(met.link_error.max_after_transient.unwrap() < met.link_error.max, "{met:?}");
    assert!(met.link_error.rms.is_finite() && met.input_rms.is_finite());
    assert!(met.sliding.is_none(), "no s_* diagnostics");
}

#[test]
fn a_diverging_run_stops_with_the_state_index_and_keeps_its_samples() {
    let m = planar2();
    // Positive feedback on the motor angle with a huge gain.
    let mut x0 = start(&m);
    x0[2] += 1e-3;
    let ck = clock(1e-3, 2, 2000);
    let mut sim = Simulation {
        plant: m.clone(),
        nominal: m.clone(),
        reference: reference(&m),
        controller: Box::new(MotorPd::new(2, -1e6, 0.0)),
        disturbances: None,
        x0,
        clock: ck,
    };
    let res = sim.run();
    let Some(Divergence::State { t, index, name }) = res.divergence.clone() else {
        panic!("expected a state divergence, got {:?}", res.divergence)
    };
    let rec = &res.record;
    assert!(!rec.is_empty() && rec.len() < ck.intervals + 1);
    assert!(rec.x.iter().chain(&rec.u).all(|v| v.is_finite()), "only finite samples are kept");
    assert!(t > *rec.t.last().unwrap() && t <= rec.t.last().unwrap() + ck.ts + 1e-12);
    assert!(index < 8);
    assert_eq!(name, rec.state_names()[index]);
}

#[test]
fn a_non_finite_input_is_reported_at_its_sample() {
    let m = planar2();
    let mut sim = Simulation {
        plant: m.clone(),
        nominal: m.clone(),
        reference: reference(&m),
        controller: Box::new(Clockwork { n: 2, slope: 0.0, nan_after: 0.0105 }),
        disturbances: None,
        x0: start(&m),
        clock: clock(1e-3, 1, 100),
    };
    let res = sim.run();
    match res.divergence {
        Some(Divergence::Input { t, index: 0, ref name }) => {
            assert!((t - 0.011).abs() < 1e-12);
            assert_eq!(name, "u_shoulder");
        }
        ref other => panic!("expected an input divergence, got {other:?}"),
    }
    assert_eq!(res.record.len(), 11, "samples 0 … 10 are kept");
}
