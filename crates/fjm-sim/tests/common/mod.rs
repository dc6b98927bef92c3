//! Robots and small test controllers shared by the integration tests.
#![allow(dead_code, unused_imports)]

use fjm_control::{Controller, ReferenceSample};
use fjm_plant::state::StateRef;

pub use fjm_testkit::cli::scratch;
pub use fjm_testkit::fixtures::repo;
/// The planar2 benchmark arm with its benchmark drives (fjm-testkit; checked there against
/// robots/planar2's URDF and drive file).
pub use fjm_testkit::models::planar2;

/// PD on the motor position around the reference: `u = kp (θm_d − θm) + kd (θ̇m_d − θ̇m)`,
/// no internal states, diagnostics `e_0 …` (the motor errors).
pub struct MotorPd {
    pub n: usize,
    pub kp: f64,
    pub kd: f64,
    pub diag: Vec<f64>,
}

impl MotorPd {
    pub fn new(n: usize, kp: f64, kd: f64) -> Self {
        Self { n, kp, kd, diag: vec![0.0; n] }
    }
}

impl Controller for MotorPd {
    fn name(&self) -> &str {
        "motor_pd"
    }
    fn n(&self) -> usize {
        self.n
    }
    fn compute(&mut self, _t: f64, x: &[f64], r: &ReferenceSample<'_>, _z: &[f64], u: &mut [f64], _zdot: &mut [f64]) {
        let (x, x_des) = (StateRef::split(x, self.n), StateRef::split(r.x_des, self.n));
        for (i, (ui, di)) in u.iter_mut().zip(self.diag.iter_mut()).enumerate() {
            let e = x_des.theta[i] - x.theta[i];
            *ui = self.kp * e + self.kd * (x_des.thetad[i] - x.thetad[i]);
            *di = e;
        }
    }
    fn diagnostic_names(&self) -> Vec<String> {
        (0..self.n).map(|i| format!("e_{i}")).collect()
    }
    fn diagnostics(&self) -> &[f64] {
        &self.diag
    }
}

/// `u_i = slope · t` at the sample time (to see the zero-order hold), one internal state with
/// `ż = 1` (to see `z += Ts ż`), and `u = NaN` from `nan_after` on.
pub struct Clockwork {
    pub n: usize,
    pub slope: f64,
    pub nan_after: f64,
}

impl Controller for Clockwork {
    fn name(&self) -> &str {
        "clockwork"
    }
    fn n(&self) -> usize {
        self.n
    }
    fn n_internal(&self) -> usize {
        1
    }
    fn internal_names(&self) -> Vec<String> {
        vec!["clock".into()]
    }
    fn init_internal(&mut self, t0: f64, _x0: &[f64], _r: &ReferenceSample<'_>, z: &mut [f64]) {
        z[0] = t0;
    }
    fn compute(&mut self, t: f64, _x: &[f64], _r: &ReferenceSample<'_>, _z: &[f64], u: &mut [f64], zdot: &mut [f64]) {
        for ui in u.iter_mut() {
            *ui = if t >= self.nan_after { f64::NAN } else { self.slope * t };
        }
        zdot[0] = 1.0;
    }
}
