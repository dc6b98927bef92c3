//! Composite-rigid-body algorithm (RBDA table 6.2): the joint-space mass matrix.

use nalgebra::{DMatrix, RealField};

use super::check_len;
use crate::model::Model;
use crate::workspace::Workspace;

/// Mass matrix `D(q)` (symmetric, both triangles written). Does not allocate.
///
/// # Panics
/// If `q.len() != nv`, `d` is not nv × nv, or the workspace belongs to another model size.
pub(crate) fn crba_tree<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], d: &mut DMatrix<T>) {
    ws.check_tree(model);
    let nb = model.nb;
    check_len("q", q, nb);
    assert_eq!(d.shape(), (nb, nb), "mass matrix: expected {nb} x {nb}, got {:?}", d.shape());
    for i in 0..nb {
        ws.xup[i] = model.jcalc(i, q[i]);
        // I^c_i = I_i
        ws.ic[i] = model.inertia[i];
    }
    d.fill(T::zero());
    // Tip to base, Pinocchio-style: when body i is reached its composite inertia is complete,
    // and F_j (j in the subtree of i, j ≥ i) has been carried into body i's coordinates.
    for i in (0..nb).rev() {
        // F_i = I^c_i S_i
        ws.f[i] = model.inertia_s(i, &ws.ic[i]);
        let end = model.subtree_end[i];
        for j in i..end {
            // D_ij = D_ji = S_iᵀ F_j
            let dij = model.s_dot(i, &ws.f[j]);
            d[(i, j)] = dij;
            d[(j, i)] = dij;
        }
        if let Some(p) = model.parent[i] {
            let x = ws.xup[i];
            // I^c_λ += ⁱX_λᵀ I^c_i ⁱX_λ
            let t = ws.ic[i].transform_to_parent(&x);
            ws.ic[p] = ws.ic[p].add(&t);
            // F_j = ⁱX_λᵀ F_j for the whole subtree (one transform, kept in registers)
            for f in &mut ws.f[i..end] {
                *f = x.tr_apply_force(f);
            }
        }
    }
}
