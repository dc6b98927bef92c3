//! Baselines RAFSMC is judged against, behind the same [`Controller`] trait.
//!
//! - [`BlSmc`]: conventional boundary-layer SMC with a fixed, *known* disturbance bound η
//!   (stand-in for the paper's reference [43], docs/deviations.md §4):
//!   `s = C T x̂`, `U = (C T B)⁻¹ (−C T (f_nom − ẋ_des) − λ s − η sat(s/φ))`.
//! - [`PdGravity`]: PD on the motor position (Tomei 1991) around the consistent motor reference,
//!   with the model-based feedforward of that reference (which contains the gravity
//!   compensation): `τ_m = J θ̈m_d + B θ̇m_d + r Ks (r θm_d − q_d) + Kp (θm_d − θm) + Kd (θ̇m_d − θ̇m)`.
//! - [`Composite`]: singular-perturbation composite control (Spong 1987): computed torque on the
//!   nominal rigid model with reflected rotor inertia as the slow part and a fast damping term
//!   on the spring: `u = r τ_cmd + N (J v + B q̇) + K_f (N q̇ − θ̇m)`,
//!   `v = q̈_d + Kd ė + Kp e`, `τ_cmd = D v + C q̇ + g + b_l q̇` (RNEA).

use fjm_dynamics::rnea;
use fjm_plant::{link_side_scales, Block, FjmModel, PlantWorkspace, StateRef};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::controller::{Controller, ReferenceSample};
use crate::error::ControlError;
use crate::signals::SignalLayout;
use crate::surface::{apply_c, block_diagonals, design_surface, inertia_diagonal, SurfaceSpec};

fn positive(name: &str, v: f64) -> Result<(), ControlError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ControlError::InvalidParameter { name: name.into(), reason: format!("must be > 0, got {v}") })
    }
}

fn motor_torque_to_input(nominal: &FjmModel, i: usize, tau_m: f64) -> f64 {
    tau_m / nominal.input_gain_per_joint()[i]
}

/// Boundary-layer SMC configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BlSmcConfig {
    /// Surface design (same helper as RAFSMC).
    pub surface: SurfaceSpec,
    /// Linear reaching gain λ > 0.
    pub lambda: f64,
    /// Fixed switching gain η > 0 (the assumed known disturbance bound, link-side rad/s²).
    pub eta: f64,
    /// Boundary-layer width φ > 0.
    pub phi: f64,
}

impl BlSmcConfig {
    /// Checks the gains that need no model: λ, η, φ > 0 (the surface is checked when it is
    /// designed).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the gain.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("lambda", self.lambda)?;
        positive("eta", self.eta)?;
        positive("phi", self.phi)
    }
}

impl Default for BlSmcConfig {
    fn default() -> Self {
        Self { surface: SurfaceSpec::default(), lambda: 0.8, eta: 2.0, phi: 0.05 }
    }
}

/// Boundary-layer SMC with a fixed known bound.
pub struct BlSmc {
    cfg: BlSmcConfig,
    nominal: FjmModel,
    ws: PlantWorkspace,
    /// C (n × 4n) on the link-side-scaled error.
    c: DMatrix<f64>,
    /// C's four diagonals when its blocks are diagonal (then C v is per-joint sums), else empty.
    c_diag: Vec<f64>,
    /// Diagonal of T (4n).
    t_scale: Vec<f64>,
    /// Diagonal of C T B (n): C4 is diagonal for every surface the helper makes.
    ctb: Vec<f64>,
    fnom: Vec<f64>,
    v: Vec<f64>,
    s: Vec<f64>,
    w: Vec<f64>,
}

impl BlSmc {
    /// Builds it on the nominal model, designing the surface at `q_design` without a control
    /// period (no pole limit; see [`BlSmc::for_period`]).
    pub fn new(cfg: BlSmcConfig, nominal: FjmModel, q_design: &[f64]) -> Result<Self, ControlError> {
        Self::build(cfg, nominal, q_design, None, &[])
    }

    /// Builds it for a digital loop of period `ts` (the surface's pole limit applies).
    pub fn for_period(cfg: BlSmcConfig, nominal: FjmModel, q_design: &[f64], ts: f64, along: &[Vec<f64>]) -> Result<Self, ControlError> {
        Self::build(cfg, nominal, q_design, Some(ts), along)
    }

    fn build(cfg: BlSmcConfig, nominal: FjmModel, q_design: &[f64], ts: Option<f64>, along: &[Vec<f64>]) -> Result<Self, ControlError> {
        cfg.validate()?;
        let d = design_surface(&cfg.surface, &nominal, q_design, ts, along)?;
        let n = nominal.n();
        let r = nominal.reduction();
        let t_scale = link_side_scales(r);
        let b = nominal.input_matrix_diag();
        let ctb: Vec<f64> = (0..n).map(|i| d.c[(i, Block::Thetad.index(n, i))] * r[i] * b[i]).collect();
        if ctb.iter().any(|v| v.abs() < 1e-300 || !v.is_finite()) {
            return Err(ControlError::SingularCb { sigma_min: 0.0 });
        }
        Ok(Self {
            ws: PlantWorkspace::new(&nominal),
            c_diag: block_diagonals(&d.c),
            c: d.c,
            t_scale,
            ctb,
            fnom: vec![0.0; 4 * n],
            v: vec![0.0; 4 * n],
            s: vec![0.0; n],
            w: vec![0.0; n],
            cfg,
            nominal,
        })
    }
}

