//! Integrators for `ẋ = f(t, x)`, generic over a closure `f(t, x, xdot)`:
//!
//! - [`Rk4`]: classical fixed-step Runge–Kutta 4, stages preallocated; the caller holds the
//!   input over the step (zero-order hold of a digital controller).
//! - [`DormandPrince`]: the embedded Dormand–Prince 5(4) pair with error control (rtol, atol,
//!   min/max step), FSAL, for smooth open-loop runs.
//!
//! Both check the new state for non-finite values after each step and stop with
//! [`IntegrationError::NonFinite`]; the state passed in is then left at the last finite value.
//! [`simulate_open_loop`] keeps the trajectory computed so far when that happens.
//!
//! This file holds RK4 and the open-loop runs; `dopri.rs` the Dormand–Prince pair.

mod dopri;

pub use dopri::{AdaptiveOptions, AdaptiveStats, DormandPrince};

use crate::disturbance::{DisturbanceInputs, Disturbances};
use crate::fjm_model::{FjmModel, PlantWorkspace};

/// Why integration stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IntegrationError {
    /// A component of the state became NaN or infinite.
    #[error("state component {index} became non-finite at t = {t}")]
    NonFinite {
        /// Time at the end of the step that produced it \[s\].
        t: f64,
        /// Index into the state.
        index: usize,
    },
    /// The adaptive step fell below the minimum step.
    #[error("step size {h:e} below the minimum {h_min:e} at t = {t}")]
    StepTooSmall {
        /// Time \[s\].
        t: f64,
        /// Step needed.
        h: f64,
        /// Minimum allowed.
        h_min: f64,
    },
    /// More steps than allowed.
    #[error("more than {max_steps} steps, stopped at t = {t}")]
    TooManySteps {
        /// Time reached \[s\].
        t: f64,
        /// The limit.
        max_steps: usize,
    },
}

pub(super) fn first_non_finite(x: &[f64]) -> Option<usize> {
    x.iter().position(|v| !v.is_finite())
}

/// `out = x + h k`.
#[inline(always)]
pub(super) fn axpy(out: &mut [f64], x: &[f64], h: f64, k: &[f64]) {
    for ((o, &xi), &ki) in out.iter_mut().zip(x).zip(k) {
        *o = xi + h * ki;
    }
}

/// Classical Runge–Kutta 4 with preallocated stages.
///
/// ```text
/// k1 = f(t, x)          k2 = f(t + h/2, x + h/2 k1)
/// k3 = f(t + h/2, x + h/2 k2)   k4 = f(t + h, x + h k3)
/// x ← x + h/6 (k1 + 2 k2 + 2 k3 + k4)
/// ```
#[derive(Clone, Debug)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    /// Stage state, then the candidate new state.
    tmp: Vec<f64>,
}

impl Rk4 {
    /// Stages for a state of dimension `nx`.
    pub fn new(nx: usize) -> Self {
        Self { k1: vec![0.0; nx], k2: vec![0.0; nx], k3: vec![0.0; nx], k4: vec![0.0; nx], tmp: vec![0.0; nx] }
    }

    /// State dimension.
    pub fn nx(&self) -> usize {
        self.k1.len()
    }

    /// One step of size `h` from `(t, x)`; on success `x` holds `x(t + h)`. Does not allocate.
    ///
    /// # Errors
    /// [`IntegrationError::NonFinite`] with `t + h` and the first bad index; `x` is unchanged.
    ///
    /// # Panics
    /// If `x.len() != nx`.
    pub fn step<F>(&mut self, f: &mut F, t: f64, h: f64, x: &mut [f64]) -> Result<(), IntegrationError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let nx = self.nx();
        assert_eq!(x.len(), nx, "RK4: expected nx = {nx}, got {}", x.len());
        let h2 = 0.5 * h;
        f(t, x, &mut self.k1);
        axpy(&mut self.tmp, x, h2, &self.k1);
        f(t + h2, &self.tmp, &mut self.k2);
        axpy(&mut self.tmp, x, h2, &self.k2);
        f(t + h2, &self.tmp, &mut self.k3);
        axpy(&mut self.tmp, x, h, &self.k3);
        f(t + h, &self.tmp, &mut self.k4);
        let h6 = h / 6.0;
        for (i, out) in self.tmp.iter_mut().enumerate() {
            *out = x[i] + h6 * (self.k1[i] + 2.0 * (self.k2[i] + self.k3[i]) + self.k4[i]);
        }
        if let Some(index) = first_non_finite(&self.tmp) {
            return Err(IntegrationError::NonFinite { t: t + h, index });
        }
        x.copy_from_slice(&self.tmp);
        Ok(())
    }
}

