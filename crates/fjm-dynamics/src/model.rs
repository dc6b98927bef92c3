//! The immutable, validated kinematic-tree [`Model`] and the [`ModelBuilder`] that makes it.
//!
//! A model is a fixed-base tree of `nb` moving bodies, each attached to its parent by one
//! 1-DoF joint (revolute or prismatic), so `nv = nb`. Bodies are numbered in topological
//! order (`parent(i) < i`), which is the order of `q`, `q̇`, `τ`. Fixed joints are merged
//! into their parent body by the builder with the exact inertia transfer.

use std::collections::HashMap;

use nalgebra::{Matrix3, RealField, SymmetricEigen, Vector3};

use crate::error::ModelError;
use crate::mimic::Coupling;
use crate::spatial::{axis_angle, ArticulatedInertia, Force, Motion, RigidInertia, Transform};

/// Gravity used when none is given: (0, 0, −9.81) m/s² in the root frame.
pub const STANDARD_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// The kind of a joint as the builder accepts it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum JointType {
    /// Rotation about the joint axis (URDF `revolute` and `continuous`: one angle).
    Revolute,
    /// Translation along the joint axis.
    Prismatic,
    /// No motion: the child is merged into the parent body.
    Fixed,
}

/// Joint axis in the joint (child-body) frame; the coordinate axes get a faster `jcalc`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axis<T: RealField + Copy> {
    /// +x.
    X,
    /// +y.
    Y,
    /// +z.
    Z,
    /// Any other unit vector.
    General(Vector3<T>),
}

impl<T: RealField + Copy> Axis<T> {
    /// The unit axis as a vector.
    pub fn vector(&self) -> Vector3<T> {
        match self {
            Axis::X => Vector3::x(),
            Axis::Y => Vector3::y(),
            Axis::Z => Vector3::z(),
            Axis::General(a) => *a,
        }
    }
}

/// `i..end[i]` is the subtree of body `i` (bodies numbered depth-first, as the builder does).
fn subtree_ends(parent: &[Option<usize>]) -> Vec<usize> {
    let n = parent.len();
    let mut end: Vec<usize> = (1..=n).collect();
    for i in (0..n).rev() {
        if let Some(p) = parent[i] {
            end[p] = end[p].max(end[i]);
        }
    }
    // Depth-first numbering: every body in i..end[i] descends from i.
    debug_assert!((0..n).all(|i| (i + 1..end[i]).all(|j| parent[j].is_some_and(|p| p >= i && p < j))));
    end
}

/// `aᵀ x`.
#[inline(always)]
fn axis_dot<T: RealField + Copy>(a: &Axis<T>, x: &Vector3<T>) -> T {
    match a {
        Axis::X => x.x,
        Axis::Y => x.y,
        Axis::Z => x.z,
        Axis::General(a) => a.dot(x),
    }
}

/// `a s`.
#[inline(always)]
fn axis_scale<T: RealField + Copy>(a: &Axis<T>, s: T) -> Vector3<T> {
    let z = T::zero();
    match a {
        Axis::X => Vector3::new(s, z, z),
        Axis::Y => Vector3::new(z, s, z),
        Axis::Z => Vector3::new(z, z, s),
        Axis::General(a) => a * s,
    }
}

/// `w × (a s)`.
#[inline(always)]
fn cross_axis<T: RealField + Copy>(w: &Vector3<T>, a: &Axis<T>, s: T) -> Vector3<T> {
    let z = T::zero();
    match a {
        Axis::X => Vector3::new(z, w.z * s, -(w.y * s)),
        Axis::Y => Vector3::new(-(w.z * s), z, w.x * s),
        Axis::Z => Vector3::new(w.y * s, -(w.x * s), z),
        Axis::General(a) => w.cross(&(a * s)),
    }
}

/// `M a`.
#[inline(always)]
fn axis_column<T: RealField + Copy>(a: &Axis<T>, m: &Matrix3<T>) -> Vector3<T> {
    match a {
        Axis::X => m.column(0).into_owned(),
        Axis::Y => m.column(1).into_owned(),
        Axis::Z => m.column(2).into_owned(),
        Axis::General(a) => m * a,
    }
}

