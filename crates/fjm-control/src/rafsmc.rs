//! The robust-adaptive finite-time sliding mode controller (RAFSMC), well-posed for n joints
//! (docs/deviations.md §3; paper eqs. 19–51).
//!
//! With the tracking error `x̂ = x − x_des` and `e = P T x̂` (T scales the motor entries by r when
//! `consistent_units`, else T = 1; P = 1 in fjm's coordinates, P maps to the paper's
//! `[α, θm, α̇, θ̇m]` with `coordinates = "paper"`, [`crate::coordinates`]):
//!
//! ```text
//! s   = C e + k C z,        ż = e + sig(e)^γ,   z(0) = −e(0)/k  (start on the surface)
//! w   = C P T (f_nom(x) − ẋ_des) + k C (e + sig(e)^γ)
//! K   = ρ + ‖C‖ (β̂ + α̂ h(x))               (‖[C3 C4]‖ with `norm_c34`)
//! U   = (C P T B)⁻¹ (−μ s − K sw(s) − w)
//! α̂'  = k1 ‖C‖ (sᵀ sw(s)) h − λ α̂,   β̂' = k2 ‖C‖ (sᵀ sw(s)) − λ β̂    (λ: leakage)
//! ```
//!
//! `C ∈ ℝ^{n×4n}` by default (one sliding variable per joint, so C T B is square and
//! invertible). The paper-literal `2n × 4n` surface with a pseudo-inverse is kept as an explicit
//! experiment ([`RafsmcConfig::literal_2n`]): half of s is then uncontrolled and it does not
//! converge (docs/deviations.md §3).
//!
//! Files: this one holds the controller ([`Rafsmc`]); `rafsmc/config.rs` its configuration
//! ([`RafsmcConfig`], [`Adaptation`], [`Switching`], [`BoundFunction`]) and the gain checks.

use fjm_plant::{link_side_scale, Block, FjmModel, PlantWorkspace};
use nalgebra::{DMatrix, DVector, DVectorView, DVectorViewMut};

use crate::controller::{Controller, ReferenceSample};
use crate::coordinates::Coordinates;
use crate::error::ControlError;
use crate::sampled_check::LinearLaw;
use crate::sig_power::sig_pow;
use crate::signals::{EstimateKind, SignalLayout};
use crate::surface::{apply_c, block_diagonals, design_surface, smooth_loop_report, SmoothLoopReport, SurfaceSpec};

mod config;

pub use config::{Adaptation, BoundFunction, RafsmcConfig, Switching};

/// `out = P T (a − b)` (4n): a difference of states in the controller's coordinates
/// (`t_scale` = diag T). Does not allocate.
#[inline]
fn error_into(coords: Coordinates, n: usize, t_scale: &[f64], a: &[f64], b: &[f64], out: &mut [f64]) {
    for (((o, &s), &ak), &bk) in out.iter_mut().zip(t_scale).zip(a).zip(b) {
        *o = s * (ak - bk);
    }
    coords.map_in_place(n, out);
}

/// `aᵀ b` (a left-to-right sum).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |acc, (x, y)| acc + x * y)
}

/// `‖a‖₂`.
#[inline]
fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// The RAFSMC controller with its nominal model and preallocated buffers.
pub struct Rafsmc {
    cfg: RafsmcConfig,
    nominal: FjmModel,
    ws: PlantWorkspace,
    n: usize,
    /// Rows of s (n, or 2n in the literal mode).
    m: usize,
    /// C (m × 4n), acting on e = P T x̂ (the controller's coordinates).
    c: DMatrix<f64>,
    /// The same surface acting on T x̂ in fjm's order (`C P`; equal to `c` in fjm's
    /// coordinates): the linear analyses use it.
    c_fjm: DMatrix<f64>,
    /// The four diagonal blocks of C (n each, one after the other: 4n) when C is
    /// block-diagonal (not `literal_2n`): then s and w are per-joint sums instead of dense
    /// products. Empty otherwise.
    c_diag: Vec<f64>,
    /// Diagonal of (C T B)⁻¹ when it is diagonal (C4 diagonal; empty otherwise).
    cb_inv_diag: Vec<f64>,
    /// (C T B)⁻¹ or its pseudo-inverse (n × m).
    cb_inv: DMatrix<f64>,
    /// ‖C‖₂ or ‖[C3 C4]‖₂.
    c_norm: f64,
    /// Diagonal of T (4n).
    t_scale: Vec<f64>,
    limits: Vec<f64>,
    /// Control period (needed by [`Switching::Sampled`]).
    ts: Option<f64>,
    // buffers (plain slices: nalgebra's vector iterators cost several times a slice loop here)
    e: Vec<f64>,
    zdot_e: Vec<f64>,
    fnom: Vec<f64>,
    v: Vec<f64>,
    s: Vec<f64>,
    w: Vec<f64>,
    sw: Vec<f64>,
    rhs: Vec<f64>,
    u: Vec<f64>,
    diag: Vec<f64>,
}

