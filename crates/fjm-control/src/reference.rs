//! Reference generation (docs/deviations.md §2).
//!
//! A link trajectory `q_d(t)` with derivatives to 4th order ([`LinkTrajectory`]) and the
//! **dynamically consistent** motor reference
//!
//! ```text
//! τ_d  = D(q_d) q̈_d + C(q_d, q̇_d) q̇_d + g(q_d) + B_l q̇_d      (RNEA + link damping)
//! θm_d = r⁻¹ (q_d + Ks⁻¹ τ_d)
//! ```
//!
//! with `θ̇m_d`, `θ̈m_d` from exact `τ̇_d`, `τ̈_d`: the second-order Taylor-mode RNEA on `f64`
//! ([`fjm_dynamics::rnea_time_derivatives`], equal to the RNEA on second-order dual numbers to
//! rounding) fed with the trajectory's derivatives `q_d … q_d⁗` ([`ConsistentReference`]). Or
//! the 4n components of `x_des` given explicitly, as the paper does ([`ExplicitReference`]).

use fjm_dynamics::{rnea_time_derivatives, Model, TaylorWorkspace};
use fjm_plant::StateMut;
use serde::{Deserialize, Serialize};

/// Produces `x_des(t)` and `ẋ_des(t)` (4n each, order `[q, θm, q̇, θ̇m]`).
pub trait Reference: Send {
    /// Number of joints.
    fn n(&self) -> usize;
    /// Writes `x_des(t)` and `ẋ_des(t)`. Does not allocate.
    fn sample(&mut self, t: f64, x_des: &mut [f64], xdot_des: &mut [f64]);
}

/// A scalar signal with analytic derivatives to 4th order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Signal {
    /// `value`.
    Constant {
        /// The value.
        value: f64,
    },
    /// `offset + amplitude · sin(omega t + phase)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency (rad/s).
        omega: f64,
        /// Phase (rad).
        #[serde(default)]
        phase: f64,
        /// Offset.
        #[serde(default)]
        offset: f64,
    },
    /// `offset + amplitude · cos(omega t + phase)`.
    Cosine {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency (rad/s).
        omega: f64,
        /// Phase (rad).
        #[serde(default)]
        phase: f64,
        /// Offset.
        #[serde(default)]
        offset: f64,
    },
}

impl Signal {
    /// Value and derivatives `[s, ṡ, s̈, s⃛, s⁗]` at `t`.
    pub fn eval(&self, t: f64) -> [f64; 5] {
        match *self {
            Signal::Constant { value } => [value, 0.0, 0.0, 0.0, 0.0],
            Signal::Sine { amplitude: a, omega: w, phase, offset } => {
                let (s, c) = (w * t + phase).sin_cos();
                [offset + a * s, a * w * c, -a * w * w * s, -a * w.powi(3) * c, a * w.powi(4) * s]
            }
            Signal::Cosine { amplitude: a, omega: w, phase, offset } => {
                let (s, c) = (w * t + phase).sin_cos();
                [offset + a * c, -a * w * s, -a * w * w * c, a * w.powi(3) * s, a * w.powi(4) * c]
            }
        }
    }
}

/// A waypoint of a minimum-jerk trajectory: time and joint positions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Time (s).
    pub t: f64,
    /// Joint positions (n).
    pub q: Vec<f64>,
}

/// A link-side joint trajectory with derivatives to 4th order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LinkTrajectory {
    /// One [`Signal`] per joint.
    Signals {
        /// The per-joint signals.
        joints: Vec<Signal>,
    },
    /// Minimum-jerk (quintic, rest-to-rest) segments through waypoints; constant before the
    /// first and after the last.
    MinimumJerk {
        /// Waypoints in increasing time.
        waypoints: Vec<Waypoint>,
    },
}

