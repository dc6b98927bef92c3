//! The [`Workspace`]: every buffer an algorithm needs, sized once from a [`Model`].

use nalgebra::{DMatrix, RealField};

use crate::model::Model;
use crate::spatial::BiasInertia;
use crate::spatial::{ArticulatedInertia, Force, Motion, RigidInertia, Transform};

/// Scratch buffers for the algorithms, grouped by the stage that fills them. Build it once
/// per model with [`Workspace::new`]; every algorithm checks the pair on entry. Results of
/// the last call stay readable (e.g. [`Workspace::body_velocity`]).
#[derive(Clone, Debug)]
pub struct Workspace<T: RealField + Copy> {
    pub(crate) nb: usize,
    //---- position dependent
    /// `ⁱX_λ(i)`: parent-to-body transforms (nb).
    pub(crate) xup: Vec<Transform<T>>,
    /// `ⁱX_0`: world-to-body transforms (nb).
    pub(crate) x0: Vec<Transform<T>>,
    /// Composite rigid-body inertias `Iᶜ_i` (nb), CRBA.
    pub(crate) ic: Vec<RigidInertia<T>>,
    //---- velocity dependent
    /// Body spatial velocities `v_i` (nb).
    pub(crate) v: Vec<Motion<T>>,
    /// Velocity-product accelerations `c_i = v_i ×ₘ S_i q̇_i` (nb), ABA.
    pub(crate) c: Vec<Motion<T>>,
    //---- acceleration / force
    /// Body spatial accelerations `a_i` (nb).
    pub(crate) a: Vec<Motion<T>>,
    /// Body forces `f_i` (nb), RNEA.
    pub(crate) f: Vec<Force<T>>,
    //---- articulated-body (ABA)
    /// Articulated inertias `Iᴬ_i` (nb).
    pub(crate) ia: Vec<ArticulatedInertia<T>>,
    /// Articulated bias forces `pᴬ_i` (nb).
    pub(crate) pa: Vec<Force<T>>,
    /// `U_i = Iᴬ_i S_i` (nb).
    pub(crate) u: Vec<Force<T>>,
    /// `1 / d_i` with `d_i = S_iᵀ U_i` (nb).
    pub(crate) d: Vec<T>,
    /// `u_i = τ_i − S_iᵀ pᴬ_i` (nb).
    pub(crate) uu: Vec<T>,
    //---- Coriolis matrix (world frame)
    /// World-frame body velocities `⁰v_i` (nb).
    pub(crate) v0: Vec<Motion<T>>,
    /// World-frame motion subspaces `⁰S_i` (nb).
    pub(crate) s0: Vec<Motion<T>>,
    /// Their time derivatives `⁰Ṡ_i = ⁰v_i ×ₘ ⁰S_i` (nb).
    pub(crate) sd0: Vec<Motion<T>>,
    /// World-frame composite inertias `⁰Iᶜ_i` (nb).
    pub(crate) ic0: Vec<RigidInertia<T>>,
    /// World-frame composite `⁰Bᶜ_i = Σ B(⁰I_k, ⁰v_k)` over the subtree (nb, 6×6 in two blocks).
    pub(crate) bc0: Vec<BiasInertia<T>>,
    //---- mimic joints (reduced coordinates)
    /// Full-coordinate buffers, present when the model has a [`crate::Coupling`].
    pub(crate) mimic: Option<Box<MimicBuffers<T>>>,
    pub(crate) nv: usize,
}

/// Full-coordinate buffers of a model with mimic joints.
#[derive(Clone, Debug)]
pub(crate) struct MimicBuffers<T: RealField + Copy> {
    /// `q = G q_r + b`, `q̇ = G q̇_r`, `q̈ = G q̈_r` (nb).
    pub(crate) q: Vec<T>,
    pub(crate) qd: Vec<T>,
    pub(crate) qdd: Vec<T>,
    /// Full-coordinate joint forces (nb).
    pub(crate) tau: Vec<T>,
    /// Full-coordinate `D` or `C` (nb × nb).
    pub(crate) full: DMatrix<T>,
    /// Reduced mass matrix and its Cholesky factor (nv × nv).
    pub(crate) reduced: DMatrix<T>,
    /// Reduced right-hand side (nv).
    pub(crate) rhs: Vec<T>,
}

impl<T: RealField + Copy> Workspace<T> {
    /// Buffers sized for `model`.
    pub fn new(model: &Model<T>) -> Self {
        let nb = model.nb();
        Self {
            nb,
            xup: vec![Transform::identity(); nb],
            x0: vec![Transform::identity(); nb],
            ic: vec![RigidInertia::zero(); nb],
            v: vec![Motion::zero(); nb],
            c: vec![Motion::zero(); nb],
            a: vec![Motion::zero(); nb],
            f: vec![Force::zero(); nb],
            ia: vec![ArticulatedInertia::zero(); nb],
            pa: vec![Force::zero(); nb],
            u: vec![Force::zero(); nb],
            d: vec![T::zero(); nb],
            uu: vec![T::zero(); nb],
            v0: vec![Motion::zero(); nb],
            s0: vec![Motion::zero(); nb],
            sd0: vec![Motion::zero(); nb],
            ic0: vec![RigidInertia::zero(); nb],
            bc0: vec![BiasInertia::zero(); nb],
            mimic: model.coupling().map(|c| {
                let nv = c.nv();
                Box::new(MimicBuffers {
                    q: vec![T::zero(); nb],
                    qd: vec![T::zero(); nb],
                    qdd: vec![T::zero(); nb],
                    tau: vec![T::zero(); nb],
                    full: DMatrix::zeros(nb, nb),
                    reduced: DMatrix::zeros(nv, nv),
                    rhs: vec![T::zero(); nv],
                })
            }),
            nv: model.nv(),
        }
    }

    /// Number of degrees of freedom this workspace was sized for.
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// Number of bodies this workspace was sized for.
    pub fn nb(&self) -> usize {
        self.nb
    }

    /// Spatial velocity of body `i` in body coordinates, from the last `rnea`, `bias`, `aba`
    /// or `kinetic_energy` call.
    pub fn body_velocity(&self, i: usize) -> &Motion<T> {
        &self.v[i]
    }

    /// World-to-body transform `ⁱX_0` from the last [`crate::forward_kinematics`] or
    /// [`crate::coriolis_matrix`] call.
    pub fn body_transform(&self, i: usize) -> &Transform<T> {
        &self.x0[i]
    }

    /// # Panics
    /// If the workspace was not built for a model with this many bodies.
    #[inline(always)]
    pub(crate) fn check_tree(&self, model: &Model<T>) {
        assert_eq!(self.nb, model.nb(), "workspace sized for nb = {}, model has nb = {}", self.nb, model.nb());
    }

    /// # Panics
    /// If the workspace was not built for a model of this size.
    #[inline(always)]
    pub(crate) fn check(&self, model: &Model<T>) {
        assert!(
            self.nb == model.nb() && self.nv == model.nv() && self.mimic.is_some() == model.coupling().is_some(),
            "workspace sized for nb = {}, nv = {}, model has nb = {}, nv = {}",
            self.nb,
            self.nv,
            model.nb(),
            model.nv()
        );
    }
}
