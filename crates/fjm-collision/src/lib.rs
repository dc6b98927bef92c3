//! # fjm-collision
//!
//! Collision geometry of a robot along a run: the URDF's `<collision>` elements (read by
//! `fjm-urdf` as plain data) become [parry3d](https://parry.rs) shapes (f64 build) attached
//! to the bodies of the dynamics model; link poses come from
//! [`fjm_dynamics::forward_kinematics`] (no second kinematics code).
//!
//! - [`CollisionModel`]: shapes per link, the pairs to check (every pair of links on
//!   different, non-adjacent bodies — parent–child bodies and links welded together are
//!   skipped — minus pairs the user disables), and world obstacles ([`Obstacle`]).
//! - [`CollisionModel::check`]: one check at a configuration: the signed clearance of every
//!   pair (distance when apart, minus the penetration depth when in contact), the minimum
//!   and its pair, and the contacts. Pairs whose bounding spheres are farther apart than the
//!   smallest clearance found so far are skipped (exact: they can be neither the minimum nor
//!   in contact). Does not allocate while no pair is in contact (parry's
//!   penetration depth, EPA, allocates its own buffers).
//! - [`inertia_from_geometry`]: mass properties of a link from its collision shapes at a
//!   density (opt-in; for URDFs without `<inertial>`).
//!
//! Meshes: binary or ASCII STL, resolved from `package://`, `file://`, relative (to the URDF)
//! or absolute paths with a search path ([`CollisionOptions::mesh_paths`]), become the convex
//! hull of their vertices. A mesh that cannot be found or read is a warning that the link has
//! no collision shape from it (never a silent drop).
//!
//! ```
//! use fjm_collision::{CollisionModel, CollisionOptions, CollisionWorkspace};
//! let robot = fjm_urdf::parse_urdf(r#"
//!   <robot name="r">
//!     <link name="base"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
//!     <link name="a">
//!       <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
//!     </link>
//!     <link name="b">
//!       <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
//!       <collision><origin xyz="1 0 0"/><geometry><sphere radius="0.2"/></geometry></collision>
//!     </link>
//!     <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
//!     <joint name="j2" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
//!   </robot>"#).unwrap();
//! let cm = CollisionModel::new(&robot, &CollisionOptions::default()).unwrap();
//! let mut ws = CollisionWorkspace::new(&robot.model, &cm);
//! let c = cm.check(&robot.model, &mut ws, &[0.0, 0.0]);
//! // base sphere (r = 0.1) at the origin, link b's sphere (r = 0.2) at x = 1: 0.7 apart.
//! assert!((c.min_clearance - 0.7).abs() < 1e-12);
//! assert_eq!(cm.pair_names(c.closest.unwrap()), ("base".to_string(), "b".to_string()));
//! ```

#![warn(missing_docs)]

mod inertia;
mod mesh;
pub mod penetration;

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use fjm_dynamics::spatial::rpy;
use fjm_dynamics::{forward_kinematics, Model, Transform, Workspace};
use fjm_urdf::{CollisionGeometry, LinkCollision, Robot};
use nalgebra::{Matrix3, Vector3};
use parry3d_f64::math::{Matrix, Pose, Rotation, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;

pub use inertia::{inertia_from_geometry, shape_mass_properties};

/// Why a collision model cannot be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CollisionError {
    /// A disabled pair names a link the robot does not have.
    #[error("disabled pair [`{a}`, `{b}`]: link `{unknown}` does not exist")]
    UnknownLink {
        /// First link of the pair.
        a: String,
        /// Second link of the pair.
        b: String,
        /// The one that does not exist.
        unknown: String,
    },
    /// An SRDF that is not well-formed XML, or a `<disable_collisions>` without `link1`/`link2`.
    #[error("SRDF: {0}")]
    Srdf(String),
    /// An obstacle with a non-positive or non-finite size, or a zero plane normal.
    #[error("obstacle `{name}`: {reason}")]
    BadObstacle {
        /// The obstacle.
        name: String,
        /// What is wrong, with the value.
        reason: String,
    },
}