/// `Mᵀ a`.
#[inline(always)]
fn axis_row<T: RealField + Copy>(a: &Axis<T>, m: &Matrix3<T>) -> Vector3<T> {
    match a {
        Axis::X => m.row(0).transpose(),
        Axis::Y => m.row(1).transpose(),
        Axis::Z => m.row(2).transpose(),
        Axis::General(a) => m.tr_mul(a),
    }
}

/// A moving joint of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Joint<T: RealField + Copy> {
    /// Revolute about an axis.
    Revolute(Axis<T>),
    /// Prismatic along an axis.
    Prismatic(Axis<T>),
}

impl<T: RealField + Copy> Joint<T> {
    /// Joint transform `X_J(q)` composed with the tree transform `xt = X_T(i)`: `ⁱX_λ(i) = X_J(q_i) X_T(i)`.
    #[inline(always)]
    pub fn jcalc(&self, xt: &Transform<T>, q: T) -> Transform<T> {
        match self {
            Joint::Revolute(axis) => {
                let (s, c) = crate::trig::sin_cos(q);
                let e = &xt.e;
                // E = R(a, q)ᵀ E_T; rows of E_T mix for coordinate axes.
                let e_new = match axis {
                    Axis::X => Matrix3::from_rows(&[e.row(0).into_owned(), e.row(1) * c + e.row(2) * s, e.row(2) * c - e.row(1) * s]),
                    Axis::Y => Matrix3::from_rows(&[e.row(0) * c - e.row(2) * s, e.row(1).into_owned(), e.row(2) * c + e.row(0) * s]),
                    Axis::Z => Matrix3::from_rows(&[e.row(0) * c + e.row(1) * s, e.row(1) * c - e.row(0) * s, e.row(2).into_owned()]),
                    Axis::General(a) => axis_angle(a, q).tr_mul(e),
                };
                Transform { e: e_new, r: xt.r }
            }
            Joint::Prismatic(axis) => {
                let a = axis.vector();
                Transform { e: xt.e, r: xt.r + xt.e.tr_mul(&(a * q)) }
            }
        }
    }

    /// `S_iᵀ f`: a component pick for the coordinate axes. Does not allocate.
    #[inline(always)]
    pub(crate) fn s_dot(&self, f: &Force<T>) -> T {
        match self {
            Joint::Revolute(a) => axis_dot(a, &f.n),
            Joint::Prismatic(a) => axis_dot(a, &f.f),
        }
    }

    /// `S_i x`.
    #[inline(always)]
    pub(crate) fn s_scale(&self, x: T) -> Motion<T> {
        match self {
            Joint::Revolute(a) => Motion { w: axis_scale(a, x), v: Vector3::zeros() },
            Joint::Prismatic(a) => Motion { w: Vector3::zeros(), v: axis_scale(a, x) },
        }
    }

    /// `m ×ₘ (S_i x)`.
    #[inline(always)]
    pub(crate) fn cross_s(&self, m: &Motion<T>, x: T) -> Motion<T> {
        match self {
            // [ω; v] ×ₘ [a x; 0] = [ω × a x; v × a x]
            Joint::Revolute(a) => Motion { w: cross_axis(&m.w, a, x), v: cross_axis(&m.v, a, x) },
            // [ω; v] ×ₘ [0; a x] = [0; ω × a x]
            Joint::Prismatic(a) => Motion { w: Vector3::zeros(), v: cross_axis(&m.w, a, x) },
        }
    }

    /// `I S_i` for a rigid-body inertia: `[Ī a; −h × a]` (revolute) or `[h × a; m a]` (prismatic).
    #[inline(always)]
    pub(crate) fn inertia_s(&self, inertia: &RigidInertia<T>) -> Force<T> {
        match self {
            Joint::Revolute(a) => Force { n: axis_column(a, &inertia.i), f: -cross_axis(&inertia.h, a, T::one()) },
            Joint::Prismatic(a) => Force { n: cross_axis(&inertia.h, a, T::one()), f: axis_scale(a, inertia.m) },
        }
    }