impl Rafsmc {
    /// Builds the controller on the nominal model, designing C at configuration `q_design`
    /// without a control period (no pole limit; see [`Rafsmc::for_period`]).
    pub fn new(cfg: RafsmcConfig, nominal: FjmModel, q_design: &[f64]) -> Result<Self, ControlError> {
        Self::build(cfg, nominal, q_design, None, &[])
    }

    /// Builds the controller for a digital loop of period `ts`: the surface design limits the
    /// zero-dynamics poles to `pole_limit / ts` at `q_design` and at the configurations `along`
    /// ([`SurfaceSpec::Scaled`]).
    pub fn for_period(cfg: RafsmcConfig, nominal: FjmModel, q_design: &[f64], ts: f64, along: &[Vec<f64>]) -> Result<Self, ControlError> {
        Self::build(cfg, nominal, q_design, Some(ts), along)
    }

    fn build(cfg: RafsmcConfig, nominal: FjmModel, q_design: &[f64], ts: Option<f64>, along: &[Vec<f64>]) -> Result<Self, ControlError> {
        cfg.validate()?;
        if matches!(cfg.switching, Switching::Sampled { .. }) && ts.is_none() {
            return Err(ControlError::InvalidParameter {
                name: "switching".into(),
                reason: "`sampled` sizes the boundary layer by the control period: build with Rafsmc::for_period".into(),
            });
        }
        let n = nominal.n();
        let design = design_surface(&cfg.surface, &nominal, q_design, ts, along)?;
        let r = nominal.reduction();
        let t_scale: Vec<f64> = (0..4 * n).map(|k| if cfg.consistent_units { link_side_scale(r, k) } else { 1.0 }).collect();
        // C on link-side units; without consistent units fold T into C (same surface).
        let m = if cfg.literal_2n { 2 * n } else { n };
        let mut c = DMatrix::zeros(m, 4 * n);
        for i in 0..n {
            for col in 0..4 * n {
                let motor_side = Block::of(col, n).is_motor_side();
                let unit = if cfg.consistent_units { 1.0 } else { link_side_scale(r, col) };
                let val = design.c[(i, col)] * unit;
                // literal: rows 0..n link errors (C1, C3); rows n..2n motor errors (C2, C4)
                let row = if cfg.literal_2n && motor_side { n + i } else { i };
                c[(row, col)] = val;
            }
        }
        // The surface in the controller's coordinates (an explicit C is given in them).
        let coords = cfg.coordinates;
        let (c, c_fjm) = if matches!(cfg.surface, SurfaceSpec::Explicit { .. }) {
            let c_fjm = coords.surface_to_fjm(n, &c);
            (c, c_fjm)
        } else {
            (coords.surface_from_fjm(n, &c), c)
        };
        // C P T B = C_fjm T B (m × n): only the θ̇m columns meet B = [0;0;0;diag(b)].
        let b = nominal.input_matrix_diag();
        let mut ctb = DMatrix::zeros(m, n);
        for row in 0..m {
            for j in 0..n {
                let k = Block::Thetad.index(n, j);
                ctb[(row, j)] = c_fjm[(row, k)] * t_scale[k] * b[j];
            }
        }
        let svd = ctb.clone().svd(true, true);
        let sigma_min = svd.singular_values.min();
        let sigma_max = svd.singular_values.max();
        if !sigma_min.is_finite() || sigma_min <= 1e-12 * sigma_max.max(1e-300) {
            return Err(ControlError::SingularCb { sigma_min });
        }
        let cb_inv = if m == n {
            ctb.clone().try_inverse().ok_or(ControlError::SingularCb { sigma_min })?
        } else {
            svd.pseudo_inverse(1e-12).map_err(|_| ControlError::SingularCb { sigma_min })?
        };
        let c_norm = if cfg.norm_c34 {
            c.columns(Block::Qd.offset(n), 2 * n).into_owned().svd(false, false).singular_values.max()
        } else {
            c.clone().svd(false, false).singular_values.max()
        };
        let limits = nominal.input_limits().to_vec();
        let ws = PlantWorkspace::new(&nominal);
        let cb_is_diag = m == n && (0..n).all(|i| (0..n).all(|j| i == j || cb_inv[(i, j)] == 0.0));
        let c_diag = if cfg.literal_2n { Vec::new() } else { block_diagonals(&c) };
        let cb_inv_diag = if cb_is_diag { (0..n).map(|i| cb_inv[(i, i)]).collect() } else { Vec::new() };
        Ok(Self {
            c_diag,
            cb_inv_diag,
            cfg,
            ws,
            n,
            m,
            c,
            c_fjm,
            cb_inv,
            c_norm,
            t_scale,
            limits,
            ts,
            e: vec![0.0; 4 * n],
            zdot_e: vec![0.0; 4 * n],
            fnom: vec![0.0; 4 * n],
            v: vec![0.0; 4 * n],
            s: vec![0.0; m],
            w: vec![0.0; m],
            sw: vec![0.0; m],
            rhs: vec![0.0; m],
            u: vec![0.0; n],
            diag: vec![0.0; m + 2],
            nominal,
        })
    }

