//! The sampled-data closed loop.
//!
//! At each control sample `t_k = k·Ts` (k = 0 … N):
//!
//! ```text
//! x_des, ẋ_des = reference(t_k)
//! u_k, ż_k     = controller(t_k, x(t_k), x_des, ẋ_des, z_k)        (record t_k, x, x_des, sat(u_k), diagnostics, z_k)
//! z_{k+1}      = z_k + Ts ż_k                                       (the digital controller's update)
//! x(t_{k+1})   = m RK4 steps of h = Ts/m of ẋ = f(t, x, sat(u_k), H(t, x, x̂))   (zero-order hold)
//! ```
//!
//! with `x̂ = x − x_des(τ)` sampled at every RK4 stage time τ when a disturbance term depends
//! on it (`error_norm`). The loop body does not allocate: every buffer, including the record,
//! is sized before the first sample.
//!
//! A non-finite state (from the plant integrator), input or internal state stops the run with
//! a [`Divergence`]; the [`Record`] keeps every sample computed before it.

use fjm_control::{Controller, Reference, ReferenceSample};
use fjm_plant::{DisturbanceInputs, Disturbances, FjmModel, IntegrationError, PlantWorkspace, Rk4, Term};
use serde::Serialize;

use crate::collision::CollisionMonitor;

/// The sampling of a run: control period, plant step and counts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Clock {
    /// Control period Ts \[s\].
    pub ts: f64,
    /// Plant (RK4) step h = Ts / substeps \[s\].
    pub h: f64,
    /// RK4 steps per control period.
    pub substeps: usize,
    /// Control intervals N; samples are recorded at k = 0 … N, so the run ends at N·Ts.
    pub intervals: usize,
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
}

