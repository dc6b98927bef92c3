//! The sampled-data closed loop.
//!
//! At each control sample `t_k = k·Ts` (k = 0 … N):
//!
//! ```text
//! x_des, ẋ_des = reference(t_k)
//! u_k, ż_k     = controller(t_k, x(t_k), x_des, ẋ_des, z_k)        (record t_k, x, x_des, sat(u_k), diagnostics, z_k)
//! z_{k+1}      = z_k + Ts ż_k                                       (the digital controller's update)
//! x(t_{k+1})   = m steps of h = Ts/m of ẋ = f(t, x, sat(u_k), H(t, x, x̂))        (zero-order hold)
//! ```
//!
//! by the plant integrator of [`Clock::integrator`] (RK4 or the spring-implicit IMEX step,
//! docs/integrators.md), with `x̂ = x − x_des(τ)` sampled at every stage time τ when a disturbance term depends
//! on it (`error_norm`). Each line is a stage of [`Simulation::run_into`]: `sample_reference`,
//! `control`, `record`, `advance_internal`, `integrate_held`.
//!
//! Every sample goes to a [`SampleSink`] as it is computed: a [`Record`] keeps them all
//! ([`Simulation::run`]); `fjm run` streams them instead (the decimated trajectory to disk,
//! the metrics and the plot envelopes online), so its memory does not grow with the run's
//! length. The loop body does not allocate: every buffer is sized before the first sample.
//!
//! A non-finite state (from the plant integrator), input or internal state stops the run with
//! a [`Divergence`]; the sink has every sample computed before it. A stop flag (set by a
//! signal handler) ends the run after the current sample.
//!
//! Files: this one holds the [`Clock`], the [`Simulation`] and its loop; `run/record.rs` what a
//! run hands out and keeps ([`Sample`], [`SampleSink`], [`Record`], [`Thinned`]);
//! `run/divergence.rs` the [`Divergence`]s; `run/stepper.rs` the one-step form ([`Stepper`]).

use std::sync::atomic::{AtomicBool, Ordering};

use fjm_control::{Controller, Reference, ReferenceSample};
use fjm_plant::{DisturbanceInputs, Disturbances, FjmModel, IntegrationError, PlantWorkspace, Rk4, SpringImex, Term};
use serde::Deserialize;
use serde::Serialize;

use crate::collision::CollisionMonitor;

mod divergence;
mod record;
mod stepper;
pub use divergence::Divergence;
pub use record::{Record, Sample, SampleSink, Thinned, THINNED_SAMPLES};
pub use stepper::Stepper;

/// The sampling of a run: control period, plant step and counts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Clock {
    /// Control period Ts \[s\].
    pub ts: f64,
    /// Plant step h = Ts / substeps \[s\].
    pub h: f64,
    /// Plant steps per control period.
    pub substeps: usize,
    /// Control intervals N; samples are recorded at k = 0 … N, so the run ends at N·Ts.
    pub intervals: usize,
    /// The plant integrator.
    pub integrator: Integrator,
}

/// The fixed-step plant integrator of a run (`[timing] integrator`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Classical RK4 ([`Rk4`]): 4 evaluations per step; explicit, so the step must resolve
    /// the stiffest spring mode.
    #[default]
    Rk4,
    /// The springs, viscous damping and kinematics implicit ([`SpringImex`]) with
    /// ARK4(3)6L\[2\]SA: fourth order, 6 evaluations and one CRBA per step, L-stable in the
    /// spring modes.
    Imex4,
    /// The same split with ARS(4,4,3): third order, 4 evaluations and one CRBA per step.
    Imex3,
}

impl Integrator {
    /// Right-hand-side evaluations per step (the IMEX step also runs one CRBA).
    pub fn evaluations_per_step(self) -> usize {
        match self {
            Integrator::Rk4 => 4,
            Integrator::Imex4 => fjm_plant::ARK436.evaluations(),
            Integrator::Imex3 => fjm_plant::ARS443.evaluations(),
        }
    }

    /// The name shown in run summaries: `RK4`, `IMEX4`, `IMEX3`.
    pub fn label(self) -> &'static str {
        match self {
            Integrator::Rk4 => "RK4",
            Integrator::Imex4 => "IMEX4",
            Integrator::Imex3 => "IMEX3",
        }
    }

    /// Mass-matrix (CRBA) evaluations per step.
    pub fn crba_per_step(self) -> usize {
        match self {
            Integrator::Rk4 => 0,
            Integrator::Imex4 | Integrator::Imex3 => 1,
        }
    }
}