    /// The surface matrix C (m × 4n), acting on the error e = P T x̂ in the controller's
    /// coordinates (`C_P` with `coordinates = "paper"`).
    pub fn surface_matrix(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// The same surface acting on the scaled error T x̂ in fjm's order `[q, θm, q̇, θ̇m]`.
    pub fn surface_matrix_fjm(&self) -> &DMatrix<f64> {
        &self.c_fjm
    }

    /// The norm used in K and the adaptive laws.
    pub fn c_norm(&self) -> f64 {
        self.c_norm
    }

    /// The configuration.
    pub fn config(&self) -> &RafsmcConfig {
        &self.cfg
    }

    /// Predicted reaching time (49), `T_s ≤ μ⁻¹ ln(1 + μ ‖s(0)‖ / ρ_n)`, with ρ_n = ρ (the
    /// bound assumes ρ exceeds the disturbance part δ; the prediction is optimistic otherwise).
    pub fn predicted_reaching_time(&self, s0_norm: f64) -> f64 {
        (1.0 + self.cfg.mu * s0_norm / self.cfg.rho).ln() / self.cfg.mu
    }

    /// The paper's (30), `T_e = ln(‖x̂(t1)‖^{1−γ} + 1) / (k (1 − γ))`. docs/math.md §3 ("What the proofs give"): the
    /// convergence on the surface is in fact exponential; this is reported for comparison.
    pub fn predicted_error_time(&self, error_norm_at_reach: f64) -> f64 {
        let g = self.cfg.gamma;
        (error_norm_at_reach.powf(1.0 - g) + 1.0).ln() / (self.cfg.k * (1.0 - g))
    }

    /// Linear analysis of the smooth part of the loop at the nominal equilibrium for the link
    /// configuration `q`: coupled zero dynamics and closed-loop eigenvalues.
    pub fn smooth_loop_report(&self, q: &[f64]) -> Result<SmoothLoopReport, ControlError> {
        let mut ws = PlantWorkspace::new(&self.nominal);
        let (x_eq, _) = self.nominal.equilibrium(&mut ws, q);
        smooth_loop_report(&self.nominal, &self.c_fjm, &self.t_scale, &x_eq, self.cfg.mu)
    }

    fn bound(&self, x: &[f64]) -> f64 {
        match self.cfg.bound {
            BoundFunction::ErrorNorm => norm(&self.e),
            BoundFunction::OnePlusErrorNorm => 1.0 + norm(&self.e),
            // ‖P T x‖: in the controller's coordinates and link-side units, like every norm.
            BoundFunction::StateNorm => self.cfg.coordinates.norm(self.n, &self.t_scale, x),
            BoundFunction::ErrorNormSquared => dot(&self.e, &self.e),
        }
    }
}

impl Controller for Rafsmc {
    fn name(&self) -> &str {
        "rafsmc"
    }

    fn n(&self) -> usize {
        self.n
    }

    fn n_internal(&self) -> usize {
        4 * self.n + 2
    }

