//! The public algorithms: the tree algorithms, or their reduced form on a model with mimic
//! joints (`q = G q_r + b`, [`crate::mimic`]).
//!
//! ```text
//! τ_r = Gᵀ RNEA(q, G q̇_r, G q̈_r)      D_r = Gᵀ D G      C_r = Gᵀ C G      g_r = Gᵀ g
//! q̈_r = D_r⁻¹ (τ_r − Gᵀ RNEA(q, G q̇_r, 0))     (Cholesky of D_r)
//! ```
//!
//! The full-coordinate buffers live in the workspace ([`Workspace`]); they are taken out for
//! the call and put back, so nothing allocates.

use nalgebra::{DMatrix, RealField};

use super::aba::aba_tree;
use super::check_len;
use super::coriolis::coriolis_matrix_tree;
use super::crba::crba_tree;
use super::kinematics::{forward_kinematics_tree, kinetic_energy_tree, potential_energy_tree};
use super::rnea::{bias_tree, gravity_tree, rnea_tree};
use crate::linalg::{cholesky_in_place, cholesky_solve, CholeskyError};
use crate::model::Model;
use crate::workspace::{MimicBuffers, Workspace};

/// Takes the full-coordinate buffers out of the workspace (no allocation: a `Box` moves).
#[inline(always)]
fn take<T: RealField + Copy>(ws: &mut Workspace<T>) -> Box<MimicBuffers<T>> {
    ws.mimic.take().expect("workspace of a model with mimic joints has its buffers")
}

/// Inverse dynamics `τ = D(q) q̈ + C(q, q̇) q̇ + g(q)` (reduced with mimic joints: `τ_r = Gᵀ τ`).
/// Does not allocate.
///
/// # Panics
/// If a slice length differs from `nv` or the workspace belongs to another model size.
#[inline]
pub fn rnea<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], qd: &[T], qdd: &[T], tau: &mut [T]) {
    ws.check(model);
    let Some(c) = model.coupling() else { return rnea_tree(model, ws, q, qd, qdd, tau) };
    let nv = model.nv();
    check_len("q", q, nv);
    check_len("qd", qd, nv);
    check_len("qdd", qdd, nv);
    check_len("tau", tau, nv);
    let mut b = take(ws);
    c.expand_positions(q, &mut b.q);
    c.expand_velocities(qd, &mut b.qd);
    c.expand_velocities(qdd, &mut b.qdd);
    rnea_tree(model, ws, &b.q, &b.qd, &b.qdd, &mut b.tau);
    c.project_forces(&b.tau, tau);
    ws.mimic = Some(b);
}

/// Generalized gravity `g(q) = rnea(q, 0, 0)` (reduced: `Gᵀ g`). Does not allocate.
///
/// # Panics
/// As [`rnea`].
#[inline]
pub fn gravity<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], g: &mut [T]) {
    ws.check(model);
    let Some(c) = model.coupling() else { return gravity_tree(model, ws, q, g) };
    check_len("q", q, model.nv());
    check_len("g", g, model.nv());
    let mut b = take(ws);
    c.expand_positions(q, &mut b.q);
    gravity_tree(model, ws, &b.q, &mut b.tau);
    c.project_forces(&b.tau, g);
    ws.mimic = Some(b);
}

/// Bias forces `C(q, q̇) q̇ + g(q) = rnea(q, q̇, 0)` (reduced: `Gᵀ bias(q, G q̇_r)`). Does not
/// allocate.
///
/// # Panics
/// As [`rnea`].
#[inline]
pub fn bias<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], qd: &[T], out: &mut [T]) {
    ws.check(model);
    let Some(c) = model.coupling() else { return bias_tree(model, ws, q, qd, out) };
    check_len("q", q, model.nv());
    check_len("qd", qd, model.nv());
    check_len("out", out, model.nv());
    let mut b = take(ws);
    c.expand_positions(q, &mut b.q);
    c.expand_velocities(qd, &mut b.qd);
    bias_tree(model, ws, &b.q, &b.qd, &mut b.tau);
    c.project_forces(&b.tau, out);
    ws.mimic = Some(b);
}

/// Mass matrix `D(q)` (symmetric, both triangles written; reduced: `Gᵀ D G`). Does not allocate.
///
/// # Panics
/// If `q.len() != nv`, `d` is not nv × nv, or the workspace belongs to another model size.
#[inline]
pub fn crba<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], d: &mut DMatrix<T>) {
    ws.check(model);
    let Some(c) = model.coupling() else { return crba_tree(model, ws, q, d) };
    let nv = model.nv();
    check_len("q", q, nv);
    assert_eq!(d.shape(), (nv, nv), "mass matrix: expected {nv} x {nv}, got {:?}", d.shape());
    let mut b = take(ws);
    c.expand_positions(q, &mut b.q);
    crba_tree(model, ws, &b.q, &mut b.full);
    c.project_matrix(&b.full, d);
    ws.mimic = Some(b);
}