/// Quintic minimum-jerk blend `p(τ) = 10τ³ − 15τ⁴ + 6τ⁵` and its derivatives in τ.
fn min_jerk(tau: f64) -> [f64; 5] {
    let t2 = tau * tau;
    let t3 = t2 * tau;
    [
        10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2,
        30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2,
        60.0 * tau - 180.0 * t2 + 120.0 * t3,
        60.0 - 360.0 * tau + 360.0 * t2,
        -360.0 + 720.0 * tau,
    ]
}

impl LinkTrajectory {
    /// Number of joints.
    pub fn n(&self) -> usize {
        match self {
            LinkTrajectory::Signals { joints } => joints.len(),
            LinkTrajectory::MinimumJerk { waypoints } => waypoints.first().map_or(0, |w| w.q.len()),
        }
    }

    /// Checks the trajectory is well formed (non-empty, consistent lengths, increasing times).
    pub fn validate(&self) -> Result<(), String> {
        match self {
            LinkTrajectory::Signals { joints } => {
                if joints.is_empty() {
                    return Err("a trajectory needs at least one joint signal".into());
                }
                for (i, sig) in joints.iter().enumerate() {
                    let fields: &[(&str, f64)] = match *sig {
                        Signal::Constant { value } => &[("value", value)],
                        Signal::Sine { amplitude, omega, phase, offset } | Signal::Cosine { amplitude, omega, phase, offset } => {
                            &[("amplitude", amplitude), ("omega", omega), ("phase", phase), ("offset", offset)]
                        }
                    };
                    if let Some((name, v)) = fields.iter().find(|(_, v)| !v.is_finite()) {
                        return Err(format!("joints[{i}].{name} must be a finite number, got {v}"));
                    }
                }
            }
            LinkTrajectory::MinimumJerk { waypoints } => {
                if waypoints.is_empty() {
                    return Err("a minimum-jerk trajectory needs at least one waypoint".into());
                }
                let n = waypoints[0].q.len();
                for (k, w) in waypoints.iter().enumerate() {
                    if !w.t.is_finite() || w.q.iter().any(|v| !v.is_finite()) {
                        return Err(format!("waypoint {k}: time and positions must be finite numbers"));
                    }
                    if w.q.len() != n {
                        return Err(format!("waypoint {k} has {} positions, waypoint 0 has {n}", w.q.len()));
                    }
                    if k > 0 && w.t <= waypoints[k - 1].t {
                        return Err(format!("waypoint times must increase: waypoint {k} at t = {} after t = {}", w.t, waypoints[k - 1].t));
                    }
                }
            }
        }
        Ok(())
    }

    /// Derivatives `[q, q̇, q̈, q⃛, q⁗]` of joint `i` at `t`.
    pub fn eval_joint(&self, i: usize, t: f64) -> [f64; 5] {
        match self {
            LinkTrajectory::Signals { joints } => joints[i].eval(t),
            LinkTrajectory::MinimumJerk { waypoints } => {
                let first = &waypoints[0];
                let last = &waypoints[waypoints.len() - 1];
                if t <= first.t {
                    return [first.q[i], 0.0, 0.0, 0.0, 0.0];
                }
                if t >= last.t {
                    return [last.q[i], 0.0, 0.0, 0.0, 0.0];
                }
                let k = waypoints.windows(2).position(|w| t < w[1].t).unwrap_or(waypoints.len() - 2);
                let (a, b) = (&waypoints[k], &waypoints[k + 1]);
                let dt = b.t - a.t;
                let p = min_jerk((t - a.t) / dt);
                let dq = b.q[i] - a.q[i];
                [a.q[i] + dq * p[0], dq * p[1] / dt, dq * p[2] / dt.powi(2), dq * p[3] / dt.powi(3), dq * p[4] / dt.powi(4)]
            }
        }
    }
}

/// The dynamically consistent reference of a link trajectory on a nominal model.
pub struct ConsistentReference {
    traj: LinkTrajectory,
    model: Model<f64>,
    ws: TaylorWorkspace,
    reduction: Vec<f64>,
    stiffness: Vec<f64>,
    link_damping: Vec<f64>,
    /// `[q, q̇, q̈, q⃛, q⁗]` of each joint at the last sample.
    jets: Vec<[f64; 5]>,
    /// `[τ_d, τ̇_d, τ̈_d]` of each joint at the last sample (link damping included).
    tau: Vec<[f64; 3]>,
}