/// How meshes are found.
#[derive(Clone, Debug, Default)]
pub struct CollisionOptions {
    /// Directories searched for `package://PKG/REST` (as `DIR/PKG/REST` and `DIR/REST`) and
    /// for relative file names (after the URDF's own directory).
    pub mesh_paths: Vec<PathBuf>,
}

/// A world obstacle's shape (centred at its pose; a cylinder's axis is z, as in URDF).
#[derive(Clone, Debug, PartialEq)]
pub enum ObstacleShape {
    /// Full edge lengths (m).
    Box {
        /// Along x, y, z.
        size: [f64; 3],
    },
    /// A ball.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder about z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// The half-space `n·(p − p0) ≤ 0` below a plane through the pose's position with
    /// outward unit normal `normal` (in world coordinates; the rotation is ignored).
    Plane {
        /// Outward normal (normalised on construction).
        normal: [f64; 3],
    },
}

/// An obstacle fixed in the world frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Name in reports (`obstacle[k]` when the scenario gives none).
    pub name: String,
    /// Shape.
    pub shape: ObstacleShape,
    /// Position (m).
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    pub rpy: [f64; 3],
}

/// One collision shape attached to a body.
#[derive(Clone)]
struct LinkShape {
    link: String,
    body: Option<usize>,
    /// Shape pose in its body frame.
    local: Pose,
    shape: SharedShape,
    /// Bounding sphere in the shape frame: centre, radius.
    bound: (Vector, f64),
}

fn bound_of(shape: &SharedShape) -> (Vector, f64) {
    let b = shape.compute_local_bounding_sphere();
    (b.center, b.radius)
}

/// Which two things a pair is: shape indices `a < b` into the link shapes, or a link shape
/// and an obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pair {
    /// Two link shapes (indices into [`CollisionModel::shape_link`]).
    SelfPair(usize, usize),
    /// A link shape and an obstacle (index into [`CollisionModel::obstacles`]).
    Obstacle(usize, usize),
}

/// A pair in contact (signed clearance ≤ 0) at a check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The pair.
    pub pair: Pair,
    /// Penetration depth (m, ≥ 0).
    pub depth: f64,
}

/// The result of one check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Check {
    /// Smallest signed clearance over the pairs (m): the distance when apart, minus the
    /// penetration depth in contact; `+∞` when there is no pair.
    pub min_clearance: f64,
    /// The pair with the smallest clearance.
    pub closest: Option<Pair>,
    /// Number of pairs in contact (listed in [`CollisionWorkspace::contacts`]).
    pub n_contacts: usize,
    /// The deepest contact.
    pub deepest: Option<Contact>,
}

impl Check {
    /// Whether any pair is in contact.
    pub fn in_contact(&self) -> bool {
        self.n_contacts > 0
    }
}

/// Buffers for [`CollisionModel::check`], sized once.
#[derive(Clone, Debug)]
pub struct CollisionWorkspace {
    dynamics: Workspace<f64>,
    /// World pose per body (index 0: the base, then body i at i + 1).
    body_pose: Vec<Pose>,
    /// World pose per link shape.
    shape_pose: Vec<Pose>,
    /// World centre of each link shape's bounding sphere.
    shape_center: Vec<Vector>,
    contacts: Vec<Contact>,
}

impl CollisionWorkspace {
    /// Buffers for `model` and `cm`.
    pub fn new(model: &Model<f64>, cm: &CollisionModel) -> Self {
        let contacts = Vec::with_capacity(cm.self_pairs.len() + cm.obstacle_pairs.len());
        Self {
            dynamics: Workspace::new(model),
            body_pose: vec![Pose::IDENTITY; model.nb() + 1],
            shape_pose: vec![Pose::IDENTITY; cm.shapes.len()],
            shape_center: vec![Vector::ZERO; cm.shapes.len()],
            contacts,
        }
    }

    /// The contacts of the last check.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }
}