/// The plant integrator's state in a run.
enum PlantStepper {
    Rk4(Rk4),
    Imex(Box<SpringImex>),
}

impl Clock {
    /// Time of control sample k.
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.ts
    }
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Samples handed to the sink.
    pub samples: usize,
    /// `Some` if it stopped on a non-finite value.
    pub divergence: Option<Divergence>,
    /// It stopped early because the stop flag was set.
    pub interrupted: bool,
}

/// A finished run: the record and, if it stopped early, why.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Every sample computed.
    pub record: Record,
    /// `None` if the run reached its end.
    pub divergence: Option<Divergence>,
}

impl RunResult {
    /// `Ok(record)` for a complete run.
    ///
    /// # Errors
    /// The [`Divergence`] (the record is dropped; use the fields to keep it).
    pub fn into_result(self) -> Result<Record, Divergence> {
        match self.divergence {
            None => Ok(self.record),
            Some(d) => Err(d),
        }
    }
}

/// A ready-to-run closed loop: the plant (possibly perturbed), the nominal model the
/// controller was built on, the reference, the controller, the disturbances, the initial state
/// and the clock.
pub struct Simulation {
    /// The plant that is integrated.
    pub plant: FjmModel,
    /// The controller's nominal model (kept for reporting).
    pub nominal: FjmModel,
    /// The reference.
    pub reference: Box<dyn Reference>,
    /// The controller.
    pub controller: Box<dyn Controller>,
    /// Disturbances (`None`: nominal plant).
    pub disturbances: Option<Disturbances>,
    /// Initial state x(0) (4n).
    pub x0: Vec<f64>,
    /// Sampling.
    pub clock: Clock,
}

impl Simulation {
    /// Runs the closed loop from t = 0 to `N·Ts`. The loop body does not allocate.
    ///
    /// # Panics
    /// If the pieces disagree on the number of joints (`x0` not 4n, a controller or
    /// reference for another n), a controller's [`Controller::layout`] points outside its
    /// own signals, or a custom disturbance term is not built ([`Disturbances::unbuilt_kind`];
    /// [`LoadedScenario::build`](crate::LoadedScenario::build) builds them).
    pub fn run(&mut self) -> RunResult {
        self.run_with_collision(None)
    }

    /// [`Simulation::run`] with collision checks at the control samples (`None`: none at
    /// all); a monitor with `stop_at_first_contact` ends the run after the sample that found
    /// the first contact (no divergence: the record simply ends there); a state the check
    /// cannot place ends the run with a [`Divergence`] ([`Divergence::from_check`]), the
    /// samples so far kept. The loop does not allocate (the checks keep parry's penetration
    /// buffers in the monitor's workspace, grown as they are first needed).
    ///
    /// # Panics
    /// As [`Simulation::run`].
    pub fn run_with_collision(&mut self, collision: Option<&mut CollisionMonitor>) -> RunResult {
        let mut record = Record::with_capacity(self.clock.intervals + 1, self.controller.as_ref(), &self.plant);
        let outcome = self.run_into(collision, &mut record, None);
        RunResult { record, divergence: outcome.divergence }
    }

    /// The names and plant constants of this simulation's samples (a [`Record`] without
    /// samples).
    pub fn layout(&self) -> Record {
        Record::layout(self.controller.as_ref(), &self.plant)
    }

