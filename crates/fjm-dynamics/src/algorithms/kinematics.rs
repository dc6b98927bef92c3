//! Forward kinematics and energies.

use nalgebra::{RealField, Vector3};

use super::check_len;
use crate::model::Model;
use crate::workspace::Workspace;

/// Body poses: fills `ⁱX_λ(i)` and `ⁱX_0` in the workspace (read them with
/// [`Workspace::body_transform`]). Does not allocate.
///
/// # Panics
/// If `q.len() != nv` or the workspace belongs to another model size.
pub(crate) fn forward_kinematics_tree<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T]) {
    ws.check_tree(model);
    check_len("q", q, model.nb);
    for i in 0..model.nb {
        ws.xup[i] = model.jcalc(i, q[i]);
        ws.x0[i] = match model.parent[i] {
            None => ws.xup[i],
            Some(p) => ws.xup[i].compose(&ws.x0[p]),
        };
    }
}

/// Kinetic energy `Σ_i ½ v_iᵀ I_i v_i` computed body by body (independent of CRBA). Does not allocate.
///
/// # Panics
/// If a slice length differs from `nv`.
pub(crate) fn kinetic_energy_tree<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], qd: &[T]) -> T {
    ws.check_tree(model);
    check_len("q", q, model.nb);
    check_len("qd", qd, model.nb);
    let mut e = T::zero();
    for i in 0..model.nb {
        ws.xup[i] = model.jcalc(i, q[i]);
        let vj = model.s_scale(i, qd[i]);
        ws.v[i] = match model.parent[i] {
            None => vj,
            Some(p) => ws.xup[i].apply_motion(&ws.v[p]) + vj,
        };
        let iv = model.inertia[i].mul_motion(&ws.v[i]);
        e += ws.v[i].dot(&iv);
    }
    e * nalgebra::convert::<f64, T>(0.5)
}

/// Gravitational potential energy `−Σ_i m_i gᵀ p_i` (p_i: world position of body i's centre
/// of mass), zero at the root frame origin. Does not allocate.
///
/// # Panics
/// If `q.len() != nv`.
pub(crate) fn potential_energy_tree<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T]) -> T {
    forward_kinematics_tree(model, ws, q);
    let mut e = T::zero();
    for i in 0..model.nb {
        let inertia = &model.inertia[i];
        let x = &ws.x0[i];
        // p = Eᵀ c + r (centre of mass in world coordinates); m p = Eᵀ h + m r
        let mp: Vector3<T> = x.e.tr_mul(&inertia.h) + x.r * inertia.m;
        e -= model.gravity.dot(&mp);
    }
    e
}
