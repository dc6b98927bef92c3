//! Time derivatives of inverse dynamics along a joint trajectory: `τ`, `τ̇`, `τ̈` from the
//! trajectory's derivatives `q, q̇, q̈, q⃛, q⁗`, in one second-order Taylor-mode RNEA on `f64`.
//!
//! Every body quantity of the RNEA is carried with its first two time derivatives (stored as
//! derivatives, not Taylor coefficients: a product is `(ab)' = a'b + ab'`,
//! `(ab)'' = a''b + 2a'b' + ab''`). The structure that makes this cheaper than dual numbers:
//!
//! - `S_i` and `I_i` are constant in body coordinates, so `(I v)^(k) = I v^(k)`, `τ^(k) = S_iᵀ f^(k)`;
//! - the joint transform moves only through the joint, `d/dt ⁱX_λ = −v_J × ⁱX_λ` with
//!   `v_J = S_i q̇_i`: one transform per body (the f64 `jcalc`, one `sin`/`cos`) carries all
//!   three orders, and the derivative terms are cross products with the joint axis;
//! - for the force pass, `d/dt (ⁱX_λᵀ f) = ⁱX_λᵀ (ḟ + v_J ×* f)`.
//!
//! ```text
//! forward  (u = ⁱX_λ y_λ, e = S ×ₘ u⁽⁰⁾)
//!     (X y)⁽⁰⁾ = u⁽⁰⁾,  (X y)⁽¹⁾ = u⁽¹⁾ − q̇ e,  (X y)⁽²⁾ = u⁽²⁾ − q̇ S ×ₘ (u⁽¹⁾ + (X y)⁽¹⁾) − q̈ e
//!     v⁽ᵏ⁾ = (X v_λ)⁽ᵏ⁾ + S q⁽ᵏ⁺¹⁾
//!     a⁽ᵏ⁾ = (X a_λ)⁽ᵏ⁾ + S q⁽ᵏ⁺²⁾ + Σⱼ C(k,j) v⁽ᵏ⁻ʲ⁾ ×ₘ S q⁽ʲ⁺¹⁾
//!     f⁽ᵏ⁾ = I a⁽ᵏ⁾ + Σⱼ C(k,j) v⁽ʲ⁾ ×* I v⁽ᵏ⁻ʲ⁾
//! backward (z = the child's force in its own coordinates, e = S ×* f⁽⁰⁾)
//!     τ⁽ᵏ⁾ = Sᵀ f⁽ᵏ⁾,   z⁽¹⁾ = f⁽¹⁾ + q̇ e,   z⁽²⁾ = f⁽²⁾ + q̇ S ×* (f⁽¹⁾ + z⁽¹⁾) + q̈ e,
//!     f_λ⁽ᵏ⁾ += ⁱX_λᵀ z⁽ᵏ⁾
//! ```
//!
//! Revolute and prismatic joints, any tree, and mimic joints (the map `q = G q_r + b` is
//! linear with constant `G`, so each derivative expands and projects like a velocity).

use nalgebra::Vector3;

use super::{base_acceleration, check_len};
use crate::model::{Axis, Joint, Model};
use crate::spatial::{Force, Motion, Transform};

/// Buffers of [`rnea_time_derivatives`], sized once for a model; nothing allocates after.
#[derive(Clone, Debug)]
pub struct TaylorWorkspace {
    nb: usize,
    nv: usize,
    mimic: bool,
    /// `ⁱX_λ(i)` (nb).
    xup: Vec<Transform<f64>>,
    /// `v_i, v̇_i, v̈_i` (nb).
    v: Vec<[Motion<f64>; 3]>,
    /// `a_i, ȧ_i, ä_i` (nb).
    a: Vec<[Motion<f64>; 3]>,
    /// `f_i, ḟ_i, f̈_i` (nb).
    f: Vec<[Force<f64>; 3]>,
    /// Full-coordinate trajectory derivatives and torques (nb) of a model with mimic joints.
    q_full: Vec<[f64; 5]>,
    tau_full: Vec<[f64; 3]>,
}

impl TaylorWorkspace {
    /// Buffers for `model`.
    pub fn new(model: &Model<f64>) -> Self {
        let nb = model.nb();
        let mimic = model.coupling().is_some();
        let full = if mimic { nb } else { 0 };
        Self {
            nb,
            nv: model.nv(),
            mimic,
            xup: vec![Transform::identity(); nb],
            v: vec![[Motion::zero(); 3]; nb],
            a: vec![[Motion::zero(); 3]; nb],
            f: vec![[Force::zero(); 3]; nb],
            q_full: vec![[0.0; 5]; full],
            tau_full: vec![[0.0; 3]; full],
        }
    }