impl Controller for BlSmc {
    fn name(&self) -> &str {
        "bl_smc"
    }
    fn n(&self) -> usize {
        self.nominal.n()
    }
    fn compute(&mut self, _t: f64, x: &[f64], reference: &ReferenceSample<'_>, _z: &[f64], u: &mut [f64], _zdot: &mut [f64]) {
        let n = self.nominal.n();
        debug_assert!(reference.x_des.len() == 4 * n && reference.xdot_des.len() == 4 * n, "the reference has 4n entries");
        self.nominal.drift(&mut self.ws, x, &mut self.fnom);
        for (((v, &t), &a), &b) in self.v.iter_mut().zip(&self.t_scale).zip(x).zip(reference.x_des) {
            *v = t * (a - b);
        }
        apply_c(&self.c_diag, &self.c, &self.v, &mut self.s);
        for (((v, &t), &a), &b) in self.v.iter_mut().zip(&self.t_scale).zip(&self.fnom).zip(reference.xdot_des) {
            *v = t * (a - b);
        }
        apply_c(&self.c_diag, &self.c, &self.v, &mut self.w);
        let limits = self.nominal.input_limits();
        for i in 0..n {
            let s = self.s[i];
            let ui = (-self.w[i] - self.cfg.lambda * s - self.cfg.eta * (s / self.cfg.phi).clamp(-1.0, 1.0)) / self.ctb[i];
            u[i] = ui.clamp(-limits[i], limits[i]);
        }
    }
    fn diagnostic_names(&self) -> Vec<String> {
        (0..self.nominal.n()).map(|i| format!("s_{i}")).collect()
    }
    fn diagnostics(&self) -> &[f64] {
        &self.s
    }
    fn layout(&self) -> SignalLayout {
        SignalLayout { sliding: 0..self.nominal.n(), ..SignalLayout::default() }
    }
}

/// PD + feedforward configuration: a motor-side position loop of bandwidth
/// `bandwidth_factor · ω_i` (ω_i the joint frequency) and damping ratio ζ, on the total
/// motor-side inertia `J + r² D_ii`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PdConfig {
    /// Loop bandwidth as a multiple of each joint's frequency √(Ks/D_ii).
    pub bandwidth_factor: f64,
    /// Damping ratio ζ.
    pub damping_ratio: f64,
    /// Add the model-based feedforward of the consistent reference (gravity compensation included).
    pub feedforward: bool,
}

impl PdConfig {
    /// Checks the gains: bandwidth factor and damping ratio > 0.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the gain.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("bandwidth_factor", self.bandwidth_factor)?;
        positive("damping_ratio", self.damping_ratio)
    }
}

impl Default for PdConfig {
    fn default() -> Self {
        Self { bandwidth_factor: 0.5, damping_ratio: 1.0, feedforward: true }
    }
}

/// PD on motor position with gravity compensation / feedforward.
pub struct PdGravity {
    nominal: FjmModel,
    kp: Vec<f64>,
    kd: Vec<f64>,
    feedforward: bool,
}

impl PdGravity {
    /// Builds it on the nominal model; gains from the inertia at `q_design`.
    pub fn new(cfg: PdConfig, nominal: FjmModel, q_design: &[f64]) -> Result<Self, ControlError> {
        cfg.validate()?;
        let n = nominal.n();
        let d = inertia_diagonal(&nominal, q_design)?;
        let (mut kp, mut kd) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let r = nominal.reduction()[i];
            let w = cfg.bandwidth_factor * (nominal.stiffness()[i] / d[i]).sqrt();
            let jt = nominal.rotor_inertia()[i] + r * r * d[i];
            kp[i] = jt * w * w;
            kd[i] = 2.0 * cfg.damping_ratio * jt * w;
        }
        Ok(Self { nominal, kp, kd, feedforward: cfg.feedforward })
    }
}

impl Controller for PdGravity {
    fn name(&self) -> &str {
        "pd"
    }
    fn n(&self) -> usize {
        self.nominal.n()
    }
    fn compute(&mut self, _t: f64, x: &[f64], reference: &ReferenceSample<'_>, _z: &[f64], u: &mut [f64], _zdot: &mut [f64]) {
        let n = self.nominal.n();
        let (xd, xdd) = (StateRef::split(reference.x_des, n), StateRef::split(reference.xdot_des, n));
        let x = StateRef::split(x, n);
        let limits = self.nominal.input_limits();
        for i in 0..n {
            let (r, ks, j, b) = (
                self.nominal.reduction()[i],
                self.nominal.stiffness()[i],
                self.nominal.rotor_inertia()[i],
                self.nominal.motor_damping()[i],
            );
            let mut tau = self.kp[i] * (xd.theta[i] - x.theta[i]) + self.kd[i] * (xd.thetad[i] - x.thetad[i]);
            if self.feedforward {
                // J θ̈m_d + B θ̇m_d + r Ks (r θm_d − q_d)
                tau += j * xdd.thetad[i] + b * xd.thetad[i] + r * ks * (r * xd.theta[i] - xd.q[i]);
            }
            u[i] = motor_torque_to_input(&self.nominal, i, tau).clamp(-limits[i], limits[i]);
        }
    }
}