    fn internal_names(&self) -> Vec<String> {
        let mut v: Vec<String> = (0..4 * self.n).map(|k| format!("z_{k}")).collect();
        v.push("alpha_hat".into());
        v.push("beta_hat".into());
        v
    }

    fn init_internal(&mut self, _t0: f64, x0: &[f64], reference: &ReferenceSample<'_>, z: &mut [f64]) {
        let nx = 4 * self.n;
        error_into(self.cfg.coordinates, self.n, &self.t_scale, x0, reference.x_des, &mut self.e);
        for (zk, e) in z[..nx].iter_mut().zip(self.e.iter()) {
            *zk = if self.cfg.start_on_surface { -e / self.cfg.k } else { 0.0 };
        }
        z[nx] = self.cfg.adaptation.alpha0;
        z[nx + 1] = self.cfg.adaptation.beta0;
    }

    fn compute(&mut self, t: f64, x: &[f64], reference: &ReferenceSample<'_>, z: &[f64], u: &mut [f64], zdot: &mut [f64]) {
        let nx = 4 * self.n;
        let cfg = &self.cfg;
        let (alpha, beta) = (z[nx], z[nx + 1]);
        let k = cfg.k;
        // e = P T x̂;  ż = e + sig(e)^γ;  v = e + k z (so s = C v)
        let e = &mut self.e[..nx];
        error_into(cfg.coordinates, self.n, &self.t_scale, x, reference.x_des, e);
        // The 4n fractional powers in one batch (crate::sig_power: exp(γ ln|e|), vectorised).
        let zdot_e = &mut self.zdot_e[..nx];
        sig_pow(e, cfg.gamma, zdot_e);
        let v = &mut self.v[..nx];
        for (((v, zd), &e), &zk) in v.iter_mut().zip(zdot_e.iter_mut()).zip(e.iter()).zip(&z[..nx]) {
            *zd += e;
            *v = e + k * zk;
        }
        apply_c(&self.c_diag, &self.c, v, &mut self.s);
        // w = C [P T (f_nom − ẋ_des) + k (e + sig(e)^γ)]
        self.nominal.drift(&mut self.ws, x, &mut self.fnom);
        error_into(cfg.coordinates, self.n, &self.t_scale, &self.fnom, reference.xdot_des, v);
        for (v, &zd) in v.iter_mut().zip(zdot_e.iter()) {
            *v += k * zd;
        }
        apply_c(&self.c_diag, &self.c, v, &mut self.w);
        // K = ρ + ‖C‖ (β̂ + α̂ h)
        let h = self.bound(x);
        let gain = cfg.rho + self.c_norm * (beta + alpha * h);
        let s_norm = norm(&self.s);
        // sw(s); the term added to the input is K·sw(s)
        let mut k_sw = gain;
        match cfg.switching {
            Switching::Sign => self.s.iter().zip(self.sw.iter_mut()).for_each(|(s, o)| {
                *o = if *s > 0.0 {
                    1.0
                } else if *s < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }),
            Switching::Tanh { epsilon } => self.s.iter().zip(self.sw.iter_mut()).for_each(|(s, o)| *o = (s / epsilon).tanh()),
            Switching::Sampled { bandwidth } => {
                let slope = bandwidth / self.ts.unwrap_or(f64::NAN);
                let inv_eps = slope / gain;
                self.s.iter().zip(self.sw.iter_mut()).for_each(|(s, o)| *o = (s * inv_eps).tanh());
            }
            Switching::Sat { epsilon } => self.s.iter().zip(self.sw.iter_mut()).for_each(|(s, o)| *o = (s / epsilon).clamp(-1.0, 1.0)),
            Switching::Paper { p, sigma_min } => {
                // K² s / (K ‖s‖ + σ(t)) = K · [K s / (K ‖s‖ + σ)]
                let sigma = (1.0 / (1.0 + t.max(0.0).powf(p))).max(sigma_min);
                let den = gain * s_norm + sigma;
                let f = if den > 0.0 { gain / den } else { 0.0 };
                self.s.iter().zip(self.sw.iter_mut()).for_each(|(s, o)| *o = f * s);
                k_sw = gain;
            }
        }
        // U = (C T B)⁻¹ (−μ s − K sw(s) − w)
        for row in 0..self.m {
            self.rhs[row] = -cfg.mu * self.s[row] - k_sw * self.sw[row] - self.w[row];
        }
        if !self.cb_inv_diag.is_empty() {
            for i in 0..self.n {
                self.u[i] = self.cb_inv_diag[i] * self.rhs[i];
            }
        } else {
            DVectorViewMut::from_slice(&mut self.u, self.n).gemv(1.0, &self.cb_inv, &DVectorView::from_slice(&self.rhs, self.m), 0.0);
        }
        let mut saturated = false;
        for ((out, &ui), &l) in u.iter_mut().zip(self.u.iter()).zip(&self.limits) {
            saturated |= ui.abs() > l;
            *out = ui.clamp(-l, l);
        }
        // Adaptive laws (34) with leakage, dead zone, projection and freezing.
        let ssw = dot(&self.s, &self.sw);
        let a = &cfg.adaptation;
        let adapt = !(a.freeze_when_saturated && saturated) && s_norm >= a.dead_zone;
        let (mut da, mut db) = if adapt { (a.k1 * self.c_norm * ssw * h, a.k2 * self.c_norm * ssw) } else { (0.0, 0.0) };
        da -= a.leakage * alpha;
        db -= a.leakage * beta;
        let project = |val: f64, d: f64| -> f64 {
            if (val <= 0.0 && d < 0.0) || a.max.is_some_and(|m| val >= m && d > 0.0) {
                0.0
            } else {
                d
            }
        };
        zdot[..nx].copy_from_slice(&self.zdot_e);
        zdot[nx] = project(alpha, da);
        zdot[nx + 1] = project(beta, db);
        self.diag[..self.m].copy_from_slice(&self.s);
        self.diag[self.m] = gain;
        self.diag[self.m + 1] = h;
    }