    /// # Panics
    /// If the workspace was not built for a model of this size.
    fn check(&self, model: &Model<f64>) {
        assert!(
            self.nb == model.nb() && self.nv == model.nv() && self.mimic == model.coupling().is_some(),
            "Taylor workspace sized for nb = {}, nv = {}, model has nb = {}, nv = {}",
            self.nb,
            self.nv,
            model.nb(),
            model.nv()
        );
    }
}

/// Inverse dynamics and its first two time derivatives along a trajectory.
///
/// `q[k] = [q_k, q̇_k, q̈_k, q⃛_k, q⁗_k]` are the derivatives 0 to 4 of coordinate `k` at one
/// instant; writes `tau[k] = [τ_k, τ̇_k, τ̈_k]` with `τ = D(q) q̈ + C(q, q̇) q̇ + g(q)` (reduced,
/// `Gᵀ τ`, with mimic joints, as [`rnea`](crate::rnea)). Equal to the RNEA on second-order dual
/// numbers seeded `(q, q̇, q̈)`, `(q̇, q̈, q⃛)`, `(q̈, q⃛, q⁗)` up to rounding, at a fraction of its
/// cost. Does not allocate.
///
/// # Panics
/// If `q` or `tau` is not `nv` long or the workspace belongs to another model size.
pub fn rnea_time_derivatives(model: &Model<f64>, ws: &mut TaylorWorkspace, q: &[[f64; 5]], tau: &mut [[f64; 3]]) {
    ws.check(model);
    let nv = model.nv();
    check_len("q", q, nv);
    check_len("tau", tau, nv);
    let Some(c) = model.coupling() else { return rnea_taylor_tree(model, ws, q, tau) };
    // q = G q_r + b: every derivative scales by m_i, the offset enters the position only.
    let (mut q_full, mut tau_full) = (core::mem::take(&mut ws.q_full), core::mem::take(&mut ws.tau_full));
    for (i, qi) in q_full.iter_mut().enumerate() {
        let m = c.multiplier[i];
        *qi = q[c.dof[i]].map(|x| m * x);
        qi[0] += c.offset[i];
    }
    rnea_taylor_tree(model, ws, &q_full, &mut tau_full);
    // τ_r = Gᵀ τ, order by order.
    tau.fill([0.0; 3]);
    for (i, ti) in tau_full.iter().enumerate() {
        let (m, t) = (c.multiplier[i], &mut tau[c.dof[i]]);
        for k in 0..3 {
            t[k] += m * ti[k];
        }
    }
    ws.q_full = q_full;
    ws.tau_full = tau_full;
}

/// `a × u` for a joint axis (a component shuffle for the coordinate axes).
#[inline(always)]
fn axis_cross(a: &Axis<f64>, u: &Vector3<f64>) -> Vector3<f64> {
    match a {
        Axis::X => Vector3::new(0.0, -u.z, u.y),
        Axis::Y => Vector3::new(u.z, 0.0, -u.x),
        Axis::Z => Vector3::new(-u.y, u.x, 0.0),
        Axis::General(a) => a.cross(u),
    }
}

/// `S ×ₘ m`: `[a × ω; a × v]` (revolute) or `[0; a × ω]` (prismatic).
#[inline(always)]
fn s_cross_motion(j: &Joint<f64>, m: &Motion<f64>) -> Motion<f64> {
    match j {
        Joint::Revolute(a) => Motion { w: axis_cross(a, &m.w), v: axis_cross(a, &m.v) },
        Joint::Prismatic(a) => Motion { w: Vector3::zeros(), v: axis_cross(a, &m.w) },
    }
}

/// `S ×* f`: `[a × n; a × f]` (revolute) or `[a × f; 0]` (prismatic).
#[inline(always)]
fn s_cross_force(j: &Joint<f64>, f: &Force<f64>) -> Force<f64> {
    match j {
        Joint::Revolute(a) => Force { n: axis_cross(a, &f.n), f: axis_cross(a, &f.f) },
        Joint::Prismatic(a) => Force { n: axis_cross(a, &f.f), f: Vector3::zeros() },
    }
}

