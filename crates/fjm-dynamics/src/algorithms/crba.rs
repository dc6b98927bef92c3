//! Composite-rigid-body algorithm (RBDA table 6.2): the joint-space mass matrix.

use nalgebra::{DMatrix, RealField};

use super::check_len;
use crate::model::Model;
use crate::spatial::RigidInertia;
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
    // Slices of length nb: the indices below need no bounds checks (parent(i) < i, and the
    // subtree of i is i..subtree_end[i] ⊆ i..nb).
    let (parent, joint, x_tree, subtree_end) = (&model.parent[..nb], &model.joint[..nb], &model.x_tree[..nb], &model.subtree_end[..nb]);
    let (xup, ic, f) = (&mut ws.xup[..nb], &mut ws.ic[..nb], &mut ws.f[..nb]);
    let q = &q[..nb];
    for i in 0..nb {
        xup[i] = joint[i].jcalc(&x_tree[i], q[i]);
    }
    // I^c_i = I_i
    ic.copy_from_slice(&model.inertia[..nb]);
    // Column-major nb × nb; entries of bodies on different branches stay zero.
    let dm = d.as_mut_slice();
    dm.fill(T::zero());
    let dm = &mut dm[..nb * nb];
    // Tip to base, Pinocchio-style: when body i is reached its composite inertia is complete,
    // and F_j (j in the subtree of i, j ≥ i) has been carried into body i's coordinates.
    // A root body r (no parent) needs only its row, D_rj = S_rᵀ ʳX_iᵀ F_j = (ⁱX_r S_r)ᵀ F_j for
    // a child i of r: one motion transform per child and a dot product per column instead of
    // a force transform per column, and D_rr = S_rᵀ I_r S_r + Σ_i (ⁱX_r S_r)ᵀ I^c_i (ⁱX_r S_r)
    // instead of the composite inertia of r.
    // The inertia body i adds to its parent i − 1 (a chain) is carried into the next
    // iteration in registers instead of through ic (reading it back right after the store
    // can miss store-to-load forwarding when the store and the load are split into different
    // vector widths); added to what the parent's other children left there, as before.
    let mut carry: Option<RigidInertia<T>> = None;
    for i in (0..nb).rev() {
        let ji = &joint[i];
        let ici = match carry.take() {
            None => ic[i],
            Some(t) => ic[i].add(&t),
        };
        let Some(p) = parent[i] else {
            // D_ii (root) = S_iᵀ I_i S_i + the children's terms already in place.
            dm[i * nb + i] += ji.s_dot(&ji.inertia_s(&ici));
            continue;
        };
        assert!(p < i);
        // F_i = I^c_i S_i
        f[i] = ji.inertia_s(&ici);
        let end = subtree_end[i];
        assert!(i < end && end <= nb);
        let fs = &mut f[i..end];
        // D_ij = D_ji = S_iᵀ F_j: row i and column i from the diagonal on.
        for (k, fj) in fs.iter().enumerate() {
            let dij = ji.s_dot(fj);
            dm[i * nb + i + k] = dij;
            dm[(i + k) * nb + i] = dij;
        }
        let x = xup[i];
        if parent[p].is_none() {
            // m = ⁱX_p S_p
            let m = x.apply_motion(&joint[p].s_scale(T::one()));
            for (k, fj) in fs.iter().enumerate() {
                let dpj = m.dot(fj);
                dm[p * nb + i + k] = dpj;
                dm[(i + k) * nb + p] = dpj;
            }
            dm[p * nb + p] += m.dot(&ici.mul_motion(&m));
        } else {
            // I^c_λ += ⁱX_λᵀ I^c_i ⁱX_λ
            let t = ici.transform_to_parent(&x);
            if p + 1 == i {
                carry = Some(t);
            } else {
                ic[p] = ic[p].add(&t);
            }
            // F_j = ⁱX_λᵀ F_j for the whole subtree (one transform, kept in registers)
            for fj in fs.iter_mut() {
                *fj = x.tr_apply_force(fj);
            }
        }
    }
}