    /// The smooth part at the hold point, with ζ = C z (m states; the other directions of z
    /// do not feed back, α̂ and β̂ enter only through K·sw(s), which is second order at s = 0):
    /// `δU = (CTB)⁻¹[−(μ + λ_sw + k) C T − C T A T⁻¹ T] δx − (CTB)⁻¹ (μ + λ_sw) k δζ`,
    /// `δζ̇ = C T δx` (sig(·)^γ dropped), with `λ_sw` the slope of `K sw(s)` at s = 0 for the
    /// initial estimates (bandwidth/Ts for `sampled`, K₀/ε for tanh and sat, K₀²/σ(0) for the
    /// paper's smoothing, 0 for sign).
    fn linear_law(&mut self, x_eq: &[f64], _reference: &ReferenceSample<'_>) -> LinearLaw {
        let (n, nx, m) = (self.n, 4 * self.n, self.m);
        let cfg = &self.cfg;
        let k0 = cfg.rho + self.c_norm * cfg.adaptation.beta0;
        let lam_sw = match cfg.switching {
            Switching::Sign => 0.0,
            Switching::Sampled { bandwidth } => bandwidth / self.ts.unwrap_or(f64::NAN),
            Switching::Tanh { epsilon } | Switching::Sat { epsilon } => k0 / epsilon,
            Switching::Paper { sigma_min, .. } => k0 * k0 / 1f64.max(sigma_min),
        };
        let a = crate::surface::drift_jacobian(&self.nominal, x_eq);
        let t = DMatrix::from_diagonal(&DVector::from_column_slice(&self.t_scale));
        let ct = &self.c_fjm * &t;
        let cta = &ct * &a;
        let gain = cfg.mu + lam_sw;
        let du_dx = &self.cb_inv * (&ct * (-(gain + cfg.k)) - cta);
        let du_dz = &self.cb_inv * (-(gain * cfg.k));
        debug_assert_eq!((du_dx.nrows(), du_dx.ncols(), ct.nrows()), (n, nx, m));
        LinearLaw { du_dx, du_dz, dzdot_dx: ct, dzdot_dz: DMatrix::zeros(m, m) }
    }

    fn diagnostic_names(&self) -> Vec<String> {
        let mut v: Vec<String> = (0..self.m).map(|i| format!("s_{i}")).collect();
        v.push("K".into());
        v.push("h".into());
        v
    }

    fn diagnostics(&self) -> &[f64] {
        &self.diag
    }

    fn layout(&self) -> SignalLayout {
        let nx = 4 * self.n;
        SignalLayout { sliding: 0..self.m, gain: Some(self.m), estimates: vec![(EstimateKind::Alpha, nx), (EstimateKind::Beta, nx + 1)] }
    }
}