/// `X y` and its two time derivatives from `u = [X y, X ẏ, X ÿ]`, with `Ẋ = −(S q̇) × X`.
#[inline(always)]
fn transported(j: &Joint<f64>, qd: f64, qdd: f64, u: [Motion<f64>; 3]) -> [Motion<f64>; 3] {
    let e = s_cross_motion(j, &u[0]);
    let y1 = u[1] - e.scale(qd);
    let y2 = u[2] - s_cross_motion(j, &(u[1] + y1)).scale(qd) - e.scale(qdd);
    [u[0], y1, y2]
}

fn rnea_taylor_tree(model: &Model<f64>, ws: &mut TaylorWorkspace, q: &[[f64; 5]], tau: &mut [[f64; 3]]) {
    let nb = model.nb;
    check_len("q", q, nb);
    check_len("tau", tau, nb);
    let a_grav = base_acceleration(model);
    let (parent, inertia, joint, x_tree) = (&model.parent[..nb], &model.inertia[..nb], &model.joint[..nb], &model.x_tree[..nb]);
    let (xup, v, a, f) = (&mut ws.xup[..nb], &mut ws.v[..nb], &mut ws.a[..nb], &mut ws.f[..nb]);
    let (q, tau) = (&q[..nb], &mut tau[..nb]);
    for i in 0..nb {
        xup[i] = joint[i].jcalc(&x_tree[i], q[i][0]);
    }
    let zero = Motion::zero();
    for i in 0..nb {
        let (j, x, d) = (&joint[i], &xup[i], &q[i]);
        let (qd, qdd, q3) = (d[1], d[2], d[3]);
        let (vi, ai) = match parent[i] {
            // The base is at rest; −a_g is constant.
            None => ([j.s_scale(qd), j.s_scale(qdd), j.s_scale(q3)], transported(j, qd, qdd, [x.apply_motion(&a_grav), zero, zero])),
            Some(p) => {
                assert!(p < i);
                let (vp, ap) = (&v[p], &a[p]);
                let uv = transported(j, qd, qdd, [x.apply_motion(&vp[0]), x.apply_motion(&vp[1]), x.apply_motion(&vp[2])]);
                let ua = transported(j, qd, qdd, [x.apply_motion(&ap[0]), x.apply_motion(&ap[1]), x.apply_motion(&ap[2])]);
                ([uv[0] + j.s_scale(qd), uv[1] + j.s_scale(qdd), uv[2] + j.s_scale(q3)], ua)
            }
        };
        // a = X a_λ + S q̈ + v ×ₘ S q̇, differentiated twice (cross_s(m, x) = m ×ₘ S x).
        let a0 = ai[0] + j.s_scale(qdd) + j.cross_s(&vi[0], qd);
        let a1 = ai[1] + j.s_scale(q3) + j.cross_s(&vi[1], qd) + j.cross_s(&vi[0], qdd);
        let a2 = ai[2] + j.s_scale(d[4]) + j.cross_s(&vi[2], qd) + j.cross_s(&vi[1], 2.0 * qdd) + j.cross_s(&vi[0], q3);
        let ii = &inertia[i];
        let (h0, h1, h2) = (ii.mul_motion(&vi[0]), ii.mul_motion(&vi[1]), ii.mul_motion(&vi[2]));
        let f0 = ii.mul_motion(&a0) + vi[0].cross_force(&h0);
        let f1 = ii.mul_motion(&a1) + vi[1].cross_force(&h0) + vi[0].cross_force(&h1);
        let f2 = ii.mul_motion(&a2) + vi[2].cross_force(&h0) + vi[1].cross_force(&h1).scale(2.0) + vi[0].cross_force(&h2);
        v[i] = vi;
        a[i] = [a0, a1, a2];
        f[i] = [f0, f1, f2];
    }
    for i in (0..nb).rev() {
        let (j, fi) = (&joint[i], f[i]);
        tau[i] = [j.s_dot(&fi[0]), j.s_dot(&fi[1]), j.s_dot(&fi[2])];
        if let Some(p) = parent[i] {
            assert!(p < i);
            let (qd, qdd) = (q[i][1], q[i][2]);
            // d/dt (Xᵀ f) = Xᵀ (ḟ + S q̇ ×* f)
            let e = s_cross_force(j, &fi[0]);
            let z1 = fi[1] + e.scale(qd);
            let z2 = fi[2] + s_cross_force(j, &(fi[1] + z1)).scale(qd) + e.scale(qdd);
            let x = &xup[i];
            let fp = &mut f[p];
            fp[0] += x.tr_apply_force(&fi[0]);
            fp[1] += x.tr_apply_force(&z1);
            fp[2] += x.tr_apply_force(&z2);
        }
    }
}