/// The robot's collision shapes, the pairs to check and the obstacles. Immutable once built.
#[derive(Clone)]
pub struct CollisionModel {
    shapes: Vec<LinkShape>,
    self_collision: bool,
    self_pairs: Vec<(usize, usize)>,
    obstacles: Vec<Obstacle>,
    obstacle_shapes: Vec<(Pose, SharedShape)>,
    /// World bounding sphere per obstacle (radius +∞ for a plane).
    obstacle_bounds: Vec<(Vector, f64)>,
    obstacle_pairs: Vec<(usize, usize)>,
    links: Vec<String>,
    parent: Vec<Option<usize>>,
    disabled: HashSet<(String, String)>,
    warnings: Vec<String>,
}

impl std::fmt::Debug for CollisionModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionModel")
            .field("shapes", &self.shapes.iter().map(|s| s.link.as_str()).collect::<Vec<_>>())
            .field("self_pairs", &self.self_pairs.len())
            .field("obstacles", &self.obstacles)
            .finish()
    }
}

/// nalgebra rotation matrix and translation to a parry pose.
pub(crate) fn pose(r: &Matrix3<f64>, p: &Vector3<f64>) -> Pose {
    let m = Matrix::from_cols_slice(r.as_slice());
    Pose::from_parts(Vector::new(p[0], p[1], p[2]), Rotation::from_mat3(&m).normalize())
}

/// Pose of frame B in A from the Plücker transform `ᴮX_A` (`E` = Rᵀ, `r` = B's origin in A).
fn pose_of(x: &Transform<f64>) -> Pose {
    pose(&x.e.transpose(), &x.r)
}

/// The shape frame in the link frame from `<origin>`; a URDF cylinder's axis is z, parry's y.
pub(crate) fn origin_pose(xyz: &[f64; 3], rpy_: &[f64; 3], geometry: &CollisionGeometry) -> Pose {
    let p = pose(&rpy(rpy_[0], rpy_[1], rpy_[2]), &Vector3::from(*xyz));
    match geometry {
        CollisionGeometry::Cylinder { .. } => p * Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2)),
        _ => p,
    }
}

impl CollisionModel {
    /// The collision shapes of `robot` (all pairs of non-adjacent bodies, self-collision on,
    /// no obstacles). Meshes that cannot be loaded become [`CollisionModel::warnings`].
    ///
    /// # Errors
    /// None at present for the robot itself (the URDF was checked by the loader); the result
    /// type leaves room for stricter mesh policies.
    pub fn new(robot: &Robot, options: &CollisionOptions) -> Result<Self, CollisionError> {
        let model = &robot.model;
        let mut links = vec![model.root_link().to_string()];
        let mut body_of = vec![(None, Transform::identity())];
        for (name, body, x) in model.link_frames() {
            links.push(name.clone());
            body_of.push((*body, *x));
        }
        let base_dir = robot.source.as_deref().and_then(Path::parent).map(Path::to_path_buf);
        let mut warnings = Vec::new();
        let mut shapes = Vec::new();
        for c in &robot.collisions {
            let Some(k) = links.iter().position(|l| *l == c.link) else { continue };
            let (body, x) = body_of[k];
            let Some(shape) = make_shape(c, base_dir.as_deref(), &options.mesh_paths, &mut warnings) else { continue };
            let local = pose_of(&x) * origin_pose(&c.xyz, &c.rpy, &c.geometry);
            let bound = bound_of(&shape);
            shapes.push(LinkShape { link: c.link.clone(), body, local, shape, bound });
        }
        let parent = (0..model.nb()).map(|i| model.parent(i)).collect();
        let mut cm = Self {
            shapes,
            self_collision: true,
            self_pairs: Vec::new(),
            obstacles: Vec::new(),
            obstacle_shapes: Vec::new(),
            obstacle_bounds: Vec::new(),
            obstacle_pairs: Vec::new(),
            links,
            parent,
            disabled: HashSet::new(),
            warnings,
        };
        cm.rebuild_pairs();
        Ok(cm)
    }

