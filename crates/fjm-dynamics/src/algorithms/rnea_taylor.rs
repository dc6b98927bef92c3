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
//!
//! The `S_i` operations are specialised once per body for the joint kind and axis (coordinate
//! axes are component shuffles; nothing adds a zero component). Cost on the 7-DOF Panda:
//! ≈ 15 000 instructions, 3.3× one f64 RNEA and half the dual-number RNEA (benches/RESULTS.md).
//! A structure-of-arrays layout (the three orders of each component side by side) was measured
//! too: 13 % more instructions on the generic x86-64 target (SSE2: the products of different
//! orders do not vectorise and the register copies grow), so the per-order layout stays.

use nalgebra::Vector3;

use super::{base_acceleration, check_len};
use crate::model::{Axis, Joint, Model};
use crate::spatial::{Force, Motion, RigidInertia, Transform};

/// A motion vector and its first two time derivatives.
type MotionJet = [Motion<f64>; 3];
/// A force vector and its first two time derivatives.
type ForceJet = [Force<f64>; 3];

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

/// A joint axis: the coordinate axes as types (their products are component shuffles, and the
/// zero components are never added), any other unit vector at run time.
trait AxisKernel: Copy {
    /// `acc += s (a × u)`.
    fn add_cross(self, acc: &mut Vector3<f64>, u: &Vector3<f64>, s: f64);
    /// `acc += s a`.
    fn add_scaled(self, acc: &mut Vector3<f64>, s: f64);
}

#[derive(Clone, Copy)]
struct AxisX;
#[derive(Clone, Copy)]
struct AxisY;
#[derive(Clone, Copy)]
struct AxisZ;
#[derive(Clone, Copy)]
struct AxisGeneral(Vector3<f64>);

impl AxisKernel for AxisX {
    #[inline(always)]
    fn add_cross(self, acc: &mut Vector3<f64>, u: &Vector3<f64>, s: f64) {
        acc.y -= u.z * s;
        acc.z += u.y * s;
    }
    #[inline(always)]
    fn add_scaled(self, acc: &mut Vector3<f64>, s: f64) {
        acc.x += s;
    }
}

impl AxisKernel for AxisY {
    #[inline(always)]
    fn add_cross(self, acc: &mut Vector3<f64>, u: &Vector3<f64>, s: f64) {
        acc.x += u.z * s;
        acc.z -= u.x * s;
    }
    #[inline(always)]
    fn add_scaled(self, acc: &mut Vector3<f64>, s: f64) {
        acc.y += s;
    }
}

impl AxisKernel for AxisZ {
    #[inline(always)]
    fn add_cross(self, acc: &mut Vector3<f64>, u: &Vector3<f64>, s: f64) {
        acc.x -= u.y * s;
        acc.y += u.x * s;
    }
    #[inline(always)]
    fn add_scaled(self, acc: &mut Vector3<f64>, s: f64) {
        acc.z += s;
    }
}

impl AxisKernel for AxisGeneral {
    #[inline(always)]
    fn add_cross(self, acc: &mut Vector3<f64>, u: &Vector3<f64>, s: f64) {
        *acc += self.0.cross(u) * s;
    }
    #[inline(always)]
    fn add_scaled(self, acc: &mut Vector3<f64>, s: f64) {
        *acc += self.0 * s;
    }
}

/// The `S_i` operations of one joint kind and axis.
trait JointKernel: Copy {
    /// `m += S x`.
    fn add_s(self, m: &mut Motion<f64>, x: f64);
    /// `acc += x (S ×ₘ m)` (and `m ×ₘ S x = −x (S ×ₘ m)`).
    fn add_s_cross_motion(self, acc: &mut Motion<f64>, m: &Motion<f64>, x: f64);
    /// `acc += x (S ×* f)`.
    fn add_s_cross_force(self, acc: &mut Force<f64>, f: &Force<f64>, x: f64);
}

/// `S = [a; 0]`.
#[derive(Clone, Copy)]
struct Revolute<A>(A);
/// `S = [0; a]`.
#[derive(Clone, Copy)]
struct Prismatic<A>(A);

