//! The immutable, validated kinematic-tree [`Model`] and the [`ModelBuilder`] that makes it.
//!
//! A model is a fixed-base tree of `nb` moving bodies, each attached to its parent by one
//! 1-DoF joint (revolute or prismatic), so `nv = nb`. Bodies are numbered in topological
//! order (`parent(i) < i`), which is the order of `q`, `q̇`, `τ`. Fixed joints are merged
//! into their parent body by the builder with the exact inertia transfer.
//!
//! This file holds [`Model`] (accessors, casts, variants); `builder.rs` the [`ModelBuilder`]
//! and its validation; `joint.rs` the joint kinds, axes and kernels (`jcalc`, `S_i`).

mod builder;
mod joint;

use nalgebra::{RealField, Vector3};

use builder::validate_tensor;
pub use builder::{JointLimits, JointSpec, LinkInertia, ModelBuilder};
pub use joint::{Axis, Joint, JointType};

use crate::error::ModelError;
use crate::mimic::Coupling;
use crate::spatial::{Force, Motion, RigidInertia, Transform};

/// Gravity used when none is given: (0, 0, −9.81) m/s² in the root frame.
pub const STANDARD_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Immutable fixed-base kinematic tree, generic over the scalar `T`.
///
/// Built once by [`ModelBuilder`] (or a loader such as `fjm-urdf`); never changes during a
/// simulation. Per body `i` (0-based, topological order): parent `λ(i)`, joint, tree transform
/// `X_T(i)` (parent body to joint frame at q = 0), motion subspace `S_i` and spatial inertia
/// `I_i`, all in body-`i` coordinates.
#[derive(Clone, Debug)]
pub struct Model<T: RealField + Copy> {
    pub(crate) nb: usize,
    pub(crate) parent: Vec<Option<usize>>,
    pub(crate) joint: Vec<Joint<T>>,
    pub(crate) x_tree: Vec<Transform<T>>,
    pub(crate) s: Vec<Motion<T>>,
    pub(crate) inertia: Vec<RigidInertia<T>>,
    pub(crate) gravity: Vector3<T>,
    pub(crate) joint_names: Vec<String>,
    pub(crate) body_links: Vec<String>,
    pub(crate) limits: Vec<Option<JointLimits>>,
    pub(crate) root_link: String,
    pub(crate) base_inertia: RigidInertia<T>,
    /// (link name, body it is merged into or None for the base, pose of the link in that body).
    pub(crate) link_frames: Vec<(String, Option<usize>, Transform<T>)>,
    /// What the builder noticed and accepted (e.g. an invalid inertia on a link welded to the base).
    pub(crate) notes: Vec<String>,
    /// Bodies are numbered depth-first, so the subtree of body `i` is `i..subtree_end[i]`.
    pub(crate) subtree_end: Vec<usize>,
    /// Names of the independent coordinates (= `joint_names` without mimic joints).
    pub(crate) dof_names: Vec<String>,
    /// `q = G q_r + b` when some joints mimic others.
    pub(crate) coupling: Option<Coupling<T>>,
}

impl<T: RealField + Copy> Model<T> {
    fn empty(gravity: Vector3<T>) -> Self {
        Self {
            nb: 0,
            parent: Vec::new(),
            joint: Vec::new(),
            x_tree: Vec::new(),
            s: Vec::new(),
            inertia: Vec::new(),
            gravity,
            joint_names: Vec::new(),
            body_links: Vec::new(),
            limits: Vec::new(),
            root_link: String::new(),
            base_inertia: RigidInertia::zero(),
            link_frames: Vec::new(),
            notes: Vec::new(),
            subtree_end: Vec::new(),
            dof_names: Vec::new(),
            coupling: None,
        }
    }

    /// Number of degrees of freedom `nv`: the moving bodies, less the mimic joints that follow
    /// a leader ([`Model::coupling`]). Every algorithm takes `q`, `q̇`, `q̈`, `τ` of this length.
    pub fn nv(&self) -> usize {
        self.dof_names.len()
    }

    /// Number of moving bodies `nb` (one movable joint each, mimic joints included). Body
    /// accessors ([`Model::parent`], [`Model::limits`], [`Workspace::body_transform`](crate::Workspace::body_transform), …) take `0..nb`.
    pub fn nb(&self) -> usize {
        self.nb
    }

    /// Names of the independent joints, in the order of `q` (nv; without mimic followers).
    #[allow(clippy::misnamed_getters)] // the independent joints are the degrees of freedom
    pub fn joint_names(&self) -> &[String] {
        &self.dof_names
    }