    fn adjacent(&self, a: Option<usize>, b: Option<usize>) -> bool {
        a == b || a.is_some_and(|i| self.parent[i] == b) || b.is_some_and(|i| self.parent[i] == a)
    }

    fn rebuild_pairs(&mut self) {
        self.self_pairs.clear();
        if self.self_collision {
            for a in 0..self.shapes.len() {
                for b in a + 1..self.shapes.len() {
                    let (sa, sb) = (&self.shapes[a], &self.shapes[b]);
                    if self.adjacent(sa.body, sb.body) || self.is_disabled(&sa.link, &sb.link) {
                        continue;
                    }
                    self.self_pairs.push((a, b));
                }
            }
        }
        self.obstacle_pairs.clear();
        for o in 0..self.obstacles.len() {
            for s in 0..self.shapes.len() {
                // The base does not move: its contact with an obstacle is a fact of the set-up.
                if self.shapes[s].body.is_some() {
                    self.obstacle_pairs.push((s, o));
                }
            }
        }
    }

    fn is_disabled(&self, a: &str, b: &str) -> bool {
        self.disabled.contains(&(a.to_string(), b.to_string())) || self.disabled.contains(&(b.to_string(), a.to_string()))
    }

    /// Turns self-collision checking on or off (obstacles are always checked).
    pub fn set_self_collision(&mut self, on: bool) -> &mut Self {
        self.self_collision = on;
        self.rebuild_pairs();
        self
    }

    /// Never checks the pair of links `a`, `b` (like SRDF `disable_collisions`).
    ///
    /// # Errors
    /// [`CollisionError::UnknownLink`] when a name is not a link of the robot.
    pub fn disable_pair(&mut self, a: &str, b: &str) -> Result<&mut Self, CollisionError> {
        for l in [a, b] {
            if !self.links.iter().any(|x| x == l) {
                return Err(CollisionError::UnknownLink { a: a.into(), b: b.into(), unknown: l.into() });
            }
        }
        self.disabled.insert((a.to_string(), b.to_string()));
        self.rebuild_pairs();
        Ok(self)
    }

    /// Disables the pairs of an SRDF's `<disable_collisions link1=".." link2=".."/>` elements
    /// (MoveIt's format) and returns how many. A pair naming a link this robot does not have
    /// is skipped with a warning ([`CollisionModel::warnings`]): SRDFs often cover a gripper
    /// or links cut from the URDF.
    ///
    /// # Errors
    /// [`CollisionError::Srdf`] for text that is not XML or an element without both links.
    pub fn disable_srdf(&mut self, srdf: &str) -> Result<usize, CollisionError> {
        let doc = roxmltree::Document::parse(srdf).map_err(|e| CollisionError::Srdf(format!("not well-formed XML: {e}")))?;
        let mut n = 0;
        for d in doc.descendants().filter(|n| n.has_tag_name("disable_collisions")) {
            let line = doc.text_pos_at(d.range().start).row;
            let (Some(a), Some(b)) = (d.attribute("link1"), d.attribute("link2")) else {
                return Err(CollisionError::Srdf(format!("<disable_collisions> (line {line}) needs link1 and link2")));
            };
            if let Some(unknown) = [a, b].into_iter().find(|l| !self.links.iter().any(|x| x == l)) {
                self.warnings.push(format!("SRDF <disable_collisions> (line {line}): link `{unknown}` does not exist; ignored"));
                continue;
            }
            self.disabled.insert((a.to_string(), b.to_string()));
            n += 1;
        }
        self.rebuild_pairs();
        Ok(n)
    }

