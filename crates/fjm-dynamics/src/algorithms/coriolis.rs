//! The Coriolis matrix `C(q, q̇)` consistent with the Christoffel symbols, so that
//! `Ḋ − 2C` is skew-symmetric and `C q̇` equals the RNEA velocity terms.
//!
//! Algorithm after Echeandia & Wensing, "Numerical methods to compute the Coriolis matrix
//! and Christoffel symbols for rigid-body systems", J. Comput. Nonlinear Dynam. 2021: in the
//! world frame, with `B(I, v) = ½[(v×*) I + (I v)×̄* − I (v×)]`,
//! `C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k)`, accumulated over composite bodies in O(n·depth).
//!
//! For a rigid-body inertia `I = [Ī [h]×; [h]×ᵀ m1]` and `v = [ω; v]`, `B` has only two
//! non-zero blocks ([`BiasInertia`]):
//! `B = [T 0; −[p]× 0]` with `p = m v + ω × h` (linear momentum) and
//! `T = ½([ω]×Ī − Ī[ω]× − [v]×[h]× − [h]×[v]× − [n]×)`, `n = Ī ω + h × v` (angular
//! momentum about the origin), so sums over subtrees stay in that form.

use nalgebra::{DMatrix, RealField};

use super::check_len;
use crate::model::Model;
use crate::spatial::BiasInertia;
use crate::workspace::Workspace;

/// Coriolis matrix `C(q, q̇)` (nv × nv) with `Ḋ = C + Cᵀ`. Does not allocate.
///
/// # Panics
/// If a slice length differs from `nv`, `c` is not nv × nv, or the workspace belongs to
/// another model size.
pub(crate) fn coriolis_matrix_tree<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], qd: &[T], c: &mut DMatrix<T>) {
    ws.check_tree(model);
    let nb = model.nb;
    check_len("q", q, nb);
    check_len("qd", qd, nb);
    assert_eq!(c.shape(), (nb, nb), "Coriolis matrix: expected {nb} x {nb}, got {:?}", c.shape());
    for i in 0..nb {
        ws.xup[i] = model.jcalc(i, q[i]);
        // ⁱX_0 = ⁱX_λ ᵏX_0
        ws.x0[i] = match model.parent[i] {
            None => ws.xup[i],
            Some(p) => ws.xup[i].compose(&ws.x0[p]),
        };
        // ⁰S_i = ⁰X_i S_i;  ⁰v_i = ⁰v_λ + ⁰S_i q̇_i;  ⁰Ṡ_i = ⁰v_i ×ₘ ⁰S_i
        let s0 = model.s_to_parent(i, &ws.x0[i]);
        let v0 = match model.parent[i] {
            None => s0.scale(qd[i]),
            Some(p) => ws.v0[p] + s0.scale(qd[i]),
        };
        ws.s0[i] = s0;
        ws.v0[i] = v0;
        ws.sd0[i] = v0.cross_motion(&s0);
        // ⁰I_i = ⁰X_i* I_i ⁱX_0 (body inertia in world coordinates);  B_i = B(⁰I_i, ⁰v_i)
        let i0 = model.inertia[i].transform_to_parent(&ws.x0[i]);
        ws.bc0[i] = BiasInertia::new(&i0, &v0);
        ws.ic0[i] = i0;
    }
    for i in (0..nb).rev() {
        if let Some(p) = model.parent[i] {
            // Composite quantities: world frame, so plain sums.
            let (ic, bc) = (ws.ic0[i], ws.bc0[i]);
            ws.ic0[p] = ws.ic0[p].add(&ic);
            ws.bc0[p].add_assign(&bc);
        }
    }
    c.fill(T::zero());
    for j in 0..nb {
        let (sj, sdj) = (&ws.s0[j], &ws.sd0[j]);
        let (icj, bcj) = (&ws.ic0[j], &ws.bc0[j]);
        // f1 = Iᶜ_j Ṡ_j + Bᶜ_j S_j;  f2 = Iᶜ_j S_j;  f3 = Bᶜ_jᵀ S_j (angular part only)
        let f1 = icj.mul_motion(sdj) + bcj.mul_motion(sj);
        let f2 = icj.mul_motion(sj);
        let f3 = bcj.tr_mul_motion_n(sj);
        c[(j, j)] = sj.dot(&f1);
        let mut k = model.parent[j];
        while let Some(i) = k {
            let (si, sdi) = (&ws.s0[i], &ws.sd0[i]);
            // C_ij = S_iᵀ f1;  C_ji = Ṡ_iᵀ f2 + S_iᵀ f3
            c[(i, j)] = si.dot(&f1);
            c[(j, i)] = sdi.dot(&f2) + si.w.dot(&f3);
            k = model.parent[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Matrix6, Vector3};

    use super::*;
    use crate::spatial::{rpy, skew, Motion, RigidInertia, Transform};

    /// `B(I, v)` straight from the definition, with 6×6 matrices.
    fn b_reference(i6: &Matrix6<f64>, v: &Motion<f64>) -> Matrix6<f64> {
        let mut crm = Matrix6::zeros();
        crm.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&v.w));
        crm.fixed_view_mut::<3, 3>(3, 3).copy_from(&skew(&v.w));
        crm.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&v.v));
        // v×* = −(v×)ᵀ
        let crf = -crm.transpose();
        let iv = i6 * v.to_vector();
        let nx = skew(&Vector3::new(iv[0], iv[1], iv[2]));
        let fx = skew(&Vector3::new(iv[3], iv[4], iv[5]));
        // (f ×̄*) m = m ×* f  ⇒  [−n× −f×; −f× 0]
        let mut cbar = Matrix6::zeros();
        cbar.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-nx));
        cbar.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-fx));
        cbar.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-fx));
        (crf * i6 + cbar - i6 * crm) * 0.5
    }

    #[test]
    fn structured_b_matches_the_definition() {
        let i_c = Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.2, 0.03, -0.02, 0.03, 0.25);
        let body = RigidInertia::from_com(2.5, Vector3::new(0.1, -0.2, 0.05), i_c);
        let x = Transform::from_pose(&rpy(0.3, -0.7, 1.1), &Vector3::new(0.2, -0.5, 0.9));
        let i = body.transform_to_parent(&x);
        let v = Motion::new(Vector3::new(1.0, 2.0, -0.5), Vector3::new(-0.3, 0.4, 0.8));
        let b = BiasInertia::new(&i, &v);
        let mut b6 = Matrix6::zeros();
        b6.fixed_view_mut::<3, 3>(0, 0).copy_from(&b.t);
        b6.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&b.b));
        let expect = b_reference(&i.to_matrix(), &v);
        assert!((b6 - expect).norm() < 1e-13 * expect.norm(), "structured B differs:\n{b6}\n{expect}");
        let m = Motion::new(Vector3::new(0.3, -1.0, 0.2), Vector3::new(0.5, 0.1, -0.4));
        assert!((b.mul_motion(&m).to_vector() - expect * m.to_vector()).norm() < 1e-13);
        let bt = expect.transpose() * m.to_vector();
        assert!((b.tr_mul_motion_n(&m) - Vector3::new(bt[0], bt[1], bt[2])).norm() < 1e-13);
        assert!(bt.fixed_rows::<3>(3).norm() < 1e-13);
    }
}