    /// Runs the closed loop, handing every sample to `sink` as it is computed. With `stop`,
    /// the run ends after the sample during which the flag was seen set
    /// ([`Outcome::interrupted`]). The loop does not allocate (besides what the sink and
    /// the collision monitor do).
    ///
    /// # Panics
    /// As [`Simulation::run`].
    pub fn run_into(
        &mut self,
        mut collision: Option<&mut CollisionMonitor>,
        sink: &mut dyn SampleSink,
        stop: Option<&AtomicBool>,
    ) -> Outcome {
        let n = self.plant.n();
        let mut lp = self.make_loop();
        let mut samples = 0;
        let mut divergence = lp.init();
        let mut interrupted = false;
        let mut k = 0;
        while divergence.is_none() {
            let t = lp.clock.time(k);
            lp.sample_reference(t);
            if let Err(d) = lp.control(t) {
                divergence = Some(d);
                break;
            }
            lp.record(k, t, sink);
            samples += 1;
            if let Some(c) = collision.as_deref_mut() {
                match c.sample(k, t, &lp.x[..n]) {
                    Ok(false) => {}
                    Ok(true) => break,
                    Err(e) => {
                        divergence = Some(Divergence::from_check(t, e, &lp.state_names));
                        break;
                    }
                }
            }
            if k == lp.clock.intervals {
                break;
            }
            if stop.is_some_and(|f| f.load(Ordering::Relaxed)) {
                interrupted = true;
                break;
            }
            if let Err(d) = lp.advance_internal(k) {
                divergence = Some(d);
                break;
            }
            if let Err(d) = lp.integrate_held(k) {
                divergence = Some(d);
                break;
            }
            k += 1;
        }
        Outcome { samples, divergence, interrupted }
    }

    /// The loop's state and buffers, sized for this simulation, at x(0).
    fn make_loop(&mut self) -> Loop<'_> {
        let plant = &self.plant;
        let (n, nx) = (plant.n(), plant.nx());
        assert_eq!(self.x0.len(), nx, "x0: expected 4n = {nx}, got {}", self.x0.len());
        assert_eq!(self.controller.n(), n, "controller for n = {}, plant has n = {n}", self.controller.n());
        assert_eq!(self.reference.n(), n, "reference for n = {}, plant has n = {n}", self.reference.n());
        let layout = Record::layout(self.controller.as_ref(), plant);
        let dist = self.disturbances.as_ref().filter(|d| !d.is_none());
        if let Some(kind) = dist.and_then(Disturbances::unbuilt_kind) {
            panic!("disturbance term kind `{kind}` is not built (build the scenario with the registry that knows it)");
        }
        let need_x_hat = dist.is_some_and(|d| fjm_plant::Channel::ALL.iter().any(|c| d.channel(*c).iter().any(Term::uses_tracking_error)));
        Loop {
            plant,
            controller: self.controller.as_mut(),
            reference: self.reference.as_mut(),
            dist,
            need_x_hat,
            clock: self.clock,
            ws: PlantWorkspace::new(plant),
            rk: match self.clock.integrator {
                Integrator::Rk4 => PlantStepper::Rk4(Rk4::new(nx)),
                Integrator::Imex4 => PlantStepper::Imex(Box::new(SpringImex::new(plant, fjm_plant::ARK436))),
                Integrator::Imex3 => PlantStepper::Imex(Box::new(SpringImex::new(plant, fjm_plant::ARS443))),
            },
            x: self.x0.clone(),
            z: vec![0.0; layout.internal_names.len()],
            zdot: vec![0.0; layout.internal_names.len()],
            u: vec![0.0; n],
            u_applied: vec![0.0; n],
            x_des: vec![0.0; nx],
            xdot_des: vec![0.0; nx],
            stage_des: vec![0.0; nx],
            stage_dot: vec![0.0; nx],
            x_hat: vec![0.0; nx],
            nan_diag: vec![f64::NAN; layout.diagnostic_names.len()],
            state_names: layout.state_names(),
            layout,
        }
    }

    /// The loop one control sample at a time (what `fjm bench SCENARIO` times): each
    /// [`Stepper::step`] runs the stages of one sample of [`Simulation::run_into`] (without
    /// collision checks) and starts again from x(0) after the last interval.
    ///
    /// # Errors
    /// A non-finite initial controller state.
    ///
    /// # Panics
    /// As [`Simulation::run`].
    pub fn stepper(&mut self) -> Result<Stepper<'_>, Divergence> {
        let x0 = self.x0.clone();
        let mut lp = self.make_loop();
        lp.init().map_or(Ok(()), Err)?;
        Ok(Stepper { lp, x0, k: 0 })
    }
}

/// The state and buffers of one run of the loop, with one method per stage.
struct Loop<'a> {
    plant: &'a FjmModel,
    controller: &'a mut dyn Controller,
    reference: &'a mut dyn Reference,
    dist: Option<&'a Disturbances>,
    need_x_hat: bool,
    clock: Clock,
    ws: PlantWorkspace,
    rk: PlantStepper,
    x: Vec<f64>,
    z: Vec<f64>,
    zdot: Vec<f64>,
    u: Vec<f64>,
    u_applied: Vec<f64>,
    x_des: Vec<f64>,
    xdot_des: Vec<f64>,
    stage_des: Vec<f64>,
    stage_dot: Vec<f64>,
    x_hat: Vec<f64>,
    nan_diag: Vec<f64>,
    state_names: Vec<String>,
    layout: Record,
}

