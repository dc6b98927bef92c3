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

use std::sync::atomic::{AtomicBool, Ordering};

use fjm_control::{Controller, EstimateKind, Reference, ReferenceSample, SignalLayout};
use fjm_plant::{DisturbanceInputs, Disturbances, FjmModel, IntegrationError, PlantWorkspace, Rk4, SpringImex, Term};
use serde::Deserialize;
use serde::Serialize;

use crate::collision::CollisionMonitor;

mod stepper;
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

/// What stopped a run early.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Divergence {
    /// The plant state became NaN or infinite inside an RK4 step.
    #[error("diverged: state `{name}` (component {index}) became non-finite at t = {}", round_time(*.t))]
    State {
        /// End of the RK4 step that produced it \[s\].
        t: f64,
        /// Index into `x = [q, θm, q̇, θ̇m]`.
        index: usize,
        /// Its column name (`q_elbow`, …).
        name: String,
    },
    /// The controller returned a non-finite input.
    #[error("diverged: control input `{name}` (component {index}) is non-finite at t = {}", round_time(*.t))]
    Input {
        /// Sample time \[s\].
        t: f64,
        /// Joint index.
        index: usize,
        /// Column name (`u_elbow`).
        name: String,
    },
    /// A controller internal state became non-finite.
    #[error("diverged: controller state `{name}` (component {index}) became non-finite at t = {}", round_time(*.t))]
    Internal {
        /// Time of the update \[s\].
        t: f64,
        /// Index into z.
        index: usize,
        /// Its name.
        name: String,
    },
    /// A collision check could not place the robot (a shape beyond
    /// [`fjm_collision::MAX_REACH`] from the origin: the state ran away while still finite).
    #[error("diverged: {reason} (collision check at t = {})", round_time(*.t))]
    Collision {
        /// Sample time \[s\].
        t: f64,
        /// The check's message.
        reason: String,
    },
}

impl Divergence {
    /// The divergence a collision check at time `t` reveals when it cannot check the state:
    /// a non-finite joint position is [`Divergence::State`] (`state_names` are the columns of
    /// `x`, whose first entries are the joint positions); any other reason (a shape thrown
    /// beyond [`fjm_collision::MAX_REACH`]) is [`Divergence::Collision`] with the check's
    /// message.
    pub fn from_check(t: f64, e: fjm_collision::CheckError, state_names: &[String]) -> Self {
        match e {
            fjm_collision::CheckError::NonFinite { index, .. } if index < state_names.len() => {
                Divergence::State { t, index, name: state_names[index].clone() }
            }
            other => Divergence::Collision { t, reason: other.to_string() },
        }
    }
}

/// A time rounded to 1 ns for messages (`0.1021`, not `0.10210000000000001`).
fn round_time(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

impl Divergence {
    /// When it happened \[s\].
    pub fn time(&self) -> f64 {
        match self {
            Divergence::State { t, .. }
            | Divergence::Input { t, .. }
            | Divergence::Internal { t, .. }
            | Divergence::Collision { t, .. } => *t,
        }
    }
}

/// Everything recorded at the control samples, row-major.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Record {
    /// Controller name.
    pub controller: String,
    /// Joint names (n).
    pub joint_names: Vec<String>,
    /// Diagnostic names (e.g. `s_0`, `K`).
    pub diagnostic_names: Vec<String>,
    /// Internal-state names (e.g. `z_0`, `alpha_hat`).
    pub internal_names: Vec<String>,
    /// What the diagnostics and internal states mean ([`Controller::layout`]).
    pub signals: SignalLayout,
    /// The plant's gear reductions r (n).
    pub reduction: Vec<f64>,
    /// The plant's input limits (n; +∞ without a limit).
    pub input_limits: Vec<f64>,
    /// Unit of each input (`N·m` for torque, `V` for voltage).
    pub input_units: Vec<String>,
    /// Sample times \[s\].
    pub t: Vec<f64>,
    /// States (4n per sample).
    pub x: Vec<f64>,
    /// Desired states (4n per sample).
    pub x_des: Vec<f64>,
    /// Applied (saturated) inputs (n per sample), held until the next sample.
    pub u: Vec<f64>,
    /// Diagnostics (per sample).
    pub diag: Vec<f64>,
    /// Internal states at the sample, before the update (per sample).
    pub z: Vec<f64>,
}

