//! Recursive Newton–Euler algorithm (RBDA table 5.1): inverse dynamics.

use nalgebra::RealField;

use super::{base_acceleration, check_len};
use crate::model::Model;
use crate::spatial::Motion;
use crate::workspace::Workspace;

/// Inverse dynamics `τ = D(q) q̈ + C(q, q̇) q̇ + g(q)`. Does not allocate.
///
/// # Panics
/// If a slice length differs from `nv` or the workspace belongs to another model size.
pub(crate) fn rnea_tree<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], qd: &[T], qdd: &[T], tau: &mut [T]) {
    ws.check_tree(model);
    let nb = model.nb;
    check_len("q", q, nb);
    check_len("qd", qd, nb);
    check_len("qdd", qdd, nb);
    check_len("tau", tau, nb);
    let a_grav = base_acceleration(model);
    // Slices of length nb: the indices below need no bounds checks (parent(i) < i).
    let (parent, inertia, joint, x_tree) = (&model.parent[..nb], &model.inertia[..nb], &model.joint[..nb], &model.x_tree[..nb]);
    let (xup, v, a, f) = (&mut ws.xup[..nb], &mut ws.v[..nb], &mut ws.a[..nb], &mut ws.f[..nb]);
    let (q, qd, qdd, tau) = (&q[..nb], &qd[..nb], &qdd[..nb], &mut tau[..nb]);
    // The joint transforms first: independent of each other, they overlap in the pipeline.
    for i in 0..nb {
        xup[i] = joint[i].jcalc(&x_tree[i], q[i]);
    }
    // A parent that is the previous body (a chain) hands v, a and f over in registers, as in
    // aba.rs: no store-then-reload through the slices (same values, same order).
    let (mut v_prev, mut a_prev) = (Motion::zero(), Motion::zero());
    for i in 0..nb {
        let ji = &joint[i];
        let x = xup[i];
        // v_J = S_i q̇_i
        let vj = ji.s_scale(qd[i]);
        let (vi, ai) = match parent[i] {
            // a_i = ⁱX_0 (−a_g) + S_i q̈_i
            None => (vj, x.apply_motion(&a_grav) + ji.s_scale(qdd[i])),
            Some(p) => {
                assert!(p < i);
                let (vp, ap) = if p + 1 == i { (v_prev, a_prev) } else { (v[p], a[p]) };
                // v_i = ⁱX_λ v_λ + v_J
                let vi = x.apply_motion(&vp) + vj;
                // a_i = ⁱX_λ a_λ + S_i q̈_i + v_i ×ₘ v_J
                (vi, x.apply_motion(&ap) + ji.s_scale(qdd[i]) + ji.cross_s(&vi, qd[i]))
            }
        };
        (v_prev, a_prev) = (vi, ai);
        v[i] = vi;
        a[i] = ai;
        let inertia = &inertia[i];
        // f_i = I_i a_i + v_i ×* I_i v_i
        f[i] = inertia.mul_motion(&ai) + vi.cross_force(&inertia.mul_motion(&vi));
    }
    let mut carry = None;
    for i in (0..nb).rev() {
        // τ_i = S_iᵀ f_i
        let fi = match carry.take() {
            None => f[i],
            Some(fc) => f[i] + fc,
        };
        tau[i] = joint[i].s_dot(&fi);
        if let Some(p) = parent[i] {
            assert!(p < i);
            // f_λ += ⁱX_λᵀ f_i
            let fp = xup[i].tr_apply_force(&fi);
            if p + 1 == i {
                carry = Some(fp);
            } else {
                f[p] += fp;
            }
        }
    }
}

/// Generalized gravity `g(q) = rnea(q, 0, 0)`, without the velocity terms. Does not allocate.
///
/// # Panics
/// As [`rnea`].
pub(crate) fn gravity_tree<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], g: &mut [T]) {
    ws.check_tree(model);
    let nb = model.nb;
    check_len("q", q, nb);
    check_len("g", g, nb);
    let a_grav = base_acceleration(model);
    // The joint transforms first: independent of each other, they overlap in the pipeline.
    for i in 0..nb {
        ws.xup[i] = model.jcalc(i, q[i]);
    }
    for i in 0..nb {
        let a_parent = match model.parent[i] {
            None => a_grav,
            Some(p) => ws.a[p],
        };
        // a_i = ⁱX_λ a_λ;  f_i = I_i a_i
        ws.a[i] = ws.xup[i].apply_motion(&a_parent);
        ws.v[i] = Motion::zero();
        ws.f[i] = model.inertia[i].mul_motion(&ws.a[i]);
    }
    for i in (0..nb).rev() {
        g[i] = model.s_dot(i, &ws.f[i]);
        if let Some(p) = model.parent[i] {
            let fp = ws.xup[i].tr_apply_force(&ws.f[i]);
            ws.f[p] += fp;
        }
    }
}

/// Bias forces `C(q, q̇) q̇ + g(q) = rnea(q, q̇, 0)`. Does not allocate.
///
/// # Panics
/// As [`rnea`].
pub(crate) fn bias_tree<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], qd: &[T], out: &mut [T]) {
    ws.check_tree(model);
    let nb = model.nb;
    check_len("qd", qd, nb);
    check_len("q", q, nb);
    check_len("out", out, nb);
    let a_grav = base_acceleration(model);
    // The joint transforms first: independent of each other, they overlap in the pipeline.
    for i in 0..nb {
        ws.xup[i] = model.jcalc(i, q[i]);
    }
    for i in 0..nb {
        let vj = model.s_scale(i, qd[i]);
        match model.parent[i] {
            None => {
                ws.v[i] = vj;
                ws.a[i] = ws.xup[i].apply_motion(&a_grav);
            }
            Some(p) => {
                ws.v[i] = ws.xup[i].apply_motion(&ws.v[p]) + vj;
                // a_i = ⁱX_λ a_λ + v_i ×ₘ v_J   (q̈ = 0)
                ws.a[i] = ws.xup[i].apply_motion(&ws.a[p]) + model.cross_s(i, &ws.v[i], qd[i]);
            }
        }
        let inertia = &model.inertia[i];
        ws.f[i] = inertia.mul_motion(&ws.a[i]) + ws.v[i].cross_force(&inertia.mul_motion(&ws.v[i]));
    }
    for i in (0..nb).rev() {
        out[i] = model.s_dot(i, &ws.f[i]);
        if let Some(p) = model.parent[i] {
            let fp = ws.xup[i].tr_apply_force(&ws.f[i]);
            ws.f[p] += fp;
        }
    }
}
