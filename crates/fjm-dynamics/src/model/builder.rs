//! [`ModelBuilder`]: links and joints as a robot description gives them → a validated
//! [`Model`] (fixed joints merged with the exact inertia transfer, mimic joints resolved,
//! every inertia checked).

use std::collections::HashMap;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use super::joint::{classify_axis, Joint, JointType};
use super::{Model, STANDARD_GRAVITY};
use crate::error::ModelError;
use crate::mimic::Coupling;
use crate::spatial::{Motion, RigidInertia, Transform};

/// `i..end[i]` is the subtree of body `i` (bodies numbered depth-first, as the builder does).
pub(super) fn subtree_ends(parent: &[Option<usize>]) -> Vec<usize> {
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

pub(super) fn validate_values(link: &str, li: &LinkInertia) -> Result<(), ModelError> {
    if !li.mass.is_finite() || !li.com.iter().all(|x| x.is_finite()) || !li.inertia.iter().all(|x| x.is_finite()) {
        return Err(ModelError::NonFinite { what: format!("link `{link}` inertial") });
    }
    if li.mass < 0.0 {
        return Err(ModelError::NegativeMass { link: link.to_string(), mass: li.mass });
    }
    Ok(())
}

pub(super) fn validate_tensor(link: &str, li: &LinkInertia) -> Result<(), ModelError> {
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