impl Record {
    /// Number of joints.
    pub fn n(&self) -> usize {
        self.joint_names.len()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// State of sample k.
    pub fn x(&self, k: usize) -> &[f64] {
        let nx = 4 * self.n();
        &self.x[k * nx..(k + 1) * nx]
    }

    /// Desired state of sample k.
    pub fn x_des(&self, k: usize) -> &[f64] {
        let nx = 4 * self.n();
        &self.x_des[k * nx..(k + 1) * nx]
    }

    /// Input of sample k.
    pub fn u(&self, k: usize) -> &[f64] {
        let n = self.n();
        &self.u[k * n..(k + 1) * n]
    }

    /// Diagnostics of sample k.
    pub fn diag(&self, k: usize) -> &[f64] {
        let m = self.diagnostic_names.len();
        &self.diag[k * m..(k + 1) * m]
    }

    /// Internal states of sample k.
    pub fn z(&self, k: usize) -> &[f64] {
        let m = self.internal_names.len();
        &self.z[k * m..(k + 1) * m]
    }

    /// The state column names: `q_<joint>`, `thm_<joint>`, `qd_<joint>`, `thmd_<joint>`.
    pub fn state_names(&self) -> Vec<String> {
        ["q", "thm", "qd", "thmd"].iter().flat_map(|p| self.joint_names.iter().map(move |j| format!("{p}_{j}"))).collect()
    }

    /// Indices of the diagnostics that are the sliding variables, in order
    /// ([`SignalLayout::sliding`]).
    pub fn sliding_indices(&self) -> Vec<usize> {
        self.signals.sliding.clone().collect()
    }

    /// The adaptive estimates among the internal states: (index into z, name), in
    /// [`EstimateKind::ALL`] order ([`SignalLayout::estimates`]).
    pub fn estimate_indices(&self) -> Vec<(usize, &'static str)> {
        EstimateKind::ALL.iter().filter_map(|k| self.signals.estimate(*k).map(|j| (j, k.name()))).collect()
    }

    /// Reserves room for `samples` more samples (so that recording them does not allocate).
    pub fn reserve(&mut self, samples: usize) {
        let (n, m, nz) = (self.n(), self.diagnostic_names.len(), self.internal_names.len());
        self.t.reserve(samples);
        self.x.reserve(samples * 4 * n);
        self.x_des.reserve(samples * 4 * n);
        self.u.reserve(samples * n);
        self.diag.reserve(samples * m);
        self.z.reserve(samples * nz);
    }

    /// A record without samples: the names and plant constants of a run of `controller` on
    /// `plant` (what the streaming sinks need to know).
    pub fn layout(controller: &dyn Controller, plant: &FjmModel) -> Self {
        Self::with_capacity(0, controller, plant)
    }

    fn with_capacity(samples: usize, controller: &dyn Controller, plant: &FjmModel) -> Self {
        let n = plant.n();
        let diagnostic_names = controller.diagnostic_names();
        let internal_names = controller.internal_names();
        let signals = controller.layout();
        if let Err(e) = signals.check(diagnostic_names.len(), internal_names.len()) {
            panic!("controller `{}`: its signal layout does not fit its names: {e}", controller.name());
        }
        Self {
            signals,
            controller: controller.name().to_string(),
            joint_names: plant.joint_names().to_vec(),
            reduction: plant.reduction().to_vec(),
            input_limits: plant.input_limits().to_vec(),
            input_units: plant.drives().iter().map(|d| d.input.unit().to_string()).collect(),
            t: Vec::with_capacity(samples),
            x: Vec::with_capacity(samples * 4 * n),
            x_des: Vec::with_capacity(samples * 4 * n),
            u: Vec::with_capacity(samples * n),
            diag: Vec::with_capacity(samples * diagnostic_names.len()),
            z: Vec::with_capacity(samples * internal_names.len()),
            diagnostic_names,
            internal_names,
        }
    }
}

/// One control sample, as a [`SampleSink`] receives it.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// Sample index k.
    pub k: usize,
    /// Time t_k \[s\].
    pub t: f64,
    /// State x(t_k) (4n).
    pub x: &'a [f64],
    /// Desired state (4n).
    pub x_des: &'a [f64],
    /// Applied (saturated) input (n).
    pub u: &'a [f64],
    /// Controller diagnostics (NaN before the controller has computed them).
    pub diag: &'a [f64],
    /// Controller internal states before the update.
    pub z: &'a [f64],
}

