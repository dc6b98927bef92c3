//! The 4n-state flexible-joint model (3)–(7) and its workspace.
//!
//! State `x = [q, θm, q̇, θ̇m]` (paper (5)), input `U` (n), per joint `i`:
//!
//! ```text
//! D(q) q̈ + C(q, q̇) q̇ + g(q) + Δf = Ks (r θm − q) − b_l q̇ + d_s                  (3)
//! J θ̈m + (B + b_emf) θ̇m + r Ks (r θm − q) = k_u sat(U) + F_a f_a + d_m          (4)
//! ẋ = A x + B U + H + Φ                                                          (7)
//! ```
//!
//! | code | symbol | meaning | shape |
//! |---|---|---|---|
//! | `j` | J | rotor inertia | n |
//! | `r` | r = 1/N | gear reduction | n |
//! | `ks` | Ks | joint stiffness | n |
//! | `bm` | B + b_emf | motor-side viscous coefficient | n |
//! | `bl` | b_l | link-side viscous coefficient | n |
//! | `ku` | k_u | input gain (Rm⁻¹ Km, or 1 for torque) | n |
//! | `b_in` | k_u / J | diagonal of the input block of B | n |
//! | `delta` | r θm − q | spring deflection (link side) | n |
//!
//! `Φ = [0; 0; D⁻¹(Ks(rθm − q) − b_l q̇ − C q̇ − g); 0]` is one ABA call; link damping is part
//! of Φ. The rotor inertia never enters `D(q)`.

use fjm_dynamics::{aba, gravity, kinetic_energy, potential_energy, Model, Workspace};
use nalgebra::{DMatrix, RealField};

use crate::disturbance::{DisturbanceInputs, EvalContext};
use crate::drives::Drive;
use crate::error::PlantError;
use crate::state::{Block, StateMut, StateRef};

/// The flexible-joint plant: an immutable rigid model plus one drive per movable joint.
#[derive(Clone, Debug)]
pub struct FjmModel {
    rigid: Model<f64>,
    drives: Vec<Drive>,
    //---- per joint, derived from the drives (n each)
    j: Vec<f64>,
    r: Vec<f64>,
    ks: Vec<f64>,
    bm: Vec<f64>,
    bl: Vec<f64>,
    ku: Vec<f64>,
    b_in: Vec<f64>,
    /// `input_limit` or +∞.
    limit: Vec<f64>,
}

/// Buffers for [`FjmModel`]'s hot calls, sized once.
#[derive(Clone, Debug)]
pub struct PlantWorkspace {
    n: usize,
    /// Rigid-body workspace.
    pub(crate) rigid: Workspace<f64>,
    //---- link side (n)
    /// Joint torque handed to ABA: `Ks δ − b_l q̇ + d_s − Δf`.
    pub(crate) tau: Vec<f64>,
    /// `d_s − Δf`.
    link_h: Vec<f64>,
    /// `g(q)` (equilibrium).
    g: Vec<f64>,
    //---- motor side (n)
    /// `F_a f_a + d_m`.
    motor_h: Vec<f64>,
}

impl PlantWorkspace {
    /// Buffers sized for `model`.
    pub fn new(model: &FjmModel) -> Self {
        let n = model.n();
        Self { n, rigid: Workspace::new(&model.rigid), tau: vec![0.0; n], link_h: vec![0.0; n], g: vec![0.0; n], motor_h: vec![0.0; n] }
    }

    /// The rigid-body workspace (results of the last ABA call stay readable).
    pub fn rigid(&mut self) -> &mut Workspace<f64> {
        &mut self.rigid
    }

    #[inline(always)]
    fn check(&self, model: &FjmModel) {
        assert_eq!(self.n, model.n(), "plant workspace sized for n = {}, model has n = {}", self.n, model.n());
    }
}

#[inline(always)]
fn check_len<T>(name: &str, x: &[T], expected: usize) {
    assert_eq!(x.len(), expected, "{name}: expected {expected}, got {}", x.len());
}