/// A time rounded to 1 ns for messages (`0.1021`, not `0.10210000000000001`).
fn round_time(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

impl Divergence {
    /// When it happened \[s\].
    pub fn time(&self) -> f64 {
        match self {
            Divergence::State { t, .. } | Divergence::Input { t, .. } | Divergence::Internal { t, .. } => *t,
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

    /// Indices of the diagnostics named `s_<i>` (the sliding variables), in order.
    pub fn sliding_indices(&self) -> Vec<usize> {
        self.diagnostic_names
            .iter()
            .enumerate()
            .filter(|(_, n)| n.strip_prefix("s_").is_some_and(|r| r.parse::<usize>().is_ok()))
            .map(|(i, _)| i)
            .collect()
    }

    fn with_capacity(samples: usize, controller: &dyn Controller, plant: &FjmModel) -> Self {
        let n = plant.n();
        let diagnostic_names = controller.diagnostic_names();
        let internal_names = controller.internal_names();
        Self {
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
    /// reference for another n).
    pub fn run(&mut self) -> RunResult {
        self.run_with_collision(None)
    }

    /// [`Simulation::run`] with collision checks at the control samples (`None`: none at
    /// all); a monitor with `stop_at_first_contact` ends the run after the sample that found
    /// the first contact (no divergence: the record simply ends there). The loop does not
    /// allocate except for the penetration depth of pairs in contact (parry's EPA).
    ///
    /// # Panics
    /// As [`Simulation::run`].
    pub fn run_with_collision(&mut self, mut collision: Option<&mut CollisionMonitor>) -> RunResult {
        let plant = &self.plant;
        let (n, nx) = (plant.n(), plant.nx());
        assert_eq!(self.x0.len(), nx, "x0: expected 4n = {nx}, got {}", self.x0.len());
        assert_eq!(self.controller.n(), n, "controller for n = {}, plant has n = {n}", self.controller.n());
        assert_eq!(self.reference.n(), n, "reference for n = {}, plant has n = {n}", self.reference.n());
        let clock = self.clock;
        let controller = self.controller.as_mut();
        let reference = self.reference.as_mut();
        let nz = controller.n_internal();
        let mut record = Record::with_capacity(clock.intervals + 1, controller, plant);
        let n_diag = record.diagnostic_names.len();
        let state_names = record.state_names();

        let mut ws = PlantWorkspace::new(plant);
        let mut rk = Rk4::new(nx);
        let mut x = self.x0.clone();
        let mut z = vec![0.0; nz];
        let mut zdot = vec![0.0; nz];
        let mut u = vec![0.0; n];
        let mut u_applied = vec![0.0; n];
        let mut x_des = vec![0.0; nx];
        let mut xdot_des = vec![0.0; nx];
        let mut stage_des = vec![0.0; nx];
        let mut stage_dot = vec![0.0; nx];
        let mut x_hat = vec![0.0; nx];
        let dist = self.disturbances.as_ref().filter(|d| !d.is_none());
        let need_x_hat = dist.is_some_and(|d| fjm_plant::Channel::ALL.iter().any(|c| d.channel(*c).iter().any(Term::uses_tracking_error)));

        reference.sample(0.0, &mut x_des, &mut xdot_des);
        controller.init_internal(0.0, &x, &ReferenceSample { x_des: &x_des, xdot_des: &xdot_des }, &mut z);
        let mut divergence = None;
        if let Some(i) = z.iter().position(|v| !v.is_finite()) {
            divergence = Some(Divergence::Internal { t: 0.0, index: i, name: record.internal_names[i].clone() });
        }
        let mut k = 0;
        while divergence.is_none() {
            let t = clock.time(k);
            reference.sample(t, &mut x_des, &mut xdot_des);
            controller.compute(t, &x, &ReferenceSample { x_des: &x_des, xdot_des: &xdot_des }, &z, &mut u, &mut zdot);
            if let Some(i) = u.iter().position(|v| !v.is_finite()) {
                divergence = Some(Divergence::Input { t, index: i, name: format!("u_{}", record.joint_names[i]) });
                break;
            }
            plant.saturate(&u, &mut u_applied);
            record.t.push(t);
            record.x.extend_from_slice(&x);
            record.x_des.extend_from_slice(&x_des);
            record.u.extend_from_slice(&u_applied);
            let diag = controller.diagnostics();
            if diag.len() == n_diag {
                record.diag.extend_from_slice(diag);
            } else {
                // A controller that has not computed its diagnostics yet: NaN placeholders.
                record.diag.extend(std::iter::repeat_n(f64::NAN, n_diag));
            }
            record.z.extend_from_slice(&z);
            if let Some(c) = collision.as_deref_mut() {
                if c.sample(k, t, &x[..n]) {
                    break;
                }
            }
            if k == clock.intervals {
                break;
            }
            // z_{k+1} = z_k + Ts ż_k
            for (zi, dz) in z.iter_mut().zip(&zdot) {
                *zi += clock.ts * dz;
            }
            if let Some(i) = z.iter().position(|v| !v.is_finite()) {
                divergence = Some(Divergence::Internal { t: clock.time(k + 1), index: i, name: record.internal_names[i].clone() });
                break;
            }
            // x(t_{k+1}): m RK4 steps with the input held.
            let mut f = |tau: f64, xs: &[f64], xd: &mut [f64]| {
                let inputs = if need_x_hat {
                    reference.sample(tau, &mut stage_des, &mut stage_dot);
                    for ((e, a), b) in x_hat.iter_mut().zip(xs).zip(&stage_des) {
                        *e = a - b;
                    }
                    DisturbanceInputs { disturbances: dist, x_hat: Some(&x_hat) }
                } else {
                    DisturbanceInputs { disturbances: dist, x_hat: None }
                };
                plant.derivatives(&mut ws, tau, xs, &u_applied, &inputs, xd);
            };
            for j in 0..clock.substeps {
                let t0 = (k * clock.substeps + j) as f64 * clock.h;
                if let Err(e) = rk.step(&mut f, t0, clock.h, &mut x) {
                    let (t, index) = match e {
                        IntegrationError::NonFinite { t, index } => (t, index),
                        _ => (t0 + clock.h, 0),
                    };
                    divergence = Some(Divergence::State { t, index, name: state_names[index].clone() });
                    break;
                }
            }
            k += 1;
        }
        RunResult { record, divergence }
    }
}