    /// Index in `q` of an independent joint by name (`None` for a mimic follower or an
    /// unknown name).
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.dof_names.iter().position(|n| n == name)
    }

    /// Names of the joints of the bodies, in body order (nb; mimic followers included).
    pub fn body_joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Body index of a movable joint by name (mimic followers included).
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.joint_names.iter().position(|n| n == name)
    }

    /// The mimic map `q = G q_r + b`, when some joints follow a leader.
    pub fn coupling(&self) -> Option<&Coupling<T>> {
        self.coupling.as_ref()
    }

    /// Name of the link that carries body `i` (the child link of joint `i`).
    pub fn body_link(&self, i: usize) -> &str {
        &self.body_links[i]
    }

    /// Parent body of body `i` (`None`: the fixed base).
    pub fn parent(&self, i: usize) -> Option<usize> {
        self.parent[i]
    }

    /// Joint of body `i`.
    pub fn joint(&self, i: usize) -> &Joint<T> {
        &self.joint[i]
    }

    /// Tree transform `X_T(i)`.
    pub fn x_tree(&self, i: usize) -> &Transform<T> {
        &self.x_tree[i]
    }

    /// Motion subspace `S_i` in body coordinates.
    pub fn motion_subspace(&self, i: usize) -> &Motion<T> {
        &self.s[i]
    }

    /// Spatial inertia of body `i` (with merged fixed children) in body coordinates.
    pub fn inertia(&self, i: usize) -> &RigidInertia<T> {
        &self.inertia[i]
    }

    /// Gravity in the root frame.
    pub fn gravity(&self) -> Vector3<T> {
        self.gravity
    }

    /// Joint limits of body `i`, when given.
    pub fn limits(&self, i: usize) -> Option<JointLimits> {
        self.limits[i]
    }

    /// Name of the root (base) link.
    pub fn root_link(&self) -> &str {
        &self.root_link
    }

    /// Every non-root link of the description with the body it belongs to (None: the base)
    /// and its pose in that body frame.
    pub fn link_frames(&self) -> &[(String, Option<usize>, Transform<T>)] {
        &self.link_frames
    }

    /// What the builder noticed and accepted, e.g. an invalid inertia tensor on a link welded
    /// to the fixed base (it never enters the dynamics). Loaders show these as warnings.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Total mass of the moving bodies (the base excluded).
    pub fn moving_mass(&self) -> T {
        self.inertia.iter().fold(T::zero(), |acc, i| acc + i.m)
    }

    /// Mass of each moving body.
    pub fn body_masses(&self) -> Vec<T> {
        self.inertia.iter().map(|i| i.m).collect()
    }

    /// Joint transform `X_J(q)` composed with the tree transform: `ⁱX_λ(i) = X_J(q_i) X_T(i)`.
    #[inline(always)]
    pub fn jcalc(&self, i: usize, q: T) -> Transform<T> {
        self.joint[i].jcalc(&self.x_tree[i], q)
    }

    /// `S_iᵀ f`.
    #[inline(always)]
    pub(crate) fn s_dot(&self, i: usize, f: &Force<T>) -> T {
        self.joint[i].s_dot(f)
    }

    /// `S_i x`.
    #[inline(always)]
    pub(crate) fn s_scale(&self, i: usize, x: T) -> Motion<T> {
        self.joint[i].s_scale(x)
    }

    /// `m ×ₘ (S_i x)`.
    #[inline(always)]
    pub(crate) fn cross_s(&self, i: usize, m: &Motion<T>, x: T) -> Motion<T> {
        self.joint[i].cross_s(m, x)
    }

    /// `X⁻¹ S_i` for `x = ⁱX_A`.
    #[inline(always)]
    pub(crate) fn s_to_parent(&self, i: usize, x: &Transform<T>) -> Motion<T> {
        self.joint[i].s_to_parent(x)
    }

    fn check_moving_mass(&self) -> Result<(), ModelError> {
        // D_ii at q = 0 must be positive: S_iᵀ I^c_i S_i > 0 with the composite inertia.
        let mut ic = self.inertia.clone();
        let xup: Vec<Transform<T>> = (0..self.nb).map(|i| self.jcalc(i, T::zero())).collect();
        for i in (0..self.nb).rev() {
            if let Some(p) = self.parent[i] {
                let t = ic[i].transform_to_parent(&xup[i]);
                ic[p] = ic[p].add(&t);
            }
        }
        for i in 0..self.nb {
            let d = self.s[i].dot(&ic[i].mul_motion(&self.s[i]));
            let scale = T::one() + ic[i].m;
            if d <= scale * nalgebra::convert::<f64, T>(1e-12) {
                return Err(ModelError::MasslessSubtree { joint: self.joint_names[i].clone() });
            }
        }
        Ok(())
    }
}