    /// Adds a world obstacle.
    ///
    /// # Errors
    /// [`CollisionError::BadObstacle`] for a size that is not positive and finite, a
    /// non-finite pose or a zero plane normal.
    pub fn add_obstacle(&mut self, o: Obstacle) -> Result<&mut Self, CollisionError> {
        let bad = |reason: String| CollisionError::BadObstacle { name: o.name.clone(), reason };
        let positive = |what: &str, v: &[f64]| {
            if v.iter().all(|x| x.is_finite() && *x > 0.0) {
                Ok(())
            } else {
                Err(bad(format!("{what} must be positive and finite, got {v:?}")))
            }
        };
        if o.xyz.iter().chain(&o.rpy).any(|x| !x.is_finite()) {
            return Err(bad(format!("pose must be finite, got xyz {:?}, rpy {:?}", o.xyz, o.rpy)));
        }
        let mut at = pose(&rpy(o.rpy[0], o.rpy[1], o.rpy[2]), &Vector3::from(o.xyz));
        let shape = match &o.shape {
            ObstacleShape::Box { size } => {
                positive("size", size)?;
                SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)
            }
            ObstacleShape::Sphere { radius } => {
                positive("radius", &[*radius])?;
                SharedShape::ball(*radius)
            }
            ObstacleShape::Cylinder { radius, length } => {
                positive("radius", &[*radius])?;
                positive("length", &[*length])?;
                at *= Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2));
                SharedShape::cylinder(length / 2.0, *radius)
            }
            ObstacleShape::Plane { normal } => {
                let n = Vector::new(normal[0], normal[1], normal[2]);
                if !(n.length() > 1e-12 && n.is_finite()) {
                    return Err(bad(format!("plane normal must be non-zero and finite, got {normal:?}")));
                }
                at = Pose::from_translation(Vector::new(o.xyz[0], o.xyz[1], o.xyz[2]));
                SharedShape::halfspace(n.normalize())
            }
        };
        let bound = match o.shape {
            ObstacleShape::Plane { .. } => (Vector::ZERO, f64::INFINITY),
            _ => {
                let (c, r) = bound_of(&shape);
                (at.transform_point(c), r)
            }
        };
        self.obstacle_bounds.push(bound);
        self.obstacle_shapes.push((at, shape));
        self.obstacles.push(o);
        self.rebuild_pairs();
        Ok(self)
    }

    /// The obstacles, in the order added.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Number of link collision shapes.
    pub fn n_shapes(&self) -> usize {
        self.shapes.len()
    }

    /// The link of shape `s`.
    pub fn shape_link(&self, s: usize) -> &str {
        &self.shapes[s].link
    }

    /// Number of pairs one check computes (self pairs and link–obstacle pairs).
    pub fn n_pairs(&self) -> usize {
        self.self_pairs.len() + self.obstacle_pairs.len()
    }

    /// Links with at least one collision shape, in document order, without repeats.
    pub fn links_with_shapes(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for s in &self.shapes {
            if !out.contains(&s.link.as_str()) {
                out.push(&s.link);
            }
        }
        out
    }

    /// What was accepted with a warning (a mesh not found or not readable: the link has no
    /// collision shape from it).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The two names of a pair (link, link) or (link, obstacle).
    pub fn pair_names(&self, p: Pair) -> (String, String) {
        match p {
            Pair::SelfPair(a, b) => (self.shapes[a].link.clone(), self.shapes[b].link.clone()),
            Pair::Obstacle(s, o) => (self.shapes[s].link.clone(), self.obstacles[o].name.clone()),
        }
    }

    /// One check at configuration `q`: forward kinematics, then the signed clearance of
    /// every pair. The contacts are left in `ws` ([`CollisionWorkspace::contacts`]).
    /// Does not allocate while no pair is in contact (parry's EPA allocates for the
    /// penetration depth of each pair in contact).
    ///
    /// # Panics
    /// If `q.len() != nv` or `ws` was built for another model.
    pub fn check(&self, model: &Model<f64>, ws: &mut CollisionWorkspace, q: &[f64]) -> Check {
        assert_eq!(
            ws.shape_pose.len(),
            self.shapes.len(),
            "workspace built for {} shapes, model has {}",
            ws.shape_pose.len(),
            self.shapes.len()
        );
        forward_kinematics(model, &mut ws.dynamics, q);
        ws.body_pose[0] = Pose::IDENTITY;
        for i in 0..model.nb() {
            ws.body_pose[i + 1] = pose_of(ws.dynamics.body_transform(i));
        }
        for (s, shape) in self.shapes.iter().enumerate() {
            let body = shape.body.map_or(0, |i| i + 1);
            ws.shape_pose[s] = ws.body_pose[body] * shape.local;
            ws.shape_center[s] = ws.shape_pose[s].transform_point(shape.bound.0);
        }
        ws.contacts.clear();
        let mut out = Check { min_clearance: f64::INFINITY, closest: None, n_contacts: 0, deepest: None };
        // A pair whose bounding spheres are apart by more than the smallest clearance so far
        // (and by more than 0) can neither be the closest pair nor in contact: skipped.
        let far = |lb: f64, min: f64| lb > 0.0 && lb >= min;
        for &(a, b) in &self.self_pairs {
            let lb = ws.shape_center[a].distance(ws.shape_center[b]) - self.shapes[a].bound.1 - self.shapes[b].bound.1;
            if far(lb, out.min_clearance) {
                continue;
            }
            let d = signed_distance(&ws.shape_pose[a], &self.shapes[a].shape, &ws.shape_pose[b], &self.shapes[b].shape);
            record(&mut out, &mut ws.contacts, Pair::SelfPair(a, b), d);
        }
        for &(s, o) in &self.obstacle_pairs {
            let (p, shape) = &self.obstacle_shapes[o];
            let (c, r) = self.obstacle_bounds[o];
            let lb = ws.shape_center[s].distance(c) - self.shapes[s].bound.1 - r;
            if far(lb, out.min_clearance) {
                continue;
            }
            let d = match self.obstacles[o].shape {
                ObstacleShape::Plane { .. } => plane_distance(&ws.shape_pose[s], &self.shapes[s].shape, p, shape),
                _ => signed_distance(&ws.shape_pose[s], &self.shapes[s].shape, p, shape),
            };
            record(&mut out, &mut ws.contacts, Pair::Obstacle(s, o), d);
        }
        out
    }
}