/// Coriolis matrix `C(q, q̇)` (nv × nv) with `Ḋ = C + Cᵀ` (reduced: `Gᵀ C G`, which keeps the
/// property since `G` is constant). Does not allocate.
///
/// # Panics
/// If a slice length differs from `nv`, `c` is not nv × nv, or the workspace belongs to
/// another model size.
#[inline]
pub fn coriolis_matrix<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], qd: &[T], c: &mut DMatrix<T>) {
    ws.check(model);
    let Some(g) = model.coupling() else { return coriolis_matrix_tree(model, ws, q, qd, c) };
    let nv = model.nv();
    check_len("q", q, nv);
    check_len("qd", qd, nv);
    assert_eq!(c.shape(), (nv, nv), "Coriolis matrix: expected {nv} x {nv}, got {:?}", c.shape());
    let mut b = take(ws);
    g.expand_positions(q, &mut b.q);
    g.expand_velocities(qd, &mut b.qd);
    coriolis_matrix_tree(model, ws, &b.q, &b.qd, &mut b.full);
    g.project_matrix(&b.full, c);
    ws.mimic = Some(b);
}

/// Forward dynamics `q̈ = D(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))`: ABA in O(n) on a tree; with mimic
/// joints `D_r q̈_r = τ_r − Gᵀ bias` solved by Cholesky. Does not allocate.
///
/// # Panics
/// If a slice length differs from `nv`, the workspace belongs to another model size, or (mimic
/// joints only) the reduced mass matrix is not positive definite (the builder's checks exclude
/// it for finite states; a non-finite state gives NaN accelerations, as on a tree).
#[inline]
pub fn aba<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], qd: &[T], tau: &[T], qdd: &mut [T]) {
    ws.check(model);
    let Some(c) = model.coupling() else { return aba_tree(model, ws, q, qd, tau, qdd) };
    let nv = model.nv();
    check_len("q", q, nv);
    check_len("qd", qd, nv);
    check_len("tau", tau, nv);
    check_len("qdd", qdd, nv);
    let mut b = take(ws);
    c.expand_positions(q, &mut b.q);
    c.expand_velocities(qd, &mut b.qd);
    // h_r = Gᵀ bias(q, G q̇_r)
    bias_tree(model, ws, &b.q, &b.qd, &mut b.tau);
    c.project_forces(&b.tau, &mut b.rhs);
    for k in 0..nv {
        b.rhs[k] = tau[k] - b.rhs[k];
    }
    // D_r = Gᵀ D G, factored in place
    crba_tree(model, ws, &b.q, &mut b.full);
    let MimicBuffers { full, reduced, rhs, .. } = &mut *b;
    c.project_matrix(full, reduced);
    match cholesky_in_place(reduced) {
        Ok(()) => {
            cholesky_solve(reduced, rhs);
            qdd.copy_from_slice(rhs);
        }
        // A non-finite state gives non-finite accelerations, as the tree ABA does.
        Err(CholeskyError::NotFinite { .. }) => qdd.fill(T::zero() / T::zero()),
        Err(e) => panic!("reduced mass matrix: {e}"),
    }
    ws.mimic = Some(b);
}

/// Body poses: fills `ⁱX_λ(i)` and `ⁱX_0` in the workspace (read them with
/// [`Workspace::body_transform`], bodies `0..nb`). Does not allocate.
///
/// # Panics
/// If `q.len() != nv` or the workspace belongs to another model size.
#[inline]
pub fn forward_kinematics<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T]) {
    ws.check(model);
    let Some(c) = model.coupling() else { return forward_kinematics_tree(model, ws, q) };
    check_len("q", q, model.nv());
    let mut b = take(ws);
    c.expand_positions(q, &mut b.q);
    forward_kinematics_tree(model, ws, &b.q);
    ws.mimic = Some(b);
}

/// Kinetic energy `Σ_i ½ v_iᵀ I_i v_i` computed body by body (independent of CRBA; equals
/// `½ q̇_rᵀ D_r q̇_r` with mimic joints). Does not allocate.
///
/// # Panics
/// If a slice length differs from `nv`.
#[inline]
pub fn kinetic_energy<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T], qd: &[T]) -> T {
    ws.check(model);
    let Some(c) = model.coupling() else { return kinetic_energy_tree(model, ws, q, qd) };
    check_len("q", q, model.nv());
    check_len("qd", qd, model.nv());
    let mut b = take(ws);
    c.expand_positions(q, &mut b.q);
    c.expand_velocities(qd, &mut b.qd);
    let e = kinetic_energy_tree(model, ws, &b.q, &b.qd);
    ws.mimic = Some(b);
    e
}

/// Gravitational potential energy `−Σ_i m_i gᵀ p_i` (p_i: world position of body i's centre
/// of mass), zero at the root frame origin. Does not allocate.
///
/// # Panics
/// If `q.len() != nv`.
#[inline]
pub fn potential_energy<T: RealField + Copy>(model: &Model<T>, ws: &mut Workspace<T>, q: &[T]) -> T {
    ws.check(model);
    let Some(c) = model.coupling() else { return potential_energy_tree(model, ws, q) };
    check_len("q", q, model.nv());
    let mut b = take(ws);
    c.expand_positions(q, &mut b.q);
    let e = potential_energy_tree(model, ws, &b.q);
    ws.mimic = Some(b);
    e
}