/// `clamp(u, −l, l)` that keeps a NaN input NaN (as `f64::clamp`).
#[inline(always)]
fn clamp<T: RealField + Copy>(u: T, l: T) -> T {
    if u < -l {
        -l
    } else if u > l {
        l
    } else {
        u
    }
}

/// The input term of the right-hand side.
#[derive(Clone, Copy, Debug)]
pub enum Input<'a, T = f64> {
    /// No input (`U = 0`; the drift).
    None,
    /// `U` as given (linearization).
    Raw(&'a [T]),
    /// `sat(U)`, `|U_i| ≤ input_limit_i` (simulation).
    Saturated(&'a [T]),
}

impl FjmModel {
    /// The plant from a rigid model and one drive per movable joint (in the order of `q`).
    ///
    /// # Errors
    /// [`PlantError::DriveCount`] if `drives.len() != nv`; [`PlantError::InvalidDrive`] if a
    /// drive fails [`Drive::check`].
    pub fn new(rigid: Model<f64>, drives: Vec<Drive>) -> Result<Self, PlantError> {
        let n = rigid.nv();
        if drives.len() != n {
            return Err(PlantError::DriveCount { expected: n, got: drives.len() });
        }
        for (d, name) in drives.iter().zip(rigid.joint_names()) {
            d.check().map_err(|(field, value)| PlantError::InvalidDrive { joint: name.clone(), field: field.to_string(), value })?;
        }
        let col = |f: &dyn Fn(&Drive) -> f64| drives.iter().map(f).collect::<Vec<f64>>();
        Ok(Self {
            j: col(&|d| d.rotor_inertia),
            r: col(&|d| d.reduction),
            ks: col(&|d| d.stiffness),
            bm: col(&|d| d.total_motor_damping()),
            bl: col(&|d| d.link_damping),
            ku: col(&|d| d.input_gain),
            b_in: col(&|d| d.input_gain / d.rotor_inertia),
            limit: col(&|d| d.input_limit.unwrap_or(f64::INFINITY)),
            rigid,
            drives,
        })
    }

    /// Number of joints `n`.
    pub fn n(&self) -> usize {
        self.j.len()
    }

    /// State dimension `4n`.
    pub fn nx(&self) -> usize {
        4 * self.n()
    }

    /// The rigid link-side model (`D`, `C`, `g`).
    pub fn rigid(&self) -> &Model<f64> {
        &self.rigid
    }

    /// The drives, in the order of `q`.
    pub fn drives(&self) -> &[Drive] {
        &self.drives
    }

    /// Movable joint names, in the order of `q`.
    pub fn joint_names(&self) -> &[String] {
        self.rigid.joint_names()
    }

    /// `J` per joint.
    pub fn rotor_inertia(&self) -> &[f64] {
        &self.j
    }

    /// `r = 1/N` per joint.
    pub fn reduction(&self) -> &[f64] {
        &self.r
    }

    /// `Ks` per joint.
    pub fn stiffness(&self) -> &[f64] {
        &self.ks
    }

    /// `B + b_emf` per joint.
    pub fn motor_damping(&self) -> &[f64] {
        &self.bm
    }

    /// Link-side viscous coefficient per joint.
    pub fn link_damping(&self) -> &[f64] {
        &self.bl
    }

    /// `k_u` per joint.
    pub fn input_gain_per_joint(&self) -> &[f64] {
        &self.ku
    }

    /// `b_i = k_u,i / J_i`: the diagonal of the input block, `B = [0; 0; 0; diag(b)]`.
    pub fn input_matrix_diag(&self) -> &[f64] {
        &self.b_in
    }

    /// `|U_i| ≤ limit_i` (+∞ when the drive has no limit).
    pub fn input_limits(&self) -> &[f64] {
        &self.limit
    }

    /// Saturates an input: `out_i = clamp(u_i, −limit_i, limit_i)`. Does not allocate.
    ///
    /// # Panics
    /// If `u` or `out` is not n long.
    pub fn saturate(&self, u: &[f64], out: &mut [f64]) {
        check_len("u", u, self.n());
        check_len("out", out, self.n());
        for ((o, &ui), &l) in out.iter_mut().zip(u).zip(&self.limit) {
            *o = ui.clamp(-l, l);
        }
    }

    /// The nominal drift `f_nom(x) = A x + Φ(x)` (no input, no disturbance): one ABA call.
    /// Does not allocate.
    ///
    /// # Panics
    /// If `x` or `out` is not 4n long, or the workspace belongs to another model size.
    pub fn drift(&self, ws: &mut PlantWorkspace, x: &[f64], out: &mut [f64]) {
        self.rhs(ws, 0.0, x, Input::None, &DisturbanceInputs::NONE, out);
    }

    /// The full right-hand side `ẋ = A x + B sat(U) + H(x, t) + Φ(x)` (7) with the
    /// disturbance channels of `dist`. `U` is saturated here, `|U_i| ≤ input_limit_i`, when
    /// the drive has a limit (a controller that wants to know uses [`FjmModel::saturate`]).
    /// Still one ABA call (`d_s − Δf` is added to the ABA torque). Does not allocate.
    ///
    /// # Panics
    /// If `x`, `xdot` are not 4n long, `u` is not n long, `dist.x_hat` is not 4n long, or the
    /// workspace belongs to another model size. (A disturbance channel shorter than n counts
    /// as zero for the missing joints; validate once with
    /// [`Disturbances::check`](crate::Disturbances::check).)
    pub fn derivatives(&self, ws: &mut PlantWorkspace, t: f64, x: &[f64], u: &[f64], dist: &DisturbanceInputs<'_>, xdot: &mut [f64]) {
        self.rhs(ws, t, x, Input::Saturated(u), dist, xdot);
    }

    /// As [`FjmModel::derivatives`] without saturation (for linearization).
    pub(crate) fn derivatives_unsaturated(&self, ws: &mut PlantWorkspace, x: &[f64], u: &[f64], xdot: &mut [f64]) {
        self.rhs(ws, 0.0, x, Input::Raw(u), &DisturbanceInputs::NONE, xdot);
    }

    /// The f64 right-hand side: evaluates the disturbance channels (f64 only), then the one
    /// scalar-generic kernel [`FjmModel::rhs_generic`].
    #[inline]
    fn rhs(&self, ws: &mut PlantWorkspace, t: f64, x: &[f64], input: Input<'_, f64>, dist: &DisturbanceInputs<'_>, xdot: &mut [f64]) {
        ws.check(self);
        let n = self.n();
        check_len("x", x, 4 * n);
        let disturbances = dist.disturbances.filter(|d| !d.is_none());
        let h = if let Some(d) = disturbances {
            let ctx = EvalContext::new(t, x, dist.x_hat, &self.r);
            // H link block = D⁻¹(d_s − Δf), motor block = J⁻¹(F_a f_a + d_m)
            d.link_side(&ctx, &mut ws.link_h);
            d.motor_side(&ctx, &mut ws.motor_h);
            Some((&ws.link_h[..], &ws.motor_h[..]))
        } else {
            None
        };
        self.rhs_generic(&self.rigid, &mut ws.rigid, &mut ws.tau, x, input, h, xdot);
    }

    /// Eqs. (6) for any scalar `T` (f64 for simulation, dual numbers for exact Jacobians):
    /// the one implementation of the plant's right-hand side. `rigid` is this model's rigid
    /// part cast to `T` (`self.rigid()` itself for f64), `rws` its workspace, `tau` (n) a
    /// buffer for the ABA torque, `h` the evaluated disturbance torques `(d_s − Δf, F_a f_a + d_m)`
    /// (n each; f64). Does not allocate.
    ///
    /// # Panics
    /// If `x`, `xdot` are not 4n long, `tau` or the input not n long.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn rhs_generic<T: RealField + Copy>(
        &self,
        rigid: &Model<T>,
        rws: &mut Workspace<T>,
        tau: &mut [T],
        x: &[T],
        input: Input<'_, T>,
        h: Option<(&[f64], &[f64])>,
        xdot: &mut [T],
    ) {
        let n = self.n();
        check_len("x", x, 4 * n);
        check_len("xdot", xdot, 4 * n);
        check_len("tau", tau, n);
        let c = |v: f64| -> T { nalgebra::convert(v) };
        let (u, saturate) = match input {
            Input::None => (None, false),
            Input::Raw(u) => (Some(u), false),
            Input::Saturated(u) => (Some(u), true),
        };
        if let Some(u) = u {
            check_len("u", u, n);
        }
        let StateRef { q, theta, qd, thetad } = StateRef::split(x, n);
        // τ = Ks (r θm − q) − b_l q̇ (+ d_s − Δf)
        for i in 0..n {
            tau[i] = c(self.ks[i]) * (c(self.r[i]) * theta[i] - q[i]) - c(self.bl[i]) * qd[i];
            if let Some((link_h, _)) = h {
                tau[i] += c(link_h[i]);
            }
        }
        let xd = StateMut::split(xdot, n);
        xd.q.copy_from_slice(qd);
        xd.theta.copy_from_slice(thetad);
        // q̈ = D⁻¹(τ − C q̇ − g)
        aba(rigid, rws, q, qd, tau, xd.qd);
        for i in 0..n {
            // J θ̈m = k_u U + F_a f_a + d_m − (B + b_emf) θ̇m − r Ks (r θm − q)
            let mut torque = -c(self.bm[i]) * thetad[i] - c(self.r[i] * self.ks[i]) * (c(self.r[i]) * theta[i] - q[i]);
            if let Some(u) = u {
                let ui = if saturate { clamp(u[i], c(self.limit[i])) } else { u[i] };
                torque += c(self.ku[i]) * ui;
            }
            if let Some((_, motor_h)) = h {
                torque += c(motor_h[i]);
            }
            xd.thetad[i] = torque / c(self.j[i]);
        }
    }

    /// `Φ(x) = [0; 0; D⁻¹(Ks(rθm − q) − b_l q̇ − C q̇ − g); 0]`, so that `f_nom = A x + Φ`.
    /// Does not allocate.
    ///
    /// # Panics
    /// As [`FjmModel::drift`].
    pub fn phi(&self, ws: &mut PlantWorkspace, x: &[f64], out: &mut [f64]) {
        self.drift(ws, x, out);
        let n = self.n();
        let o = StateMut::split(out, n);
        o.q.fill(0.0);
        o.theta.fill(0.0);
        o.thetad.fill(0.0);
    }

    /// `A x` (4n). Does not allocate.
    ///
    /// # Panics
    /// If `x` or `out` is not 4n long.
    pub fn linear_part(&self, x: &[f64], out: &mut [f64]) {
        let n = self.n();
        check_len("x", x, 4 * n);
        check_len("out", out, 4 * n);
        let x = StateRef::split(x, n);
        let o = StateMut::split(out, n);
        o.q.copy_from_slice(x.qd);
        o.theta.copy_from_slice(x.thetad);
        o.qd.fill(0.0);
        for i in 0..n {
            // J⁻¹(r Ks q − r² Ks θm − (B + b_emf) θ̇m)
            o.thetad[i] =
                (self.r[i] * self.ks[i] * x.q[i] - self.r[i] * self.r[i] * self.ks[i] * x.theta[i] - self.bm[i] * x.thetad[i]) / self.j[i];
        }
    }

    /// The constant matrix `A` of (7) (4n × 4n; the printed one is garbled, docs/math.md §1).
    pub fn a_matrix(&self) -> DMatrix<f64> {
        let n = self.n();
        let mut a = DMatrix::zeros(4 * n, 4 * n);
        let (q, th, qd, thd) =
            (|i| Block::Q.index(n, i), |i| Block::Theta.index(n, i), |i| Block::Qd.index(n, i), |i| Block::Thetad.index(n, i));
        for i in 0..n {
            a[(q(i), qd(i))] = 1.0;
            a[(th(i), thd(i))] = 1.0;
            a[(thd(i), q(i))] = self.r[i] * self.ks[i] / self.j[i];
            a[(thd(i), th(i))] = -self.r[i] * self.r[i] * self.ks[i] / self.j[i];
            a[(thd(i), thd(i))] = -self.bm[i] / self.j[i];
        }
        a
    }

    /// The input matrix `B = [0; 0; 0; diag(k_u / J)]` (4n × n).
    pub fn b_matrix(&self) -> DMatrix<f64> {
        let n = self.n();
        let mut b = DMatrix::zeros(4 * n, n);
        for i in 0..n {
            b[(Block::Thetad.index(n, i), i)] = self.b_in[i];
        }
        b
    }

    /// Total mechanical energy: link kinetic `½ q̇ᵀ D q̇` + rotor kinetic `½ Σ J θ̇m²` +
    /// spring `½ Σ Ks (r θm − q)²` + gravity potential (zero at the root origin). Conserved
    /// without damping, input and disturbance. Does not allocate.
    ///
    /// # Panics
    /// As [`FjmModel::drift`].
    pub fn energy(&self, ws: &mut PlantWorkspace, x: &[f64]) -> f64 {
        ws.check(self);
        let n = self.n();
        check_len("x", x, 4 * n);
        let StateRef { q, theta, qd, thetad } = StateRef::split(x, n);
        let mut e = kinetic_energy(&self.rigid, &mut ws.rigid, q, qd) + potential_energy(&self.rigid, &mut ws.rigid, q);
        for i in 0..n {
            let delta = self.r[i] * theta[i] - q[i];
            e += 0.5 * self.j[i] * thetad[i] * thetad[i] + 0.5 * self.ks[i] * delta * delta;
        }
        e
    }

    /// Motor angles that hold the link at `q` against a link torque `tau` at rest:
    /// `θm = r⁻¹ (q + Ks⁻¹ τ)`. Does not allocate.
    ///
    /// # Panics
    /// If a slice is not n long.
    pub fn motor_angle_for(&self, q: &[f64], tau: &[f64], theta: &mut [f64]) {
        let n = self.n();
        check_len("q", q, n);
        check_len("tau", tau, n);
        check_len("theta", theta, n);
        for i in 0..n {
            theta[i] = (q[i] + tau[i] / self.ks[i]) / self.r[i];
        }
    }

    /// Static equilibrium at link angles `q`: `x* = [q, θm*, 0, 0]` with
    /// `θm* = r⁻¹(q + Ks⁻¹ g(q))`, and `U*` from (4) at rest, `k_u U* = r Ks (r θm* − q) = r g(q)`.
    /// `U*` is not clipped to the input limit.
    ///
    /// # Panics
    /// If `q` is not n long.
    pub fn equilibrium(&self, ws: &mut PlantWorkspace, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
        ws.check(self);
        let n = self.n();
        check_len("q", q, n);
        gravity(&self.rigid, &mut ws.rigid, q, &mut ws.g);
        let mut x = vec![0.0; 4 * n];
        let s = StateMut::split(&mut x, n);
        s.q.copy_from_slice(q);
        self.motor_angle_for(q, &ws.g, s.theta);
        let u = (0..n).map(|i| self.r[i] * ws.g[i] / self.ku[i]).collect();
        (x, u)
    }

    /// A copy with other drives (same rigid model).
    ///
    /// # Errors
    /// As [`FjmModel::new`].
    pub fn with_drives(&self, drives: Vec<Drive>) -> Result<Self, PlantError> {
        Self::new(self.rigid.clone(), drives)
    }

    /// A copy with another rigid model of the same size.
    ///
    /// # Errors
    /// As [`FjmModel::new`].
    pub fn with_rigid(&self, rigid: Model<f64>) -> Result<Self, PlantError> {
        Self::new(rigid, self.drives.clone())
    }
}