/// Folds one pair's signed clearance `d` into the check.
fn record(out: &mut Check, contacts: &mut Vec<Contact>, pair: Pair, d: f64) {
    if d < out.min_clearance {
        out.min_clearance = d;
        out.closest = Some(pair);
    }
    if d <= 0.0 {
        let c = Contact { pair, depth: -d };
        contacts.push(c);
        out.n_contacts += 1;
        if out.deepest.is_none_or(|x| c.depth > x.depth) {
            out.deepest = Some(c);
        }
    }
}

/// Distance when apart, minus the penetration depth when overlapping (0 when touching).
pub fn signed_distance(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape) -> f64 {
    let d = query::distance(p1, s1.as_ref(), p2, s2.as_ref()).expect("parry supports distance between these convex shapes").distance;
    if d > 0.0 {
        return d;
    }
    match query::contact(p1, s1.as_ref(), p2, s2.as_ref(), 0.0).expect("parry supports contact between these convex shapes") {
        Some(c) => c.dist.min(0.0),
        // parry's EPA failed (it does on some deep box–box and hull overlaps): never a silent 0,
        // the support-function signed distance instead (penetration.rs).
        None => {
            // First parry again on the pair turned by 1e-9 rad (EPA fails on degenerate
            // configurations; the depth moves by ~1e-9 × the shape size), then the search.
            for axis in [Vector::X, Vector::Y, Vector::Z] {
                let turned = Pose::from_rotation(Rotation::from_scaled_axis(axis * 1e-9)) * *p2;
                if let Ok(Some(c)) = query::contact(p1, s1.as_ref(), &turned, s2.as_ref(), 0.0) {
                    return c.dist.min(0.0);
                }
            }
            penetration::support_signed_distance(p1, s1, p2, s2).min(0.0)
        }
    }
}