    /// `X⁻¹ S_i` for `x = ⁱX_A`: the motion subspace in A coordinates,
    /// `[Eᵀa; r × Eᵀa]` (revolute) or `[0; Eᵀa]` (prismatic).
    #[inline(always)]
    pub(crate) fn s_to_parent(&self, x: &Transform<T>) -> Motion<T> {
        match self {
            Joint::Revolute(a) => {
                let w = axis_row(a, &x.e);
                Motion { w, v: x.r.cross(&w) }
            }
            Joint::Prismatic(a) => Motion { w: Vector3::zeros(), v: axis_row(a, &x.e) },
        }
    }

    /// `Iᴬ S_i`: a column of `Iᴬ` for the coordinate axes.
    #[inline(always)]
    pub(crate) fn articulated_s(&self, ia: &ArticulatedInertia<T>) -> Force<T> {
        match self {
            // [A B; Bᵀ C] [a; 0] = [A a; Bᵀ a]
            Joint::Revolute(a) => Force { n: axis_column(a, &ia.a), f: axis_row(a, &ia.b) },
            // [A B; Bᵀ C] [0; a] = [B a; C a]
            Joint::Prismatic(a) => Force { n: axis_column(a, &ia.b), f: axis_column(a, &ia.c) },
        }
    }
}

/// Joint limits as given in the robot description (informative: the dynamics ignores them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Velocity limit (rad/s or m/s); 0 if not given.
    pub velocity: f64,
    /// Effort limit (N·m or N); 0 if not given.
    pub effort: f64,
}

/// One joint as given to the builder (URDF-like: joint frame = child link frame).
#[derive(Clone, Debug)]
pub struct JointSpec {
    /// Joint name (unique).
    pub name: String,
    /// Joint type.
    pub kind: JointType,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// Pose of the joint frame in the parent link frame at zero joint position
    /// (URDF `<origin>`): rotation (columns: joint axes in parent coordinates) and position.
    pub origin_rotation: Matrix3<f64>,
    /// Position of the joint frame origin in the parent link frame.
    pub origin_position: Vector3<f64>,
    /// Joint axis in the joint frame (need not be normalised; must not be zero for a movable joint).
    pub axis: Vector3<f64>,
    /// Optional limits.
    pub limits: Option<JointLimits>,
}

/// Incrementally describes a tree of links and joints; [`ModelBuilder::build`] validates it.
#[derive(Clone, Debug, Default)]
pub struct ModelBuilder {
    links: Vec<(String, RigidInertia<f64>, Option<LinkInertia>)>,
    link_index: HashMap<String, usize>,
    joints: Vec<JointSpec>,
    joint_names: HashMap<String, usize>,
    gravity: Option<Vector3<f64>>,
    /// (follower, leader, multiplier, offset), as added.
    mimics: Vec<(String, String, f64, f64)>,
}

/// Inertia of a link as given: mass, centre of mass and inertia at the centre of mass, in
/// the link frame.
#[derive(Clone, Copy, Debug)]
pub struct LinkInertia {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, link-frame axes (kg·m²).
    pub inertia: Matrix3<f64>,
}

impl LinkInertia {
    /// The tensor test [`ModelBuilder::build`] applies to every moving link: symmetric,
    /// positive semi-definite at the centre of mass and satisfying the triangle inequality,
    /// to a relative tolerance of 1e-9. `link` only names it in the error.
    ///
    /// # Errors
    /// [`ModelError::BadInertia`] naming the link and the principal moments.
    pub fn check_tensor(&self, link: &str) -> Result<(), ModelError> {
        validate_tensor(link, self)
    }
}

