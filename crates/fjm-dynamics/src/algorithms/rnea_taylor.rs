//! Time derivatives of inverse dynamics along a joint trajectory: `τ`, `τ̇`, `τ̈` from the
//! trajectory's derivatives `q, q̇, q̈, q⃛, q⁗`, in one second-order Taylor-mode RNEA on `f64`.
//!
//! The body velocities are carried with their derivatives to the third, the body forces with
//! their first two (stored as derivatives, not Taylor coefficients: a product is
//! `(ab)' = a'b + ab'`, `(ab)'' = a''b + 2a'b' + ab''`). The structure that makes this cheaper
//! than dual numbers:
//!
//! - `S_i` and `I_i` are constant in body coordinates: `(I v)⁽ᵏ⁾ = I v⁽ᵏ⁾`, `τ⁽ᵏ⁾ = S_iᵀ f⁽ᵏ⁾`;
//! - the joint transform moves only through the joint, `d/dt ⁱX_λ = −v_J × ⁱX_λ` with
//!   `v_J = S_i q̇_i`: one transform per body (the f64 `jcalc`, one `sin`/`cos`) serves every
//!   order, and the derivative terms are cross products with the joint axis;
//! - RNEA's acceleration is `a_i = v̇_i + g_i` (the body-coordinate derivative of the body
//!   velocity plus gravity `g_i = ⁱX_0 (−a_g)`), and `g_i = [0; γ_i]` is a pure linear vector
//!   with `ġ_i = −v_i × g_i`: no accelerations are transformed, gravity's derivatives are two
//!   cross products;
//! - for the force pass, `d/dt (ⁱX_λᵀ f) = ⁱX_λᵀ (ḟ + v_J ×* f)`.
//!
//! ```text
//! forward  u_m = ⁱX_λ v_λ⁽ᵐ⁾,  T₀ = u₀,  T_{k+1} = T_k[u_m → u_{m+1}] − Σⱼ C(k,j) q⁽ʲ⁺¹⁾ S ×ₘ T_{k−j}
//!          v⁽ᵏ⁾ = T_k + S q⁽ᵏ⁺¹⁾                                   (k = 0…3)
//!          γ = E γ_λ,  γ̇ = −ω × γ,  γ̈ = −ω̇ × γ − ω × γ̇           (base: γ = −g)
//!          p⁽ᵏ⁾ = I v⁽ᵏ⁾,  f⁽ᵏ⁾ = p⁽ᵏ⁺¹⁾ + I [0; γ⁽ᵏ⁾] + Σⱼ C(k,j) v⁽ʲ⁾ ×* p⁽ᵏ⁻ʲ⁾   (k = 0…2)
//! backward τ⁽ᵏ⁾ = Sᵀ f⁽ᵏ⁾,  e = S ×* f⁽⁰⁾,  z⁽⁰⁾ = f⁽⁰⁾,  z⁽¹⁾ = f⁽¹⁾ + q̇ e,
//!          z⁽²⁾ = f⁽²⁾ + q̇ S ×* (f⁽¹⁾ + z⁽¹⁾) + q̈ e,   f_λ⁽ᵏ⁾ += ⁱX_λᵀ z⁽ᵏ⁾
//! ```
//!
//! Revolute and prismatic joints, any tree, and mimic joints (the map `q = G q_r + b` is
//! linear with constant `G`, so each derivative expands and projects like a velocity).
//!
//! The `S_i` operations are specialised once per body for the joint kind and axis (coordinate
//! axes are component shuffles; nothing adds a zero component). Cost on the 7-DOF Panda:
//! see benches/RESULTS.md. A structure-of-arrays layout (the three orders of each component
//! side by side) was measured too: 13 % more instructions than the per-order layout on the
//! generic x86-64 target (SSE2: the products of different orders do not vectorise and the
//! register copies grow), so the per-order layout stays.

use nalgebra::Vector3;

use super::{base_acceleration, check_len};
use crate::model::{Axis, Joint, Model};
use crate::spatial::{Force, Motion, RigidInertia, Transform};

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
    /// `v_i` and its derivatives to the third (nb).
    v: Vec<[Motion<f64>; 4]>,
    /// `γ_i`: the linear part of `ⁱX_0 (−a_g)`, gravity in body coordinates (nb).
    gamma: Vec<Vector3<f64>>,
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
            v: vec![[Motion::zero(); 4]; nb],
            gamma: vec![Vector3::zeros(); nb],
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

