//! The user code the examples share: a controller of one's own (`MySmc`: PD on the motor
//! position with the model-based feedforward, plus a saturated term of gain `my_gain` on
//! the motor-side sliding variable `s = ė + ω e`), its
//! configuration type, and a reference trajectory of one's own (`SmoothStep`).
//!
//! With `my_gain = 0`, `MySmc` is fjm's built-in PD (`kind = "pd"`) written from scratch with
//! the same gains: the examples check that both give the same run to 1e-12.

#![allow(dead_code)] // each example uses part of it

use fjm_control::{ControlError, Controller, ControllerConfig, DesignContext, Reference, ReferenceSample};
use fjm_dynamics::{crba, Workspace};
use fjm_plant::FjmModel;
use fjm_sim::ReferenceConfig;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// `[controller] kind = "my_smc"`: every key optional (serde `default`), no unknown key.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MySmcConfig {
    /// Loop bandwidth as a multiple of each joint's frequency √(Ks/D_ii) (as the built-in PD).
    pub bandwidth_factor: f64,
    /// Damping ratio ζ.
    pub damping_ratio: f64,
    /// Gain of the switching term `my_gain · K_d · φ · sat(s/φ)` (0: the PD alone).
    pub my_gain: f64,
    /// Boundary layer φ of the switching term \[rad\].
    pub boundary: f64,
}

impl Default for MySmcConfig {
    fn default() -> Self {
        Self { bandwidth_factor: 0.5, damping_ratio: 1.0, my_gain: 0.5, boundary: 0.05 }
    }
}

impl ControllerConfig for MySmcConfig {
    fn validate(&self) -> Result<(), ControlError> {
        for (name, v) in [("bandwidth_factor", self.bandwidth_factor), ("damping_ratio", self.damping_ratio), ("boundary", self.boundary)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ControlError::InvalidParameter { name: name.into(), reason: format!("must be > 0, got {v}") });
            }
        }
        if !(self.my_gain.is_finite() && self.my_gain >= 0.0) {
            return Err(ControlError::InvalidParameter { name: "my_gain".into(), reason: format!("must be ≥ 0, got {}", self.my_gain) });
        }
        Ok(())
    }

    fn build(&self, ctx: &DesignContext<'_>) -> Result<Box<dyn Controller>, ControlError> {
        Ok(Box::new(MySmc::new(self, ctx.nominal, ctx.q_design)))
    }
}

/// The controller: gains from the nominal model at the design configuration.
pub struct MySmc {
    cfg: MySmcConfig,
    nominal: FjmModel,
    kp: Vec<f64>,
    kd: Vec<f64>,
    w: Vec<f64>,
    jt: Vec<f64>,
    s: Vec<f64>,
}

impl MySmc {
    /// The gains of a motor-side loop of bandwidth `bandwidth_factor · √(Ks/D_ii)` on the
    /// total motor-side inertia `J + r² D_ii` (D the link inertia matrix at `q_design`).
    pub fn new(cfg: &MySmcConfig, nominal: &FjmModel, q_design: &[f64]) -> Self {
        let n = nominal.n();
        let mut d = DMatrix::zeros(n, n);
        crba(nominal.rigid(), &mut Workspace::new(nominal.rigid()), q_design, &mut d);
        let (mut kp, mut kd, mut w, mut jt) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let r = nominal.reduction()[i];
            w[i] = cfg.bandwidth_factor * (nominal.stiffness()[i] / d[(i, i)]).sqrt();
            jt[i] = nominal.rotor_inertia()[i] + r * r * d[(i, i)];
            kp[i] = jt[i] * w[i] * w[i];
            kd[i] = 2.0 * cfg.damping_ratio * jt[i] * w[i];
        }
        Self { cfg: cfg.clone(), nominal: nominal.clone(), kp, kd, w, jt, s: vec![0.0; n] }
    }
}

