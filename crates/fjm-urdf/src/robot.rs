//! [`Robot`]: what a URDF file says, as plain data: the validated rigid-body model, the
//! movable joints as written, `<collision>` and `<visual>` elements, drive hints, warnings.

use std::fmt;
use std::path::PathBuf;

use fjm_dynamics::{DriveHint, Model};
use nalgebra::Vector3;

use crate::repair::InertiaRepair;

/// A robot loaded from URDF: the validated rigid-body model and what the file says besides.
#[derive(Clone, Debug)]
pub struct Robot {
    /// `<robot name>` (empty when missing; a warning says so).
    pub name: String,
    /// The rigid-body model (fixed joints merged).
    pub model: Model<f64>,
    /// One per movable joint, in body order (mimic followers included,
    /// `model.body_joint_names()`): the joint as the URDF describes it.
    pub joints: Vec<JointInfo>,
    /// One per degree of freedom, in the order of `q` (`model.joint_names()`; a mimic
    /// follower has none): drive data found in `<transmission>` elements.
    pub drive_hints: Vec<DriveHint>,
    /// Things that loaded but deserve a look (mimic joints kept independent, a
    /// revolute joint without `<limit>`, an axis that was not a unit vector, …).
    pub warnings: Vec<String>,
    /// The file it came from ([`load_urdf`](crate::load_urdf)); `None` for [`parse_urdf`](crate::parse_urdf).
    pub source: Option<PathBuf>,
    /// Every `<collision>` element, as written (plain data; `fjm-collision` makes shapes).
    pub collisions: Vec<LinkCollision>,
    /// Every `<visual>` element that reads (plain data, for drawing; a bad one is a warning),
    /// in document order, with the colour of a material referenced by name resolved.
    pub visuals: Vec<LinkVisual>,
    /// Links without `<inertial>` whose mass properties were filled in by
    /// [`parse_urdf_filling_inertia`](crate::parse_urdf_filling_inertia) (empty otherwise), in document order.
    pub filled_inertia: Vec<String>,
    /// Links whose physically impossible inertia tensor was replaced
    /// ([`LoadOptions::repair_inertia`](crate::LoadOptions::repair_inertia); empty otherwise), in document order.
    pub repaired_inertia: Vec<InertiaRepair>,
}

/// One `<collision>` element of a link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkCollision {
    /// The link it belongs to.
    pub link: String,
    /// `<collision name>`, when given.
    pub name: Option<String>,
    /// `<origin xyz>`: the shape frame's position in the link frame (m).
    pub xyz: [f64; 3],
    /// `<origin rpy>`: roll, pitch, yaw of the shape frame (rad).
    pub rpy: [f64; 3],
    /// The shape.
    pub geometry: CollisionGeometry,
}

/// One `<visual>` element of a link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkVisual {
    /// The link it belongs to.
    pub link: String,
    /// `<visual name>`, when given.
    pub name: Option<String>,
    /// `<origin xyz>`: the geometry frame's position in the link frame (m).
    pub xyz: [f64; 3],
    /// `<origin rpy>`: roll, pitch, yaw of the geometry frame (rad).
    pub rpy: [f64; 3],
    /// The geometry (the same kinds as a `<collision>`).
    pub geometry: CollisionGeometry,
    /// `<material>`, when given.
    pub material: Option<VisualMaterial>,
}

/// The `<material>` of a `<visual>`.
#[derive(Clone, Debug, PartialEq)]
pub struct VisualMaterial {
    /// `<material name>`.
    pub name: Option<String>,
    /// Red, green, blue, alpha in [0, 1]: the inline `<color rgba>`, else that of the
    /// top-level `<material>` of the same name; `None` when neither gives one.
    pub rgba: Option<[f64; 4]>,
    /// `<texture filename>`, as written (not read).
    pub texture: Option<String>,
}

/// A URDF geometry of a `<collision>` or `<visual>` (centred at its frame; a cylinder's axis
/// is z).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum CollisionGeometry {
    /// `<box size>`: full edge lengths (m).
    Box {
        /// Edge lengths along x, y, z.
        size: [f64; 3],
    },
    /// `<cylinder radius length>` about z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// `<sphere radius>`.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// `<mesh filename scale>`, unresolved (`package://`, relative or absolute).
    Mesh {
        /// As written.
        filename: String,
        /// Per-axis scale (1 1 1 when not given).
        scale: [f64; 3],
    },
}

/// The URDF type of a movable joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum JointKind {
    /// `revolute`: one angle, with limits.
    Revolute,
    /// `continuous`: one angle, no limits.
    Continuous,
    /// `prismatic`: one displacement.
    Prismatic,
}

impl fmt::Display for JointKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        })
    }
}

/// A `<mimic>` element as written (enforced unless [`MimicMode::Independent`](crate::MimicMode::Independent)).
#[derive(Clone, Debug, PartialEq)]
pub struct Mimic {
    /// The joint it follows.
    pub joint: String,
    /// `q = multiplier · q_joint + offset`; 1 when not given.
    pub multiplier: f64,
    /// 0 when not given.
    pub offset: f64,
}

/// A movable joint as the URDF describes it (the model has the numbers it needs; this is
/// for summaries and for tools that want the file's own names).
#[derive(Clone, Debug, PartialEq)]
pub struct JointInfo {
    /// Joint name.
    pub name: String,
    /// URDF type.
    pub kind: JointKind,
    /// `<parent link>` (may be a link merged into a body by a fixed joint).
    pub parent_link: String,
    /// `<child link>`.
    pub child_link: String,
    /// Unit joint axis in the joint frame.
    pub axis: Vector3<f64>,
    /// The `<mimic>`, if any.
    pub mimic: Option<Mimic>,
}