impl ConsistentReference {
    /// From the nominal rigid model and per-joint reduction r, stiffness Ks and link damping.
    ///
    /// # Panics
    /// If the lengths disagree with the model's nv.
    pub fn new(traj: LinkTrajectory, rigid: &Model<f64>, reduction: &[f64], stiffness: &[f64], link_damping: &[f64]) -> Self {
        let n = rigid.nv();
        assert_eq!(traj.n(), n, "trajectory has {} joints, model nv = {n}", traj.n());
        assert!(reduction.len() == n && stiffness.len() == n && link_damping.len() == n, "expected nv = {n} drive values");
        Self {
            traj,
            model: rigid.clone(),
            ws: TaylorWorkspace::new(rigid),
            reduction: reduction.to_vec(),
            stiffness: stiffness.to_vec(),
            link_damping: link_damping.to_vec(),
            jets: vec![[0.0; 5]; n],
            tau: vec![[0.0; 3]; n],
        }
    }

    /// The link trajectory.
    pub fn trajectory(&self) -> &LinkTrajectory {
        &self.traj
    }

    /// The desired link torque `τ_d` and its first two time derivatives at `t` (last sample).
    pub fn torque(&self, i: usize) -> [f64; 3] {
        self.tau[i]
    }
}

impl Reference for ConsistentReference {
    fn n(&self) -> usize {
        self.model.nv()
    }

    fn sample(&mut self, t: f64, x_des: &mut [f64], xdot_des: &mut [f64]) {
        let n = self.model.nv();
        assert!(x_des.len() == 4 * n && xdot_des.len() == 4 * n, "expected 4n = {} entries", 4 * n);
        for (i, jet) in self.jets.iter_mut().enumerate() {
            *jet = self.traj.eval_joint(i, t);
        }
        rnea_time_derivatives(&self.model, &mut self.ws, &self.jets, &mut self.tau);
        let (xs, xds) = (StateMut::split(x_des, n), StateMut::split(xdot_des, n));
        for i in 0..n {
            let (d, tau) = (&self.jets[i], &mut self.tau[i]);
            // τ_d += B_l q̇_d (link damping is part of the link equation), and its derivatives
            let b = self.link_damping[i];
            for k in 0..3 {
                tau[k] += b * d[k + 1];
            }
            let (r, ks) = (self.reduction[i], self.stiffness[i]);
            // θm_d = r⁻¹ (q_d + Ks⁻¹ τ_d), and its derivatives from τ̇_d, τ̈_d
            xs.q[i] = d[0];
            xs.theta[i] = (d[0] + tau[0] / ks) / r;
            xs.qd[i] = d[1];
            xs.thetad[i] = (d[1] + tau[1] / ks) / r;
            xds.q[i] = d[1];
            xds.theta[i] = xs.thetad[i];
            xds.qd[i] = d[2];
            xds.thetad[i] = (d[2] + tau[2] / ks) / r;
        }
    }
}

/// The 4n components of `x_des` given one by one (the paper's style); `ẋ_des` is the
/// analytic derivative of each component.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitReference {
    components: Vec<Signal>,
}

impl ExplicitReference {
    /// From 4n signals in the order `[q, θm, q̇, θ̇m]`.
    pub fn new(components: Vec<Signal>) -> Result<Self, String> {
        if components.is_empty() || !components.len().is_multiple_of(4) {
            return Err(format!("an explicit reference needs 4n components, got {}", components.len()));
        }
        Ok(Self { components })
    }
}

impl Reference for ExplicitReference {
    fn n(&self) -> usize {
        self.components.len() / 4
    }

    fn sample(&mut self, t: f64, x_des: &mut [f64], xdot_des: &mut [f64]) {
        for (k, c) in self.components.iter().enumerate() {
            let d = c.eval(t);
            x_des[k] = d[0];
            xdot_des[k] = d[1];
        }
    }
}