impl<A: AxisKernel> JointKernel for Revolute<A> {
    #[inline(always)]
    fn add_s(self, m: &mut Motion<f64>, x: f64) {
        self.0.add_scaled(&mut m.w, x);
    }
    #[inline(always)]
    fn add_s_cross_motion(self, acc: &mut Motion<f64>, m: &Motion<f64>, x: f64) {
        // [a; 0] ×ₘ [ω; v] = [a × ω; a × v]
        self.0.add_cross(&mut acc.w, &m.w, x);
        self.0.add_cross(&mut acc.v, &m.v, x);
    }
    #[inline(always)]
    fn add_s_cross_force(self, acc: &mut Force<f64>, f: &Force<f64>, x: f64) {
        // [a; 0] ×* [n; f] = [a × n; a × f]
        self.0.add_cross(&mut acc.n, &f.n, x);
        self.0.add_cross(&mut acc.f, &f.f, x);
    }
}

impl<A: AxisKernel> JointKernel for Prismatic<A> {
    #[inline(always)]
    fn add_s(self, m: &mut Motion<f64>, x: f64) {
        self.0.add_scaled(&mut m.v, x);
    }
    #[inline(always)]
    fn add_s_cross_motion(self, acc: &mut Motion<f64>, m: &Motion<f64>, x: f64) {
        // [0; a] ×ₘ [ω; v] = [0; a × ω]
        self.0.add_cross(&mut acc.v, &m.w, x);
    }
    #[inline(always)]
    fn add_s_cross_force(self, acc: &mut Force<f64>, f: &Force<f64>, x: f64) {
        // [0; a] ×* [n; f] = [a × f; 0]
        self.0.add_cross(&mut acc.n, &f.f, x);
    }
}

/// Runs `$body` with `$k` bound to the kernel of `$joint` (one instantiation per joint kind
/// and axis: the branch is taken once per body, not once per operation).
macro_rules! with_kernel {
    ($joint:expr, $k:ident => $body:expr) => {
        match $joint {
            Joint::Revolute(Axis::X) => {
                let $k = Revolute(AxisX);
                $body
            }
            Joint::Revolute(Axis::Y) => {
                let $k = Revolute(AxisY);
                $body
            }
            Joint::Revolute(Axis::Z) => {
                let $k = Revolute(AxisZ);
                $body
            }
            Joint::Revolute(Axis::General(a)) => {
                let $k = Revolute(AxisGeneral(*a));
                $body
            }
            Joint::Prismatic(Axis::X) => {
                let $k = Prismatic(AxisX);
                $body
            }
            Joint::Prismatic(Axis::Y) => {
                let $k = Prismatic(AxisY);
                $body
            }
            Joint::Prismatic(Axis::Z) => {
                let $k = Prismatic(AxisZ);
                $body
            }
            Joint::Prismatic(Axis::General(a)) => {
                let $k = Prismatic(AxisGeneral(*a));
                $body
            }
        }
    };
}

/// `X y` and its two time derivatives from `u = [X y, X ẏ, X ÿ]`, with `Ẋ = −(S q̇) × X`.
#[inline(always)]
fn transported<K: JointKernel>(k: K, qd: f64, qdd: f64, u: [Motion<f64>; 3]) -> [Motion<f64>; 3] {
    let mut y1 = u[1];
    k.add_s_cross_motion(&mut y1, &u[0], -qd);
    let mut y2 = u[2];
    k.add_s_cross_motion(&mut y2, &(u[1] + y1), -qd);
    k.add_s_cross_motion(&mut y2, &u[0], -qdd);
    [u[0], y1, y2]
}

