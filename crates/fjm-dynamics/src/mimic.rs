//! Mimic joints: reduced coordinates.
//!
//! A mimic (follower) joint has no degree of freedom of its own: its coordinate is an affine
//! function of its leader's, `q_f = m_f q_l + o_f` (URDF `<mimic multiplier offset>`). A chain
//! of mimics resolves to the root leader, `m = m₁ m₂ …`, `o = m₁ o₂ + o₁`. With `nb` bodies and
//! `nv` independent coordinates `q_r`,
//!
//! ```text
//! q = G q_r + b,   q̇ = G q̇_r,   q̈ = G q̈_r          G: nb × nv, one non-zero per row
//! ```
//!
//! (`G_ik = m_i` when body `i` is driven by coordinate `k`, 1 for the leader itself; `b_i = o_i`).
//! Since `G` is constant, the Lagrangian in `q_r` gives the reduced dynamics
//!
//! ```text
//! D_r = Gᵀ D G,   C_r = Gᵀ C G,   g_r = Gᵀ g,   τ_r = Gᵀ RNEA(q, G q̇_r, G q̈_r)
//! ```
//!
//! with `Ḋ_r = C_r + C_rᵀ` inherited from the tree, and `D_r` positive definite (G has full
//! column rank: each leader's row is a unit row). `τ_r` is the generalized force on the
//! independent coordinate: the leader's actuator moves the whole group. Forward dynamics solves
//! `D_r q̈_r = τ_r − Gᵀ bias(q, G q̇_r)` by Cholesky (O(nb² + nv³) instead of ABA's O(nb)).

use nalgebra::{DMatrix, RealField};

/// The map `q = G q_r + b` of a model with mimic joints ([`crate::Model::coupling`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Coupling<T: RealField + Copy> {
    /// Per body: the independent coordinate that drives it.
    pub(crate) dof: Vec<usize>,
    /// Per body: `m_i` (1 for an independent joint).
    pub(crate) multiplier: Vec<T>,
    /// Per body: `o_i` (0 for an independent joint).
    pub(crate) offset: Vec<T>,
    /// Per independent coordinate: its own body (the leader).
    pub(crate) leader: Vec<usize>,
}

impl<T: RealField + Copy> Coupling<T> {
    /// Number of independent coordinates `nv`.
    pub fn nv(&self) -> usize {
        self.leader.len()
    }

    /// Number of bodies (tree joints) `nb`.
    pub fn nb(&self) -> usize {
        self.dof.len()
    }

    /// The independent coordinate that drives body `i`.
    pub fn dof_of_body(&self, i: usize) -> usize {
        self.dof[i]
    }

    /// `m_i`: `q_i = m_i q_r[dof_of_body(i)] + o_i`.
    pub fn multiplier(&self, i: usize) -> T {
        self.multiplier[i]
    }

    /// `o_i`.
    pub fn offset(&self, i: usize) -> T {
        self.offset[i]
    }

    /// The body of independent coordinate `k` (its leader joint).
    pub fn leader_body(&self, k: usize) -> usize {
        self.leader[k]
    }

    /// Whether body `i`'s joint follows another one.
    pub fn is_follower(&self, i: usize) -> bool {
        self.leader[self.dof[i]] != i
    }

    /// `q = G q_r + b`. Does not allocate.
    ///
    /// # Panics
    /// If `qr` is not nv long or `q` not nb long.
    #[inline]
    pub fn expand_positions(&self, qr: &[T], q: &mut [T]) {
        assert_eq!(qr.len(), self.nv(), "q_r: expected nv = {}, got {}", self.nv(), qr.len());
        assert_eq!(q.len(), self.nb(), "q: expected nb = {}, got {}", self.nb(), q.len());
        for i in 0..q.len() {
            q[i] = self.multiplier[i] * qr[self.dof[i]] + self.offset[i];
        }
    }

    /// `v = G v_r` (velocities, accelerations). Does not allocate.
    ///
    /// # Panics
    /// If `vr` is not nv long or `v` not nb long.
    #[inline]
    pub fn expand_velocities(&self, vr: &[T], v: &mut [T]) {
        assert_eq!(vr.len(), self.nv(), "v_r: expected nv = {}, got {}", self.nv(), vr.len());
        assert_eq!(v.len(), self.nb(), "v: expected nb = {}, got {}", self.nb(), v.len());
        for i in 0..v.len() {
            v[i] = self.multiplier[i] * vr[self.dof[i]];
        }
    }

    /// `f_r = Gᵀ f` (generalized forces). Does not allocate.
    ///
    /// # Panics
    /// If `f` is not nb long or `fr` not nv long.
    #[inline]
    pub fn project_forces(&self, f: &[T], fr: &mut [T]) {
        assert_eq!(f.len(), self.nb(), "f: expected nb = {}, got {}", self.nb(), f.len());
        assert_eq!(fr.len(), self.nv(), "f_r: expected nv = {}, got {}", self.nv(), fr.len());
        fr.fill(T::zero());
        for i in 0..f.len() {
            fr[self.dof[i]] += self.multiplier[i] * f[i];
        }
    }

    /// `M_r = Gᵀ M G`. Does not allocate.
    ///
    /// # Panics
    /// If `m` is not nb × nb or `mr` not nv × nv.
    #[inline]
    pub fn project_matrix(&self, m: &DMatrix<T>, mr: &mut DMatrix<T>) {
        let (nb, nv) = (self.nb(), self.nv());
        assert_eq!(m.shape(), (nb, nb), "expected {nb} x {nb}, got {:?}", m.shape());
        assert_eq!(mr.shape(), (nv, nv), "expected {nv} x {nv}, got {:?}", mr.shape());
        mr.fill(T::zero());
        for j in 0..nb {
            let (l, mj) = (self.dof[j], self.multiplier[j]);
            for i in 0..nb {
                let k = self.dof[i];
                mr[(k, l)] += self.multiplier[i] * mj * m[(i, j)];
            }
        }
    }

    /// The matrix `G` (nb × nv), for tests and reports. Allocates.
    pub fn matrix(&self) -> DMatrix<T> {
        let mut g = DMatrix::zeros(self.nb(), self.nv());
        for i in 0..self.nb() {
            g[(i, self.dof[i])] = self.multiplier[i];
        }
        g
    }
}

impl Coupling<f64> {
    pub(crate) fn cast<U: RealField + Copy>(&self) -> Coupling<U> {
        Coupling {
            dof: self.dof.clone(),
            multiplier: self.multiplier.iter().map(|&x| nalgebra::convert(x)).collect(),
            offset: self.offset.iter().map(|&x| nalgebra::convert(x)).collect(),
            leader: self.leader.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projections_match_the_matrix() {
        let c: Coupling<f64> =
            Coupling { dof: vec![0, 0, 1], multiplier: vec![1.0, -2.0, 1.0], offset: vec![0.0, 0.3, 0.0], leader: vec![0, 2] };
        let g = c.matrix();
        let m = DMatrix::from_fn(3, 3, |i, j| (1 + i + 2 * j) as f64);
        let mut mr = DMatrix::zeros(2, 2);
        c.project_matrix(&m, &mut mr);
        assert!((mr - g.transpose() * &m * &g).abs().max() < 1e-12);
        let mut q = [0.0; 3];
        c.expand_positions(&[0.5, 1.0], &mut q);
        assert_eq!(q, [0.5, -1.0 + 0.3, 1.0]);
        assert!(c.is_follower(1) && !c.is_follower(0) && !c.is_follower(2));
    }
}