/// A sampled trajectory: times, states (row per sample) and the applied inputs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// State dimension.
    pub nx: usize,
    /// Input dimension.
    pub nu: usize,
    /// Sample times \[s\].
    pub t: Vec<f64>,
    /// States, `nx` per sample, row-major.
    pub x: Vec<f64>,
    /// Applied (saturated) inputs, `nu` per sample, row-major.
    pub u: Vec<f64>,
}

impl Trajectory {
    /// An empty trajectory.
    pub fn new(nx: usize, nu: usize) -> Self {
        Self { nx, nu, ..Default::default() }
    }

    /// Appends a sample.
    ///
    /// # Panics
    /// If `x` or `u` has the wrong length.
    pub fn push(&mut self, t: f64, x: &[f64], u: &[f64]) {
        assert_eq!(x.len(), self.nx, "trajectory: expected nx = {}, got {}", self.nx, x.len());
        assert_eq!(u.len(), self.nu, "trajectory: expected nu = {}, got {}", self.nu, u.len());
        self.t.push(t);
        self.x.extend_from_slice(x);
        self.u.extend_from_slice(u);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// State of sample `k`.
    pub fn state(&self, k: usize) -> &[f64] {
        &self.x[k * self.nx..(k + 1) * self.nx]
    }

    /// Input of sample `k`.
    pub fn input(&self, k: usize) -> &[f64] {
        &self.u[k * self.nu..(k + 1) * self.nu]
    }

    /// The last state.
    pub fn last_state(&self) -> Option<&[f64]> {
        (!self.is_empty()).then(|| self.state(self.len() - 1))
    }
}

/// An open-loop run that stopped early: what was computed up to the failure, and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("open-loop simulation stopped after {} samples: {error}", trajectory.len())]
pub struct Diverged {
    /// The samples up to the last finite state.
    pub trajectory: Trajectory,
    /// Why it stopped.
    pub error: IntegrationError,
}

/// Open-loop run of the nominal plant (no disturbance) with fixed-step RK4: see
/// [`simulate_open_loop_with`].
///
/// # Errors
/// [`Diverged`] with the partial trajectory.
pub fn simulate_open_loop<U>(model: &FjmModel, x0: &[f64], u: U, t_end: f64, dt: f64) -> Result<Trajectory, Diverged>
where
    U: FnMut(f64, &mut [f64]),
{
    simulate_open_loop_with(model, None, x0, u, t_end, dt)
}

/// Open-loop run from `x0` at `t = 0` to `t_end` with fixed-step RK4 of step `dt` (the last
/// step shortened to land on `t_end`), input `u(t, out)` evaluated at each RK4 stage time
/// (an open-loop input is a function of time, so no hold is needed), disturbances with
/// `x̂ = x`. Records `t = 0, dt, 2dt, …, t_end` with the applied (saturated) input at those
/// times.
///
/// # Errors
/// [`Diverged`] with the trajectory up to the last finite state.
///
/// # Panics
/// If `x0` is not 4n long or `dt` is not positive.
pub fn simulate_open_loop_with<U>(
    model: &FjmModel,
    disturbances: Option<&Disturbances>,
    x0: &[f64],
    mut u: U,
    t_end: f64,
    dt: f64,
) -> Result<Trajectory, Diverged>
where
    U: FnMut(f64, &mut [f64]),
{
    let (n, nx) = (model.n(), model.nx());
    assert_eq!(x0.len(), nx, "x0: expected nx = {nx}, got {}", x0.len());
    assert!(dt > 0.0 && dt.is_finite(), "dt must be positive, got {dt}");
    let mut ws = PlantWorkspace::new(model);
    let mut rk = Rk4::new(nx);
    let mut x = x0.to_vec();
    let mut ubuf = vec![0.0; n];
    let mut usat = vec![0.0; n];
    let steps = ((t_end / dt) - 1e-9).ceil().max(0.0) as usize;
    let mut traj = Trajectory::new(nx, n);
    traj.t.reserve(steps + 1);
    traj.x.reserve((steps + 1) * nx);
    u(0.0, &mut ubuf);
    model.saturate(&ubuf, &mut usat);
    traj.push(0.0, &x, &usat);
    let mut t = 0.0;
    for k in 0..steps {
        let t_next = if k + 1 == steps { t_end } else { (k + 1) as f64 * dt };
        let h = t_next - t;
        let mut f = |tt: f64, xx: &[f64], xd: &mut [f64]| {
            u(tt, &mut ubuf);
            let dist = DisturbanceInputs { disturbances, x_hat: None };
            model.derivatives(&mut ws, tt, xx, &ubuf, &dist, xd);
        };
        if let Err(error) = rk.step(&mut f, t, h, &mut x) {
            return Err(Diverged { trajectory: traj, error });
        }
        t = t_next;
        u(t, &mut ubuf);
        model.saturate(&ubuf, &mut usat);
        traj.push(t, &x, &usat);
    }
    Ok(traj)
}