/// One body of the forward pass: `v, a, f` and their derivatives from the parent's (`None`:
/// the base, at rest, with the constant `−a_g`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn forward_body<K: JointKernel>(
    k: K,
    x: &Transform<f64>,
    d: &[f64; 5],
    parent: Option<(&MotionJet, &MotionJet)>,
    a_grav: &Motion<f64>,
    inertia: &RigidInertia<f64>,
) -> (MotionJet, MotionJet, ForceJet) {
    let (qd, qdd, q3, q4) = (d[1], d[2], d[3], d[4]);
    let zero = Motion::zero();
    let (mut v, mut a) = match parent {
        None => ([zero; 3], transported(k, qd, qdd, [x.apply_motion(a_grav), zero, zero])),
        Some((vp, ap)) => (
            transported(k, qd, qdd, [x.apply_motion(&vp[0]), x.apply_motion(&vp[1]), x.apply_motion(&vp[2])]),
            transported(k, qd, qdd, [x.apply_motion(&ap[0]), x.apply_motion(&ap[1]), x.apply_motion(&ap[2])]),
        ),
    };
    // v⁽ᵏ⁾ += S q⁽ᵏ⁺¹⁾
    k.add_s(&mut v[0], qd);
    k.add_s(&mut v[1], qdd);
    k.add_s(&mut v[2], q3);
    // a = X a_λ + S q̈ + v ×ₘ S q̇, differentiated twice (v ×ₘ S x = −x S ×ₘ v).
    k.add_s(&mut a[0], qdd);
    k.add_s(&mut a[1], q3);
    k.add_s(&mut a[2], q4);
    k.add_s_cross_motion(&mut a[0], &v[0], -qd);
    k.add_s_cross_motion(&mut a[1], &v[1], -qd);
    k.add_s_cross_motion(&mut a[1], &v[0], -qdd);
    k.add_s_cross_motion(&mut a[2], &v[2], -qd);
    k.add_s_cross_motion(&mut a[2], &v[1], -2.0 * qdd);
    k.add_s_cross_motion(&mut a[2], &v[0], -q3);
    // f = I a + v ×* I v
    let (h0, h1, h2) = (inertia.mul_motion(&v[0]), inertia.mul_motion(&v[1]), inertia.mul_motion(&v[2]));
    let f0 = inertia.mul_motion(&a[0]) + v[0].cross_force(&h0);
    let f1 = inertia.mul_motion(&a[1]) + v[1].cross_force(&h0) + v[0].cross_force(&h1);
    let f2 = inertia.mul_motion(&a[2]) + v[2].cross_force(&h0) + v[1].cross_force(&h1).scale(2.0) + v[0].cross_force(&h2);
    (v, a, [f0, f1, f2])
}

/// One body of the backward pass: its force and derivatives in the parent's coordinates,
/// `(Xᵀ f)⁽ᵏ⁾ = Xᵀ z⁽ᵏ⁾`.
#[inline(always)]
fn to_parent<K: JointKernel>(k: K, x: &Transform<f64>, d: &[f64; 5], f: &[Force<f64>; 3]) -> [Force<f64>; 3] {
    let (qd, qdd) = (d[1], d[2]);
    // d/dt (Xᵀ f) = Xᵀ (ḟ + S q̇ ×* f)
    let mut z1 = f[1];
    k.add_s_cross_force(&mut z1, &f[0], qd);
    let mut z2 = f[2];
    k.add_s_cross_force(&mut z2, &(f[1] + z1), qd);
    k.add_s_cross_force(&mut z2, &f[0], qdd);
    [x.tr_apply_force(&f[0]), x.tr_apply_force(&z1), x.tr_apply_force(&z2)]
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
    for i in 0..nb {
        let parent = parent[i].map(|p| {
            assert!(p < i);
            (&v[p], &a[p])
        });
        let (vi, ai, fi) = with_kernel!(&joint[i], k => forward_body(k, &xup[i], &q[i], parent, &a_grav, &inertia[i]));
        v[i] = vi;
        a[i] = ai;
        f[i] = fi;
    }
    for i in (0..nb).rev() {
        let (j, fi) = (&joint[i], f[i]);
        // τ⁽ᵏ⁾ = Sᵀ f⁽ᵏ⁾
        tau[i] = [j.s_dot(&fi[0]), j.s_dot(&fi[1]), j.s_dot(&fi[2])];
        if let Some(p) = parent[i] {
            assert!(p < i);
            let fp = with_kernel!(j, k => to_parent(k, &xup[i], &q[i], &fi));
            for k in 0..3 {
                f[p][k] += fp[k];
            }
        }
    }
}