impl Model<f64> {
    /// The same model with another scalar type (e.g. dual numbers for exact derivatives).
    pub fn cast<U: RealField + Copy>(&self) -> Model<U> {
        Model {
            nb: self.nb,
            parent: self.parent.clone(),
            joint: self
                .joint
                .iter()
                .map(|j| {
                    let ax = |a: &Axis<f64>| match a {
                        Axis::X => Axis::X,
                        Axis::Y => Axis::Y,
                        Axis::Z => Axis::Z,
                        Axis::General(v) => Axis::General(v.map(nalgebra::convert)),
                    };
                    match j {
                        Joint::Revolute(a) => Joint::Revolute(ax(a)),
                        Joint::Prismatic(a) => Joint::Prismatic(ax(a)),
                    }
                })
                .collect(),
            x_tree: self.x_tree.iter().map(|x| x.cast()).collect(),
            s: self.s.iter().map(|s| Motion::new(s.w.map(nalgebra::convert), s.v.map(nalgebra::convert))).collect(),
            inertia: self.inertia.iter().map(|i| i.cast()).collect(),
            gravity: self.gravity.map(nalgebra::convert),
            joint_names: self.joint_names.clone(),
            body_links: self.body_links.clone(),
            limits: self.limits.clone(),
            root_link: self.root_link.clone(),
            base_inertia: self.base_inertia.cast(),
            link_frames: self.link_frames.iter().map(|(n, b, x)| (n.clone(), *b, x.cast())).collect(),
            notes: self.notes.clone(),
            subtree_end: self.subtree_end.clone(),
            dof_names: self.dof_names.clone(),
            coupling: self.coupling.as_ref().map(|c| c.cast()),
        }
    }

    /// The same tree with every mimic joint independent (nv = nb): the full-coordinate model
    /// that the reduced dynamics projects (`D_r = Gᵀ D G`, …).
    pub fn without_mimic(&self) -> Model<f64> {
        let mut m = self.clone();
        m.coupling = None;
        m.dof_names = m.joint_names.clone();
        m
    }

    /// A copy with every body's mass and inertia scaled by `factor[k]`, one factor per
    /// degree of freedom (a mimic follower's body takes its leader's factor); plant
    /// perturbation studies: the controller keeps the nominal model. The centre of mass is
    /// unchanged.
    ///
    /// # Panics
    /// If `factor.len() != nv` or a factor is not positive and finite.
    pub fn with_scaled_inertias(&self, factor: &[f64]) -> Model<f64> {
        assert_eq!(factor.len(), self.nv(), "expected nv = {} factors, got {}", self.nv(), factor.len());
        let mut m = self.clone();
        for i in 0..self.nb {
            let k = factor[self.coupling.as_ref().map_or(i, |c| c.dof[i])];
            assert!(k.is_finite() && k > 0.0, "inertia scale factor must be positive, got {k}");
            m.inertia[i] = RigidInertia { m: m.inertia[i].m * k, h: m.inertia[i].h * k, i: m.inertia[i].i * k };
        }
        m
    }

    /// A copy with every body's mass (and so its first moment) scaled by `factor[k]`, one
    /// factor per degree of freedom, keeping its rotational inertia about its own frame origin
    /// (the joint axis that moves it): on a single link, the gravity torque `m g h` scales and
    /// the inertia about the pivot does not — the paper's "mass of the link" as one parameter.
    /// The centre of mass is unchanged; the inertia about it becomes `Ī + k m [c]×²`.
    ///
    /// # Errors
    /// [`ModelError::BadInertia`] if that inertia about the centre of mass is no longer
    /// physical (possible for k > 1).
    ///
    /// # Panics
    /// If `factor.len() != nv` or a factor is not positive and finite.
    pub fn with_scaled_masses(&self, factor: &[f64]) -> Result<Model<f64>, ModelError> {
        assert_eq!(factor.len(), self.nv(), "expected nv = {} factors, got {}", self.nv(), factor.len());
        let mut m = self.clone();
        for i in 0..self.nb {
            let k = factor[self.coupling.as_ref().map_or(i, |c| c.dof[i])];
            assert!(k.is_finite() && k > 0.0, "mass scale factor must be positive, got {k}");
            let old = m.inertia[i];
            let new = RigidInertia { m: old.m * k, h: old.h * k, i: old.i };
            let li = LinkInertia { mass: new.m, com: new.com(), inertia: new.inertia_at_com() };
            validate_tensor(&self.body_links[i], &li)?;
            m.inertia[i] = new;
        }
        Ok(m)
    }

    /// A copy with another gravity vector.
    pub fn with_gravity(&self, g: Vector3<f64>) -> Model<f64> {
        let mut m = self.clone();
        m.gravity = g;
        m
    }
}