impl Controller for MySmc {
    fn name(&self) -> &str {
        "my_smc"
    }
    fn n(&self) -> usize {
        self.nominal.n()
    }
    fn compute(&mut self, _t: f64, x: &[f64], reference: &ReferenceSample<'_>, _z: &[f64], u: &mut [f64], _zdot: &mut [f64]) {
        let n = self.nominal.n();
        let (xd, xdd) = (reference.x_des, reference.xdot_des);
        let m = &self.nominal;
        for i in 0..n {
            let (r, ks, j, b) = (m.reduction()[i], m.stiffness()[i], m.rotor_inertia()[i], m.motor_damping()[i]);
            // PD on the motor angle …
            let mut tau = self.kp[i] * (xd[n + i] - x[n + i]) + self.kd[i] * (xd[3 * n + i] - x[3 * n + i]);
            // … with the feedforward of the reference: J θ̈m_d + B θ̇m_d + r Ks (r θm_d − q_d).
            tau += j * xdd[3 * n + i] + b * xd[3 * n + i] + r * ks * (r * xd[n + i] - xd[i]);
            // The saturated term on s = ė + ω e (motor side), of slope my_gain · K_d inside
            // the boundary layer.
            self.s[i] = (xd[3 * n + i] - x[3 * n + i]) + self.w[i] * (xd[n + i] - x[n + i]);
            if self.cfg.my_gain > 0.0 {
                let phi = self.cfg.boundary;
                tau += self.cfg.my_gain * self.kd[i] * phi * (self.s[i] / phi).clamp(-1.0, 1.0);
            }
            let limit = m.input_limits()[i];
            u[i] = (tau / m.input_gain_per_joint()[i]).clamp(-limit, limit);
        }
    }
    fn diagnostic_names(&self) -> Vec<String> {
        (0..self.nominal.n()).map(|i| format!("s_{i}")).collect()
    }
    fn diagnostics(&self) -> &[f64] {
        &self.s
    }
    // What the diagnostics mean: fjm's metrics (reaching time of s), plots and report read
    // this, not the names.
    fn layout(&self) -> fjm_control::SignalLayout {
        fjm_control::SignalLayout { sliding: 0..self.nominal.n(), ..Default::default() }
    }
}

/// `[reference] kind = "smooth_step"`: each joint moves from `start` by `step` along a
/// quintic smooth step of duration `rise` (zero velocity and acceleration at both ends); the
/// motor follows `θm_d = q_d / r` (a static reference: no spring deflection).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmoothStepConfig {
    /// Start configuration \[rad\] (n).
    pub start: Vec<f64>,
    /// Step \[rad\] (n).
    pub step: Vec<f64>,
    /// Rise time \[s\].
    pub rise: f64,
}

impl ReferenceConfig for SmoothStepConfig {
    fn validate(&self) -> Result<(), ControlError> {
        if !(self.rise.is_finite() && self.rise > 0.0) {
            return Err(ControlError::InvalidParameter { name: "rise".into(), reason: format!("must be > 0, got {}", self.rise) });
        }
        if self.start.len() != self.step.len() {
            return Err(ControlError::Dimension { what: "step".into(), expected: self.start.len(), got: self.step.len() });
        }
        Ok(())
    }
    fn build(&self, nominal: &FjmModel) -> Result<Box<dyn Reference>, ControlError> {
        if self.start.len() != nominal.n() {
            return Err(ControlError::Dimension { what: "start".into(), expected: nominal.n(), got: self.start.len() });
        }
        Ok(Box::new(SmoothStep { cfg: self.clone(), reduction: nominal.reduction().to_vec() }))
    }
}

/// The reference itself.
pub struct SmoothStep {
    cfg: SmoothStepConfig,
    reduction: Vec<f64>,
}

impl Reference for SmoothStep {
    fn n(&self) -> usize {
        self.reduction.len()
    }
    fn sample(&mut self, t: f64, x_des: &mut [f64], xdot_des: &mut [f64]) {
        let n = self.n();
        let tau = (t / self.cfg.rise).clamp(0.0, 1.0);
        let inside = if t < self.cfg.rise { 1.0 } else { 0.0 };
        // s = 10τ³ − 15τ⁴ + 6τ⁵ and its first two time derivatives.
        let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        let ds = inside * 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / self.cfg.rise;
        let dds = inside * 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (self.cfg.rise * self.cfg.rise);
        for i in 0..n {
            let (a, r) = (self.cfg.step[i], self.reduction[i]);
            let (q, qd, qdd) = (self.cfg.start[i] + a * s, a * ds, a * dds);
            x_des[i] = q;
            x_des[n + i] = q / r;
            x_des[2 * n + i] = qd;
            x_des[3 * n + i] = qd / r;
            xdot_des[i] = qd;
            xdot_des[n + i] = qd / r;
            xdot_des[2 * n + i] = qdd;
            xdot_des[3 * n + i] = qdd / r;
        }
    }
}