impl ModelBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets gravity in the root frame (default [`STANDARD_GRAVITY`]).
    pub fn gravity(&mut self, g: Vector3<f64>) -> &mut Self {
        self.gravity = Some(g);
        self
    }

    /// Adds a link; `None` inertia means massless (allowed for links that carry no moving
    /// subtree alone). Finite values and mass ≥ 0 are checked here; the inertia tensor is
    /// checked by [`ModelBuilder::build`] for every link that moves: symmetric, positive
    /// semi-definite at the centre of mass (a point mass or a thin rod are valid limits) and
    /// satisfying the triangle inequality. Links welded to the fixed base never enter the
    /// dynamics; an invalid tensor there is reported by [`Model::notes`] instead.
    pub fn add_link(&mut self, name: &str, inertia: Option<LinkInertia>) -> Result<&mut Self, ModelError> {
        if self.link_index.contains_key(name) {
            return Err(ModelError::DuplicateLink { link: name.to_string() });
        }
        let ri = match inertia {
            None => RigidInertia::zero(),
            Some(li) => {
                validate_values(name, &li)?;
                RigidInertia::from_com(li.mass, li.com, li.inertia)
            }
        };
        self.link_index.insert(name.to_string(), self.links.len());
        self.links.push((name.to_string(), ri, inertia));
        Ok(self)
    }

    /// Adds a joint between two links (which may be added before or after).
    pub fn add_joint(&mut self, spec: JointSpec) -> Result<&mut Self, ModelError> {
        if self.joint_names.contains_key(&spec.name) {
            return Err(ModelError::DuplicateJoint { joint: spec.name });
        }
        let finite = spec.origin_position.iter().chain(spec.origin_rotation.iter()).chain(spec.axis.iter()).all(|x| x.is_finite());
        if !finite {
            return Err(ModelError::NonFinite { what: format!("joint `{}` origin or axis", spec.name) });
        }
        if spec.kind != JointType::Fixed && spec.axis.norm() < 1e-12 {
            return Err(ModelError::ZeroAxis { joint: spec.name });
        }
        self.joint_names.insert(spec.name.clone(), self.joints.len());
        self.joints.push(spec);
        Ok(self)
    }

    /// Makes joint `follower` follow joint `leader`: `q_follower = multiplier · q_leader +
    /// offset` (URDF `<mimic>`). The follower then has no degree of freedom of its own: the
    /// model's coordinates are the independent joints only ([`crate::mimic`]); a chain of
    /// mimics resolves to its root leader. Both joints must be movable; checked by
    /// [`ModelBuilder::build`].
    ///
    /// # Errors
    /// [`ModelError::NonFinite`] for a non-finite multiplier or offset;
    /// [`ModelError::BadMimic`] when the follower already has a leader or is its own leader.
    pub fn add_mimic(&mut self, follower: &str, leader: &str, multiplier: f64, offset: f64) -> Result<&mut Self, ModelError> {
        if !multiplier.is_finite() || !offset.is_finite() {
            return Err(ModelError::NonFinite { what: format!("mimic of joint `{follower}`") });
        }
        let bad = |reason: &str| Err(ModelError::BadMimic { joint: follower.to_string(), reason: reason.to_string() });
        if follower == leader {
            return bad("a joint cannot mimic itself");
        }
        if self.mimics.iter().any(|(f, ..)| f == follower) {
            return bad("it already mimics another joint");
        }
        self.mimics.push((follower.to_string(), leader.to_string(), multiplier, offset));
        Ok(self)
    }

    /// Validates the tree, merges fixed joints and returns the model.
    pub fn build(&self) -> Result<Model<f64>, ModelError> {
        let nl = self.links.len();
        if nl == 0 {
            return Err(ModelError::Empty);
        }
        // Parent joint of every link; children per link.
        let mut parent_joint: Vec<Option<usize>> = vec![None; nl];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); nl];
        for (j, js) in self.joints.iter().enumerate() {
            let p = *self
                .link_index
                .get(&js.parent)
                .ok_or_else(|| ModelError::UnknownLink { joint: js.name.clone(), link: js.parent.clone() })?;
            let c = *self
                .link_index
                .get(&js.child)
                .ok_or_else(|| ModelError::UnknownLink { joint: js.name.clone(), link: js.child.clone() })?;
            if let Some(other) = parent_joint[c] {
                return Err(ModelError::TwoParents { link: js.child.clone(), joints: [self.joints[other].name.clone(), js.name.clone()] });
            }
            parent_joint[c] = Some(j);
            children[p].push(j);
        }
        let roots: Vec<usize> = (0..nl).filter(|&l| parent_joint[l].is_none()).collect();
        if roots.is_empty() {
            return Err(ModelError::Cycle { link: self.links[0].0.clone() });
        }
        if roots.len() > 1 {
            return Err(ModelError::SeveralRoots { links: roots.iter().map(|&l| self.links[l].0.clone()).collect() });
        }
        let root = roots[0];

        // Depth-first traversal in declaration order. Each link maps to (body, pose of the link
        // frame in the body frame); body None is the fixed base.
        let mut out = Model::<f64>::empty(self.gravity.unwrap_or_else(|| Vector3::from(STANDARD_GRAVITY)));
        out.root_link = self.links[root].0.clone();
        let mut link_body: Vec<Option<(Option<usize>, Transform<f64>)>> = vec![None; nl];
        link_body[root] = Some((None, Transform::identity()));
        let mut base_inertia = self.links[root].1;
        let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
        let mut visited = 1usize;
        while let Some(j) = stack.pop() {
            let js = &self.joints[j];
            let p = self.link_index[&js.parent];
            let c = self.link_index[&js.child];
            let (pbody, p_pose) = link_body[p].expect("parent visited before child");
            // ᶜX_p (joint frame at q = 0 relative to the parent link frame), then relative to the parent body.
            let origin = Transform::from_pose(&js.origin_rotation, &js.origin_position);
            let x_tree = origin.compose(&p_pose);
            match js.kind {
                JointType::Fixed => {
                    // Merge the child link into the parent body: inertia to body coordinates.
                    let ri = self.links[c].1.transform_to_parent(&x_tree);
                    match pbody {
                        None => base_inertia = base_inertia.add(&ri),
                        Some(b) => out.inertia[b] = out.inertia[b].add(&ri),
                    }
                    link_body[c] = Some((pbody, x_tree));
                }
                JointType::Revolute | JointType::Prismatic => {
                    let a = js.axis.normalize();
                    let axis = classify_axis(&a);
                    let b = out.nb;
                    out.nb += 1;
                    out.parent.push(pbody);
                    out.x_tree.push(x_tree);
                    out.joint.push(if js.kind == JointType::Revolute { Joint::Revolute(axis) } else { Joint::Prismatic(axis) });
                    out.s.push(if js.kind == JointType::Revolute {
                        Motion::new(a, Vector3::zeros())
                    } else {
                        Motion::new(Vector3::zeros(), a)
                    });
                    out.inertia.push(self.links[c].1);
                    out.joint_names.push(js.name.clone());
                    out.body_links.push(self.links[c].0.clone());
                    out.limits.push(js.limits);
                    link_body[c] = Some((Some(b), Transform::identity()));
                }
            }
            out.link_frames.push((self.links[c].0.clone(), link_body[c].unwrap().0, link_body[c].unwrap().1));
            visited += 1;
            for &cj in children[c].iter().rev() {
                stack.push(cj);
            }
        }
        if visited != nl {
            let l = (0..nl).find(|&l| link_body[l].is_none()).unwrap();
            return Err(ModelError::Cycle { link: self.links[l].0.clone() });
        }
        for (l, lb) in link_body.iter().enumerate() {
            let (name, _, given) = &self.links[l];
            let Some(li) = given else { continue };
            match (lb.map(|(b, _)| b), validate_tensor(name, li)) {
                (_, Ok(())) => {}
                (Some(Some(_)), Err(e)) => return Err(e),
                (_, Err(e)) => out.notes.push(format!("{e} (welded to the fixed base: does not enter the dynamics)")),
            }
        }
        out.base_inertia = base_inertia;
        out.subtree_end = subtree_ends(&out.parent);
        out.check_moving_mass()?;
        out.dof_names = out.joint_names.clone();
        if !self.mimics.is_empty() {
            let coupling = self.resolve_mimics(&out.joint_names)?;
            out.dof_names = coupling.leader.iter().map(|&b| out.joint_names[b].clone()).collect();
            out.coupling = Some(coupling);
        }
        Ok(out)
    }
}