/// Where the samples of a run go, one at a time, as they are computed.
pub trait SampleSink {
    /// Takes one sample. Called from the loop: should not allocate.
    fn sample(&mut self, s: &Sample<'_>);
}

impl SampleSink for Record {
    fn sample(&mut self, s: &Sample<'_>) {
        self.t.push(s.t);
        self.x.extend_from_slice(s.x);
        self.x_des.extend_from_slice(s.x_des);
        self.u.extend_from_slice(s.u);
        self.diag.extend_from_slice(s.diag);
        self.z.extend_from_slice(s.z);
    }
}

impl<A: SampleSink + ?Sized, B: SampleSink + ?Sized> SampleSink for (&mut A, &mut B) {
    fn sample(&mut self, s: &Sample<'_>) {
        self.0.sample(s);
        self.1.sample(s);
    }
}

/// An optional sink: `None` takes nothing.
impl<S: SampleSink> SampleSink for Option<S> {
    fn sample(&mut self, s: &Sample<'_>) {
        if let Some(sink) = self {
            sink.sample(s);
        }
    }
}

/// The most samples a [`Thinned`] record keeps.
pub const THINNED_SAMPLES: usize = 1 << 14;

/// A [`Record`] of every 2^j-th sample, j growing so that it never holds more than
/// [`THINNED_SAMPLES`] (when full, every other sample is dropped and the stride doubles):
/// bounded memory for what needs samples rather than envelopes (the 3-D replay of
/// `report.html`; its plots come from the [`PlotTrace`](crate::plot::PlotTrace)).
#[derive(Clone, Debug)]
pub struct Thinned {
    /// The samples kept.
    pub record: Record,
    stride: usize,
}

/// Keeps the even rows (of `w` values each) of `v`.
fn keep_even_rows(v: &mut Vec<f64>, w: usize) {
    let rows = v.len().checked_div(w).unwrap_or(0);
    for r in (0..rows).step_by(2) {
        let (dst, src) = ((r / 2) * w, r * w);
        v.copy_within(src..src + w, dst);
    }
    v.truncate(rows.div_ceil(2) * w);
}

impl Thinned {
    /// An empty thinned record with the names of `layout`.
    pub fn new(layout: Record) -> Self {
        let mut record = layout;
        let (n, m, nz) = (record.n(), record.diagnostic_names.len(), record.internal_names.len());
        let cap = THINNED_SAMPLES;
        record.t = Vec::with_capacity(cap);
        record.x = Vec::with_capacity(cap * 4 * n);
        record.x_des = Vec::with_capacity(cap * 4 * n);
        record.u = Vec::with_capacity(cap * n);
        record.diag = Vec::with_capacity(cap * m);
        record.z = Vec::with_capacity(cap * nz);
        Self { record, stride: 1 }
    }
}

impl SampleSink for Thinned {
    fn sample(&mut self, s: &Sample<'_>) {
        if !s.k.is_multiple_of(self.stride) {
            return;
        }
        if self.record.len() == THINNED_SAMPLES {
            let (n, m, nz) = (self.record.n(), self.record.diagnostic_names.len(), self.record.internal_names.len());
            let r = &mut self.record;
            keep_even_rows(&mut r.t, 1);
            keep_even_rows(&mut r.x, 4 * n);
            keep_even_rows(&mut r.x_des, 4 * n);
            keep_even_rows(&mut r.u, n);
            keep_even_rows(&mut r.diag, m);
            keep_even_rows(&mut r.z, nz);
            self.stride *= 2;
            if !s.k.is_multiple_of(self.stride) {
                return;
            }
        }
        self.record.sample(s);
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