impl Loop<'_> {
    /// z_0 from the controller at t = 0.
    fn init(&mut self) -> Option<Divergence> {
        self.reference.sample(0.0, &mut self.x_des, &mut self.xdot_des);
        self.controller.init_internal(0.0, &self.x, &ReferenceSample { x_des: &self.x_des, xdot_des: &self.xdot_des }, &mut self.z);
        self.non_finite_internal(0.0)
    }

    fn non_finite_internal(&self, t: f64) -> Option<Divergence> {
        let i = self.z.iter().position(|v| !v.is_finite())?;
        Some(Divergence::Internal { t, index: i, name: self.layout.internal_names[i].clone() })
    }

    /// x_des, ẋ_des = reference(t_k).
    fn sample_reference(&mut self, t: f64) {
        self.reference.sample(t, &mut self.x_des, &mut self.xdot_des);
    }

    /// u_k, ż_k = controller(t_k, x, x_des, ẋ_des, z_k); the applied input sat(u_k).
    fn control(&mut self, t: f64) -> Result<(), Divergence> {
        let r = ReferenceSample { x_des: &self.x_des, xdot_des: &self.xdot_des };
        self.controller.compute(t, &self.x, &r, &self.z, &mut self.u, &mut self.zdot);
        if let Some(i) = self.u.iter().position(|v| !v.is_finite()) {
            return Err(Divergence::Input { t, index: i, name: format!("u_{}", self.layout.joint_names[i]) });
        }
        self.plant.saturate(&self.u, &mut self.u_applied);
        Ok(())
    }

    /// Hands sample k to the sink.
    fn record(&mut self, k: usize, t: f64, sink: &mut dyn SampleSink) {
        let diag = self.controller.diagnostics();
        // A controller that has not computed its diagnostics yet: NaN placeholders.
        let diag = if diag.len() == self.nan_diag.len() { diag } else { &self.nan_diag };
        sink.sample(&Sample { k, t, x: &self.x, x_des: &self.x_des, u: &self.u_applied, diag, z: &self.z });
    }

    /// z_{k+1} = z_k + Ts ż_k.
    fn advance_internal(&mut self, k: usize) -> Result<(), Divergence> {
        for (zi, dz) in self.z.iter_mut().zip(&self.zdot) {
            *zi += self.clock.ts * dz;
        }
        self.non_finite_internal(self.clock.time(k + 1)).map_or(Ok(()), Err)
    }

    /// x(t_{k+1}): m plant steps of h with the input held.
    fn integrate_held(&mut self, k: usize) -> Result<(), Divergence> {
        let Loop { plant, reference, dist, need_x_hat, clock, ws, rk, x, u_applied, stage_des, stage_dot, x_hat, state_names, .. } = self;
        let (plant, dist, need_x_hat, clock) = (*plant, *dist, *need_x_hat, *clock);
        let mut f = |tau: f64, xs: &[f64], xd: &mut [f64]| {
            let inputs = if need_x_hat {
                reference.sample(tau, stage_des, stage_dot);
                for ((e, a), b) in x_hat.iter_mut().zip(xs).zip(stage_des.iter()) {
                    *e = a - b;
                }
                DisturbanceInputs { disturbances: dist, x_hat: Some(x_hat) }
            } else {
                DisturbanceInputs { disturbances: dist, x_hat: None }
            };
            plant.derivatives(ws, tau, xs, u_applied, &inputs, xd);
        };
        for j in 0..clock.substeps {
            let t0 = (k * clock.substeps + j) as f64 * clock.h;
            let step = match rk {
                PlantStepper::Rk4(rk) => rk.step(&mut f, t0, clock.h, x),
                PlantStepper::Imex(im) => im.step(plant, &mut f, t0, clock.h, x),
            };
            if let Err(e) = step {
                let (t, index) = match e {
                    IntegrationError::NonFinite { t, index } => (t, index),
                    _ => (t0 + clock.h, 0),
                };
                return Err(Divergence::State { t, index, name: state_names[index].clone() });
            }
        }
        Ok(())
    }
}
