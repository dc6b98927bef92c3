//! Articulated-body algorithm (RBDA table 7.1): forward dynamics in O(n).

use nalgebra::RealField;

use super::{base_acceleration, check_len};
use crate::model::Model;
use crate::spatial::{ArticulatedInertia, Force, Motion};
use crate::workspace::Workspace;

/// Forward dynamics `q̈ = D(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))`. Does not allocate.
///
/// # Panics
/// If a slice length differs from `nv` or the workspace belongs to another model size.
pub(crate) fn aba_tree<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], qd: &[T], tau: &[T], qdd: &mut [T]) {
    ws.check_tree(model);
    let nb = model.nb;
    check_len("q", q, nb);
    check_len("qd", qd, nb);
    check_len("tau", tau, nb);
    check_len("qdd", qdd, nb);
    // Slices of length nb: the indices below need no bounds checks (parent(i) < i).
    let (parent, inertia, joint, x_tree) = (&model.parent[..nb], &model.inertia[..nb], &model.joint[..nb], &model.x_tree[..nb]);
    let (xup, v, c, a) = (&mut ws.xup[..nb], &mut ws.v[..nb], &mut ws.c[..nb], &mut ws.a[..nb]);
    let (ias, pas, us, ds, uus) = (&mut ws.ia[..nb], &mut ws.pa[..nb], &mut ws.u[..nb], &mut ws.d[..nb], &mut ws.uu[..nb]);
    let (q, qd, tau, qdd) = (&q[..nb], &qd[..nb], &tau[..nb], &mut qdd[..nb]);
    // Pass 1: velocities, velocity products, rigid inertias and bias forces.
    // The joint transforms first: independent of each other, they overlap in the pipeline.
    for i in 0..nb {
        xup[i] = joint[i].jcalc(&x_tree[i], q[i]);
    }
    // The value a child needs from its parent is carried in registers when the parent is the
    // previous body (a chain): reading it back from the slice right after it was stored costs
    // a failed store-to-load forwarding whenever the compiler splits the store and the load
    // into different vector widths (it does with AVX). Same values, same order of operations.
    let mut v_prev = Motion::zero();
    for i in 0..nb {
        let ji = &joint[i];
        let x = xup[i];
        let vj = ji.s_scale(qd[i]);
        let (vi, ci) = match parent[i] {
            None => {
                // The children's parts of U_i collect here (pass 2).
                us[i] = Force::zero();
                (vj, Motion::zero())
            }
            Some(p) => {
                assert!(p < i);
                // v_i = ⁱX_λ v_λ + v_J;  c_i = v_i ×ₘ v_J
                let vp = if p + 1 == i { v_prev } else { v[p] };
                let vi = x.apply_motion(&vp) + vj;
                (vi, ji.cross_s(&vi, qd[i]))
            }
        };
        v_prev = vi;
        v[i] = vi;
        c[i] = ci;
        let inertia = &inertia[i];
        // I^A_i = I_i;  p^A_i = v_i ×* I_i v_i
        ias[i] = ArticulatedInertia::from_rigid(inertia);
        pas[i] = vi.cross_force(&inertia.mul_motion(&vi));
    }
    // Pass 2: articulated inertias, tip to base. A root body r (no parent) needs only
    // U_r = I^A_r S_r, so a child i of r adds ⁱX_rᵀ I^a (ⁱX_r S_r) to U_r instead of its
    // transformed articulated inertia to I^A_r (a motion transform, an inertia product and a
    // force transform instead of a 6×6 congruence).
    // The contribution of body i to its parent i − 1 (a chain) is carried in registers into
    // the next iteration instead of through ias/pas/us (see pass 1); a parent elsewhere gets
    // it in the slices. Either way it is added to what the parent's later children (higher
    // indices, already visited) left there, in the same order as before.
    let mut carry: Option<(ArticulatedInertia<T>, Force<T>, Force<T>)> = None;
    for i in (0..nb).rev() {
        let ji = &joint[i];
        // U_i = I^A_i S_i;  d_i = S_iᵀ U_i;  u_i = τ_i − S_iᵀ p^A_i
        let carried = carry.take();
        let mut ia_i = ias[i];
        let mut pa_i = pas[i];
        if let Some((_, pa_c, _)) = &carried {
            pa_i += *pa_c;
        }
        let u = match parent[i] {
            Some(_) => {
                if let Some((ia_c, _, _)) = &carried {
                    ia_i.add_assign(ia_c);
                }
                ji.articulated_s(&ia_i)
            }
            None => {
                let mut u_r = us[i];
                if let Some((_, _, u_c)) = &carried {
                    u_r += *u_c;
                }
                u_r + ji.articulated_s(&ia_i)
            }
        };
        let d = ji.s_dot(&u);
        let uu = tau[i] - ji.s_dot(&pa_i);
        // 1 / d_i once here: pass 3 multiplies, so no division sits on its chain.
        let d_inv = T::one() / d;
        us[i] = u;
        ds[i] = d_inv;
        uus[i] = uu;
        if let Some(p) = parent[i] {
            assert!(p < i);
            // I^a = I^A_i − U_i U_iᵀ / d_i;  p^a = p^A_i + I^a c_i + U_i u_i / d_i
            let ia = ia_i.sub_rank_one(&u, d_inv);
            let pa = pa_i + ia.mul_motion(&c[i]) + u.scale(uu * d_inv);
            // I^A_λ += ⁱX_λᵀ I^a ⁱX_λ;  p^A_λ += ⁱX_λᵀ p^a
            let x = &xup[i];
            let (ia_p, u_p) = if parent[p].is_none() {
                let m = x.apply_motion(&joint[p].s_scale(T::one()));
                (ArticulatedInertia::zero(), x.tr_apply_force(&ia.mul_motion(&m)))
            } else {
                (ia.transform_to_parent(x), Force::zero())
            };
            let pa_p = x.tr_apply_force(&pa);
            if p + 1 == i {
                carry = Some((ia_p, pa_p, u_p));
            } else {
                if parent[p].is_none() {
                    us[p] += u_p;
                } else {
                    ias[p].add_assign(&ia_p);
                }
                pas[p] += pa_p;
            }
        }
    }
    // Pass 3: accelerations, base to tip.
    let a_grav = base_acceleration(model);
    let mut a_prev = Motion::zero();
    for i in 0..nb {
        // a' = ⁱX_λ a_λ + c_i
        let a_parent = match parent[i] {
            None => a_grav,
            Some(p) if p + 1 == i => a_prev,
            Some(p) => {
                assert!(p < i);
                a[p]
            }
        };
        let a1 = xup[i].apply_motion(&a_parent) + c[i];
        // q̈_i = (u_i − U_iᵀ a') / d_i;  a_i = a' + S_i q̈_i
        let qddi = (uus[i] - a1.dot(&us[i])) * ds[i];
        qdd[i] = qddi;
        let ai = a1 + joint[i].s_scale(qddi);
        a_prev = ai;
        a[i] = ai;
    }
}