/// One body of the forward pass: `v` and its derivatives to the third, `γ`, and `f` with its
/// first two derivatives, from the parent's `v`, `γ` (`None`: the base, at rest, `γ = −g`).
#[inline(always)]
fn forward_body<K: JointKernel>(
    k: K,
    x: &Transform<f64>,
    d: &[f64; 5],
    parent: Option<&[Motion<f64>; 4]>,
    gamma_parent: &Vector3<f64>,
    inertia: &RigidInertia<f64>,
) -> ([Motion<f64>; 4], Vector3<f64>, ForceJet) {
    let (qd, qdd, q3) = (d[1], d[2], d[3]);
    let mut v = match parent {
        None => [Motion::zero(); 4],
        Some(vp) => {
            // T_k(y) = (X y)⁽ᵏ⁾ from u_m = X y⁽ᵐ⁾ (X held at t), Ẋ = −v_J × X, v_J⁽ʲ⁾ = S q⁽ʲ⁺¹⁾:
            // T_{k+1}(y) = T_k(ẏ) − Σ_j C(k, j) v_J⁽ʲ⁾ × T_{k−j}(y).
            let u = [x.apply_motion(&vp[0]), x.apply_motion(&vp[1]), x.apply_motion(&vp[2]), x.apply_motion(&vp[3])];
            let t1 = |m: usize| {
                let mut t = u[m + 1];
                k.add_s_cross_motion(&mut t, &u[m], -qd);
                t
            };
            let (t1_0, t1_1, t1_2) = (t1(0), t1(1), t1(2));
            let mut t2_0 = t1_1;
            k.add_s_cross_motion(&mut t2_0, &t1_0, -qd);
            k.add_s_cross_motion(&mut t2_0, &u[0], -qdd);
            let mut t2_1 = t1_2;
            k.add_s_cross_motion(&mut t2_1, &t1_1, -qd);
            k.add_s_cross_motion(&mut t2_1, &u[1], -qdd);
            let mut t3 = t2_1;
            k.add_s_cross_motion(&mut t3, &t2_0, -qd);
            k.add_s_cross_motion(&mut t3, &t1_0, -2.0 * qdd);
            k.add_s_cross_motion(&mut t3, &u[0], -q3);
            [u[0], t1_0, t2_0, t3]
        }
    };
    // v⁽ᵏ⁾ += S q⁽ᵏ⁺¹⁾
    for (vk, &s) in v.iter_mut().zip(&d[1..]) {
        k.add_s(vk, s);
    }
    // Gravity g_i = ⁱX_0 (−a_g) = [0; γ] is a pure linear vector: γ = E γ_λ, and since −a_g is
    // constant, ġ = −v × g: γ̇ = −ω × γ, γ̈ = −ω̇ × γ − ω × γ̇.
    let gamma = x.e * gamma_parent;
    let g1 = -v[0].w.cross(&gamma);
    let g2 = -(v[1].w.cross(&gamma) + v[0].w.cross(&g1));
    // RNEA's a = v̇ + g, so with p⁽ᵏ⁾ = I v⁽ᵏ⁾: I a⁽ᵏ⁾ = p⁽ᵏ⁺¹⁾ + I [0; γ⁽ᵏ⁾] = p⁽ᵏ⁺¹⁾ + [h × γ⁽ᵏ⁾; m γ⁽ᵏ⁾];
    // f = I a + v ×* I v, differentiated twice.
    let p = [inertia.mul_motion(&v[0]), inertia.mul_motion(&v[1]), inertia.mul_motion(&v[2]), inertia.mul_motion(&v[3])];
    let ig = |g: &Vector3<f64>| Force { n: inertia.h.cross(g), f: g * inertia.m };
    let f0 = p[1] + ig(&gamma) + v[0].cross_force(&p[0]);
    let f1 = p[2] + ig(&g1) + v[1].cross_force(&p[0]) + v[0].cross_force(&p[1]);
    let f2 = p[3] + ig(&g2) + v[2].cross_force(&p[0]) + v[1].cross_force(&p[1]).scale(2.0) + v[0].cross_force(&p[2]);
    (v, gamma, [f0, f1, f2])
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
    let gamma_base = base_acceleration(model).v;
    let (parent, inertia, joint, x_tree) = (&model.parent[..nb], &model.inertia[..nb], &model.joint[..nb], &model.x_tree[..nb]);
    let (xup, v, gamma, f) = (&mut ws.xup[..nb], &mut ws.v[..nb], &mut ws.gamma[..nb], &mut ws.f[..nb]);
    let (q, tau) = (&q[..nb], &mut tau[..nb]);
    for i in 0..nb {
        xup[i] = joint[i].jcalc(&x_tree[i], q[i][0]);
    }
    for i in 0..nb {
        let (vp, gp) = match parent[i] {
            None => (None, &gamma_base),
            Some(p) => {
                assert!(p < i);
                (Some(&v[p]), &gamma[p])
            }
        };
        let (vi, gi, fi) = with_kernel!(&joint[i], k => forward_body(k, &xup[i], &q[i], vp, gp, &inertia[i]));
        v[i] = vi;
        gamma[i] = gi;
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
