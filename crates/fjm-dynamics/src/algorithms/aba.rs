//! Articulated-body algorithm (RBDA table 7.1): forward dynamics in O(n).

use nalgebra::RealField;

use super::{base_acceleration, check_len};
use crate::model::Model;
use crate::spatial::ArticulatedInertia;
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
    // Pass 1: velocities, velocity products, rigid inertias and bias forces.
    for i in 0..nb {
        ws.xup[i] = model.jcalc(i, q[i]);
        let vj = model.s_scale(i, qd[i]);
        match model.parent[i] {
            None => {
                ws.v[i] = vj;
                ws.c[i] = crate::spatial::Motion::zero();
            }
            Some(p) => {
                // v_i = ⁱX_λ v_λ + v_J;  c_i = v_i ×ₘ v_J
                ws.v[i] = ws.xup[i].apply_motion(&ws.v[p]) + vj;
                ws.c[i] = model.cross_s(i, &ws.v[i], qd[i]);
            }
        }
        let inertia = &model.inertia[i];
        // I^A_i = I_i;  p^A_i = v_i ×* I_i v_i
        ws.ia[i] = ArticulatedInertia::from_rigid(inertia);
        ws.pa[i] = ws.v[i].cross_force(&inertia.mul_motion(&ws.v[i]));
    }
    // Pass 2: articulated inertias, tip to base.
    for i in (0..nb).rev() {
        // U_i = I^A_i S_i;  d_i = S_iᵀ U_i;  u_i = τ_i − S_iᵀ p^A_i
        let u = model.articulated_s(i, &ws.ia[i]);
        let d = model.s_dot(i, &u);
        let uu = tau[i] - model.s_dot(i, &ws.pa[i]);
        ws.u[i] = u;
        ws.d[i] = d;
        ws.uu[i] = uu;
        if let Some(p) = model.parent[i] {
            let d_inv = T::one() / d;
            // I^a = I^A_i − U_i U_iᵀ / d_i;  p^a = p^A_i + I^a c_i + U_i u_i / d_i
            let ia = ws.ia[i].sub_rank_one(&u, d_inv);
            let pa = ws.pa[i] + ia.mul_motion(&ws.c[i]) + u.scale(uu * d_inv);
            // I^A_λ += ⁱX_λᵀ I^a ⁱX_λ;  p^A_λ += ⁱX_λᵀ p^a
            let ia_p = ia.transform_to_parent(&ws.xup[i]);
            ws.ia[p].add_assign(&ia_p);
            let pa_p = ws.xup[i].tr_apply_force(&pa);
            ws.pa[p] += pa_p;
        }
    }
    // Pass 3: accelerations, base to tip.
    let a_grav = base_acceleration(model);
    for i in 0..nb {
        // a' = ⁱX_λ a_λ + c_i
        let a_parent = match model.parent[i] {
            None => a_grav,
            Some(p) => ws.a[p],
        };
        let a1 = ws.xup[i].apply_motion(&a_parent) + ws.c[i];
        // q̈_i = (u_i − U_iᵀ a') / d_i;  a_i = a' + S_i q̈_i
        let qddi = (ws.uu[i] - a1.dot(&ws.u[i])) / ws.d[i];
        qdd[i] = qddi;
        ws.a[i] = a1 + model.s_scale(i, qddi);
    }
}