impl ModelBuilder {
    /// `q = G q_r + b` from the mimic relations: each body's root leader, with the composed
    /// multiplier and offset (`q_f = m₁(m₂ q_l + o₂) + o₁`).
    fn resolve_mimics(&self, body_joints: &[String]) -> Result<Coupling<f64>, ModelError> {
        let body_of: HashMap<&str, usize> = body_joints.iter().enumerate().map(|(i, n)| (n.as_str(), i)).collect();
        let nb = body_joints.len();
        // Direct leader of each body.
        let mut direct: Vec<Option<(usize, f64, f64)>> = vec![None; nb];
        for (f, l, m, o) in &self.mimics {
            let bad = |reason: String| ModelError::BadMimic { joint: f.clone(), reason };
            let movable = |name: &str| -> Result<usize, ModelError> {
                match body_of.get(name) {
                    Some(&b) => Ok(b),
                    None if self.joint_names.contains_key(name) => Err(bad(format!("joint `{name}` is fixed"))),
                    None => Err(bad(format!("joint `{name}` does not exist"))),
                }
            };
            let fb = movable(f)?;
            let lb = movable(l)?;
            direct[fb] = Some((lb, *m, *o));
        }
        let mut root = vec![0usize; nb];
        let mut multiplier = vec![1.0; nb];
        let mut offset = vec![0.0; nb];
        for i in 0..nb {
            let (mut cur, mut m, mut o) = (i, 1.0, 0.0);
            let mut steps = 0;
            while let Some((l, ml, ol)) = direct[cur] {
                // q_i = m q_cur + o, q_cur = ml q_l + ol
                o += m * ol;
                m *= ml;
                cur = l;
                steps += 1;
                if steps > nb {
                    return Err(ModelError::BadMimic { joint: body_joints[i].clone(), reason: "the mimic relations form a cycle".into() });
                }
            }
            root[i] = cur;
            multiplier[i] = m;
            offset[i] = o;
        }
        let leader: Vec<usize> = (0..nb).filter(|&i| root[i] == i).collect();
        let mut dof_of_root = vec![usize::MAX; nb];
        for (k, &b) in leader.iter().enumerate() {
            dof_of_root[b] = k;
        }
        let dof = root.iter().map(|&r| dof_of_root[r]).collect();
        Ok(Coupling { dof, multiplier, offset, leader })
    }
}