/// Signed distance of a convex shape to a half-space: `n·(s(−n) − p0)` with `s(−n)` the
/// shape's support point deepest along the inward normal (exact; parry's contact query
/// reports a wrong depth for a half-space in this configuration).
fn plane_distance(p1: &Pose, s1: &SharedShape, plane_pose: &Pose, plane: &SharedShape) -> f64 {
    let n = plane.as_halfspace().expect("a plane obstacle is a half-space").normal;
    let sm = s1.as_support_map().expect("link shapes are convex");
    let dir = p1.rotation.inverse() * (-n);
    let deepest = p1.transform_point(sm.local_support_point(dir));
    n.dot(deepest - plane_pose.translation)
}

/// The parry shape of one `<collision>`, or `None` with a warning.
fn make_shape(c: &LinkCollision, base_dir: Option<&Path>, mesh_paths: &[PathBuf], warnings: &mut Vec<String>) -> Option<SharedShape> {
    match &c.geometry {
        CollisionGeometry::Box { size } => Some(SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)),
        CollisionGeometry::Cylinder { radius, length } => Some(SharedShape::cylinder(length / 2.0, *radius)),
        CollisionGeometry::Sphere { radius } => Some(SharedShape::ball(*radius)),
        CollisionGeometry::Mesh { filename, scale } => match mesh::load_convex(filename, scale, base_dir, mesh_paths) {
            Ok(s) => Some(s),
            Err(why) => {
                warnings.push(format!("link `{}`: collision mesh `{filename}` {why}; the link has no collision shape from it", c.link));
                None
            }
        },
        _ => {
            warnings.push(format!("link `{}`: unsupported collision geometry; the link has no collision shape from it", c.link));
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Skipping pairs by bounding spheres changes nothing: the same minimum, pair and number
    /// of contacts as every pair computed exactly, on seeded Panda configurations.
    #[test]
    fn bounding_sphere_skip_is_exact() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf");
        let robot = fjm_urdf::load_urdf(&path).unwrap();
        let mut cm = CollisionModel::new(&robot, &CollisionOptions::default()).unwrap();
        cm.add_obstacle(Obstacle {
            name: "ball".into(),
            shape: ObstacleShape::Sphere { radius: 0.2 },
            xyz: [0.5, 0.0, 0.5],
            rpy: [0.0; 3],
        })
        .unwrap();
        let m = &robot.model;
        let mut ws = CollisionWorkspace::new(m, &cm);
        let mut rng = fjm_dynamics::random::SplitMix64::new(7);
        let mut far_pairs_exist = false;
        for _ in 0..200 {
            let q: Vec<f64> = (0..m.nv()).map(|i| m.limits(i).map_or(0.0, |l| rng.range(l.lower, l.upper))).collect();
            let c = cm.check(m, &mut ws, &q);
            let mut all: Vec<(f64, Pair)> = cm
                .self_pairs
                .iter()
                .map(|&(a, b)| {
                    let d = signed_distance(&ws.shape_pose[a], &cm.shapes[a].shape, &ws.shape_pose[b], &cm.shapes[b].shape);
                    (d, Pair::SelfPair(a, b))
                })
                .collect();
            for &(s, o) in &cm.obstacle_pairs {
                let (p, shape) = &cm.obstacle_shapes[o];
                all.push((signed_distance(&ws.shape_pose[s], &cm.shapes[s].shape, p, shape), Pair::Obstacle(s, o)));
            }
            let (dmin, pmin) = all.iter().copied().fold((f64::INFINITY, None), |acc, (d, p)| if d < acc.0 { (d, Some(p)) } else { acc });
            assert_eq!(c.min_clearance, dmin);
            assert_eq!(c.closest, pmin);
            assert_eq!(c.n_contacts, all.iter().filter(|(d, _)| *d <= 0.0).count());
            far_pairs_exist |= all.iter().filter(|(d, _)| *d > 0.3).count() > 0;
        }
        assert!(far_pairs_exist);
    }
}