/// Composite (singular-perturbation) control configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CompositeConfig {
    /// Slow-loop bandwidth as a multiple of each joint's rigid frequency `√(Ks/(D_ii + N²J))`.
    pub bandwidth_factor: f64,
    /// Slow-loop damping ratio.
    pub damping_ratio: f64,
    /// Fast-loop damping ratio of the spring mode.
    pub fast_damping_ratio: f64,
}

impl CompositeConfig {
    /// Checks the gains: bandwidth factor and both damping ratios > 0.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the gain.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("bandwidth_factor", self.bandwidth_factor)?;
        positive("damping_ratio", self.damping_ratio)?;
        positive("fast_damping_ratio", self.fast_damping_ratio)
    }
}

impl Default for CompositeConfig {
    fn default() -> Self {
        Self { bandwidth_factor: 0.3, damping_ratio: 1.0, fast_damping_ratio: 1.0 }
    }
}

/// Composite control: computed torque on the rigid nominal model + fast spring damping.
pub struct Composite {
    nominal: FjmModel,
    ws: PlantWorkspace,
    kp: Vec<f64>,
    kd: Vec<f64>,
    kf: Vec<f64>,
    v: Vec<f64>,
    tau: Vec<f64>,
}

impl Composite {
    /// Builds it on the nominal model; gains from the inertia at `q_design`.
    pub fn new(cfg: CompositeConfig, nominal: FjmModel, q_design: &[f64]) -> Result<Self, ControlError> {
        cfg.validate()?;
        let n = nominal.n();
        let d = inertia_diagonal(&nominal, q_design)?;
        let (mut kp, mut kd, mut kf) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let (r, ks, j) = (nominal.reduction()[i], nominal.stiffness()[i], nominal.rotor_inertia()[i]);
            // Slow loop well below the spring mode of the link against the reflected rotor
            // inertia: ω_s = κ √(Ks / (D_ii + N² J)) (a light wrist link must not raise it).
            let w = cfg.bandwidth_factor * (ks / (d[i] + j / (r * r))).sqrt();
            kp[i] = w * w;
            kd[i] = 2.0 * cfg.damping_ratio * w;
            // Fast mode: J θ̈m + r² Ks θm ≈ …, damped with K_f = 2 ζ_f √(r² Ks J).
            kf[i] = 2.0 * cfg.fast_damping_ratio * (r * r * ks * j).sqrt();
        }
        Ok(Self { ws: PlantWorkspace::new(&nominal), kp, kd, kf, v: vec![0.0; n], tau: vec![0.0; n], nominal })
    }
}

impl Controller for Composite {
    fn name(&self) -> &str {
        "composite"
    }
    fn n(&self) -> usize {
        self.nominal.n()
    }
    fn compute(&mut self, _t: f64, x: &[f64], reference: &ReferenceSample<'_>, _z: &[f64], u: &mut [f64], _zdot: &mut [f64]) {
        let n = self.nominal.n();
        let (xd, xdd) = (StateRef::split(reference.x_des, n), StateRef::split(reference.xdot_des, n));
        let x = StateRef::split(x, n);
        // v = q̈_d + Kd (q̇_d − q̇) + Kp (q_d − q)
        for i in 0..n {
            self.v[i] = xdd.qd[i] + self.kd[i] * (xd.qd[i] - x.qd[i]) + self.kp[i] * (xd.q[i] - x.q[i]);
        }
        // τ_cmd = D v + C q̇ + g (RNEA) + b_l q̇
        rnea(self.nominal.rigid(), self.ws.rigid(), x.q, x.qd, &self.v, &mut self.tau);
        let limits = self.nominal.input_limits();
        for i in 0..n {
            let (r, j, b, bl) = (
                self.nominal.reduction()[i],
                self.nominal.rotor_inertia()[i],
                self.nominal.motor_damping()[i],
                self.nominal.link_damping()[i],
            );
            let tau_cmd = self.tau[i] + bl * x.qd[i];
            let nr = 1.0 / r;
            // u = r τ_cmd + N (J v + B q̇) + K_f (N q̇ − θ̇m)
            let tau_m = r * tau_cmd + nr * (j * self.v[i] + b * x.qd[i]) + self.kf[i] * (nr * x.qd[i] - x.thetad[i]);
            u[i] = motor_torque_to_input(&self.nominal, i, tau_m).clamp(-limits[i], limits[i]);
        }
    }
}