fn classify_axis(a: &Vector3<f64>) -> Axis<f64> {
    let eps = 1e-14;
    if (a - Vector3::x()).norm() < eps {
        Axis::X
    } else if (a - Vector3::y()).norm() < eps {
        Axis::Y
    } else if (a - Vector3::z()).norm() < eps {
        Axis::Z
    } else {
        Axis::General(*a)
    }
}

fn validate_values(link: &str, li: &LinkInertia) -> Result<(), ModelError> {
    if !li.mass.is_finite() || !li.com.iter().all(|x| x.is_finite()) || !li.inertia.iter().all(|x| x.is_finite()) {
        return Err(ModelError::NonFinite { what: format!("link `{link}` inertial") });
    }
    if li.mass < 0.0 {
        return Err(ModelError::NegativeMass { link: link.to_string(), mass: li.mass });
    }
    Ok(())
}

fn validate_tensor(link: &str, li: &LinkInertia) -> Result<(), ModelError> {
    let i = li.inertia;
    let scale = i.abs().max().max(f64::MIN_POSITIVE);
    if (i - i.transpose()).abs().max() > 1e-12 * scale {
        return Err(ModelError::BadInertia { link: link.to_string(), reason: "inertia matrix is not symmetric".into() });
    }
    if i.abs().max() == 0.0 {
        // A point mass (e.g. a force-torque sensor link of a vendor URDF) or a massless link.
        return Ok(());
    }
    let eig = SymmetricEigen::new(i).eigenvalues;
    // Rounding in the file (iCub's 1e-35 tensors) is not a negative moment.
    let tol = 1e-9 * scale + 1e-20;
    if eig.iter().any(|&e| e < -tol) {
        return Err(ModelError::BadInertia {
            link: link.to_string(),
            reason: format!(
                "inertia at the centre of mass must be positive (semi-)definite, principal moments {:.6e}, {:.6e}, {:.6e}",
                eig[0], eig[1], eig[2]
            ),
        });
    }
    for k in 0..3 {
        let others = eig[(k + 1) % 3] + eig[(k + 2) % 3];
        if eig[k] > others + tol {
            return Err(ModelError::BadInertia {
                link: link.to_string(),
                reason: format!("principal moments {:.6e}, {:.6e}, {:.6e} violate the triangle inequality", eig[0], eig[1], eig[2]),
            });
        }
    }
    Ok(())
}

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
