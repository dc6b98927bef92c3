//! Rigid-body algorithms, named after RBDA (Featherstone, 2008).
//!
//! All functions take the [`Model`](crate::Model), its [`Workspace`](crate::Workspace),
//! slices of length `nv` and write into caller-owned outputs; **none of them allocates**.
//! Dimension mismatches are programmer errors and panic with an "expected nv = …" message.
//!
//! | code | RBDA symbol | meaning | shape, frame |
//! |---|---|---|---|
//! | `q`, `qd`, `qdd` | q, q̇, q̈ | joint positions, velocities, accelerations | nv |
//! | `tau` | τ | joint forces | nv |
//! | `xup[i]` | ⁱX_λ(i) | parent-to-body Plücker transform | body i |
//! | `x0[i]` | ⁱX_0 | world-to-body transform | body i |
//! | `s[i]` | S_i | joint motion subspace | 6, body i |
//! | `v[i]`, `a[i]` | v_i, a_i | body spatial velocity, acceleration | 6, body i |
//! | `f[i]` | f_i | force transmitted by joint i | 6, body i |
//! | `ic[i]` | I^c_i | composite rigid-body inertia | 6×6, body i |
//! | `ia[i]`, `pa[i]` | I^A_i, p^A_i | articulated inertia, bias force | 6×6 / 6, body i |
//! | `u[i]`, `d[i]`, `uu[i]` | U_i, d_i, u_i | ABA intermediates | 6 / 1 / 1 |
//! | `c[i]` | c_i | velocity-product acceleration v_i × S_i q̇_i | 6, body i |
//! | `a_grav` | −a_g | base acceleration that models gravity | 6, base |
//!
//! Equations: `τ = D(q) q̈ + C(q, q̇) q̇ + g(q)` (RNEA), `D(q)` (CRBA),
//! `q̈ = D⁻¹(τ − C q̇ − g)` (ABA), `C(q, q̇)` with `Ḋ = C + Cᵀ` (Echeandia & Wensing 2021),
//! `τ, τ̇, τ̈` along a trajectory (`rnea_taylor.rs`, its own [`TaylorWorkspace`]).
//!
//! Each public function is the tree algorithm of its file when the model has no mimic joints
//! (nv = nb, one branch more); with mimic joints it expands `q = G q_r + b`, runs the tree
//! algorithm on nb bodies and projects with `Gᵀ` ([`crate::mimic`]); forward dynamics is then
//! `q̈_r = D_r⁻¹(τ_r − Gᵀ bias)` by Cholesky.

mod aba;
mod coriolis;
mod crba;
mod kinematics;
mod reduced;
mod rnea;
mod rnea_taylor;

pub use reduced::{aba, bias, coriolis_matrix, crba, forward_kinematics, gravity, kinetic_energy, potential_energy, rnea};
pub use rnea_taylor::{rnea_time_derivatives, TaylorWorkspace};

use nalgebra::{RealField, Vector3};

use crate::model::Model;
use crate::spatial::Motion;

/// `−a_g = [0; −g]`: the fictitious base acceleration that accounts for gravity.
#[inline(always)]
pub(crate) fn base_acceleration<T: RealField + Copy>(model: &Model<T>) -> Motion<T> {
    Motion::new(Vector3::zeros(), -model.gravity)
}

#[inline(always)]
pub(crate) fn check_len<T>(name: &str, x: &[T], nv: usize) {
    assert_eq!(x.len(), nv, "{name}: expected nv = {nv}, got {}", x.len());
}
