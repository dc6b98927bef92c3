//! # fjm-urdf
//!
//! URDF loader for fjm: [urdf-rs](https://crates.io/crates/urdf-rs) to a validated
//! [`fjm_dynamics::Model`], with strict, typed errors ([`UrdfError`]).
//!
//! Conventions (docs/math.md §0):
//! - the root link is the fixed base at the world origin; gravity (0, 0, −9.81) in its frame;
//! - `revolute` and `continuous` joints are one angle each (continuous = revolute without
//!   limits), `prismatic` one displacement, `fixed` joints are merged into the parent body
//!   with the exact inertia transfer; `floating`, `planar` and `spherical` are errors;
//! - the inertia is given at `<inertial><origin>` with its rpy applied; a missing
//!   `<inertial>` is zero mass (fine on a fixed link, an error when it leaves a moving
//!   subtree massless);
//! - a `<mimic>` on a movable joint makes it follow its leader, `q_f = multiplier · q_leader +
//!   offset`, with no degree of freedom of its own: the model's coordinates are the
//!   independent joints (chains of mimics resolve to the root leader; reduced dynamics in
//!   `fjm_dynamics::mimic`). [`MimicMode::Independent`] keeps every mimic joint an independent
//!   degree of freedom instead (Pinocchio's default), with a warning per joint. A `<mimic>` on
//!   a fixed joint is ignored; a `<mimic>` naming a joint that does not exist, itself or a
//!   fixed joint, and a cycle of mimics, are errors;
//! - `<collision>` and `<visual>` (with material colours) are read as plain data
//!   ([`Robot::collisions`], [`Robot::visuals`]; [`mesh`] resolves mesh file names);
//! - meshes, `package://` references, `<gazebo>` and `<dynamics>` do not enter the rigid
//!   dynamics; `<transmission>` only yields [`DriveHint`]s (Drake's `drake:rotor_inertia`,
//!   `drake:gear_ratio`, ROS `mechanicalReduction`).
//!
//! Before urdf-rs reads the file, a strict pass over the XML checks what urdf-rs accepts
//! silently: the root element, every number (NaN, infinity, stray tokens such as
//! `xyz="1 abc 2 3"`, which urdf-rs reads as `1 2 3`), required elements and attributes, and
//! whether `<inertial>` and `<limit>` are really present. Errors say where (element and line).
//!
//! ```
//! let robot = fjm_urdf::parse_urdf(r#"
//!   <robot name="pendulum">
//!     <link name="base"/>
//!     <link name="arm">
//!       <inertial>
//!         <origin xyz="0.5 0 0" rpy="0 0 0"/>
//!         <mass value="1"/>
//!         <inertia ixx="1e-3" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
//!       </inertial>
//!     </link>
//!     <joint name="shoulder" type="continuous">
//!       <parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
//!     </joint>
//!   </robot>"#).unwrap();
//! assert_eq!(robot.model.nv(), 1);
//! assert_eq!(robot.model.joint_names(), ["shoulder"]);
//! assert!(robot.warnings.is_empty());
//!
//! let err = fjm_urdf::parse_urdf(r#"<robot name="r"><link name="a"/>
//!   <joint name="j" type="floating"><parent link="a"/><child link="b"/></joint>
//!   <link name="b"/></robot>"#).unwrap_err();
//! assert!(matches!(err, fjm_urdf::UrdfError::UnsupportedJoint { .. }));
//! assert!(err.to_string().contains("`j`"));
//! ```

#![warn(missing_docs)]

pub mod error;
pub mod mesh;
pub mod repair;
mod xml;

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use fjm_dynamics::spatial::rpy;
use fjm_dynamics::{JointLimits, JointSpec, JointType, LinkInertia, Model, ModelBuilder};
use nalgebra::{Matrix3, Vector3};

pub use error::UrdfError;
pub use repair::{repair_inertia, InertiaRepair};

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
    /// The file it came from ([`load_urdf`]); `None` for [`parse_urdf`].
    pub source: Option<PathBuf>,
    /// Every `<collision>` element, as written (plain data; `fjm-collision` makes shapes).
    pub collisions: Vec<LinkCollision>,
    /// Every `<visual>` element that reads (plain data, for drawing; a bad one is a warning),
    /// in document order, with the colour of a material referenced by name resolved.
    pub visuals: Vec<LinkVisual>,
    /// Links without `<inertial>` whose mass properties were filled in by
    /// [`parse_urdf_filling_inertia`] (empty otherwise), in document order.
    pub filled_inertia: Vec<String>,
    /// Links whose physically impossible inertia tensor was replaced
    /// ([`LoadOptions::repair_inertia`]; empty otherwise), in document order.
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

/// Drive data for one movable joint from the URDF's `<transmission>` elements (the one type
/// the plant's drive-file reader takes too).
pub use fjm_dynamics::DriveHint;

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

/// A `<mimic>` element as written (enforced unless [`MimicMode::Independent`]).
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

/// What a `<mimic>` on a movable joint does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MimicMode {
    /// The joint follows its leader (one degree of freedom for the group; the default).
    #[default]
    Follow,
    /// The joint stays an independent degree of freedom; a warning per joint says the
    /// constraint is not enforced (Pinocchio's default parser).
    Independent,
}

impl std::str::FromStr for MimicMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "follow" => Ok(MimicMode::Follow),
            "independent" => Ok(MimicMode::Independent),
            other => Err(format!("unknown mimic mode `{other}` (expected \"follow\" or \"independent\")")),
        }
    }
}

/// Opt-ins of the loader (all off by default: the strict behaviour of [`parse_urdf`]).
#[derive(Clone, Copy, Default)]
pub struct LoadOptions<'a> {
    /// Whether mimic joints follow their leader (default) or stay independent.
    pub mimic: MimicMode,
    /// Mass properties for links without `<inertial>` (see [`parse_urdf_filling_inertia`]).
    pub fill: Option<InertiaFill<'a>>,
    /// Replace every inertia tensor the model builder would refuse (not positive definite,
    /// triangle inequality violated) by the nearest physically consistent one
    /// ([`repair_inertia`]); each change is listed in [`Robot::repaired_inertia`] and as a
    /// warning naming the link, with the old and new principal moments.
    pub repair_inertia: bool,
}

impl fmt::Debug for LoadOptions<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LoadOptions")
            .field("mimic", &self.mimic)
            .field("fill", &self.fill.is_some())
            .field("repair_inertia", &self.repair_inertia)
            .finish()
    }
}

/// Reads and loads a URDF file. See [`parse_urdf`].
///
/// # Errors
/// [`UrdfError::Io`] when the file cannot be read; otherwise as [`parse_urdf`].
pub fn load_urdf(path: &Path) -> Result<Robot, UrdfError> {
    let text = read_text(path)?;
    let mut robot = parse_urdf(&text)?;
    robot.source = Some(path.to_path_buf());
    Ok(robot)
}

/// Loads a URDF document from a string into a validated model.
///
/// # Errors
/// Any [`UrdfError`] but `Io`: the first problem found, naming its link, joint or element.
pub fn parse_urdf(xml: &str) -> Result<Robot, UrdfError> {
    parse(xml, LoadOptions::default())
}

/// [`parse_urdf`] with opt-ins ([`LoadOptions`]).
///
/// # Errors
/// As [`parse_urdf`].
pub fn parse_urdf_with(xml: &str, options: LoadOptions<'_>) -> Result<Robot, UrdfError> {
    parse(xml, options)
}

/// [`load_urdf`] with opt-ins ([`LoadOptions`]).
///
/// # Errors
/// As [`load_urdf`].
pub fn load_urdf_with(path: &Path, options: LoadOptions<'_>) -> Result<Robot, UrdfError> {
    let text = read_text(path)?;
    let mut robot = parse(&text, options)?;
    robot.source = Some(path.to_path_buf());
    Ok(robot)
}

/// Mass properties for a link without `<inertial>`, from its name and its `<collision>`
/// elements; `None` leaves the link massless.
pub type InertiaFill<'a> = &'a dyn Fn(&str, &[LinkCollision]) -> Option<LinkInertia>;

/// [`parse_urdf`], but a link without `<inertial>` gets the mass properties `fill` returns
/// (opt-in, e.g. `fjm_collision::inertia_from_geometry`); [`Robot::filled_inertia`] names
/// the links filled, and a warning per link says so.
///
/// # Errors
/// As [`parse_urdf`].
pub fn parse_urdf_filling_inertia(xml: &str, fill: InertiaFill<'_>) -> Result<Robot, UrdfError> {
    parse(xml, LoadOptions { fill: Some(fill), ..LoadOptions::default() })
}

/// [`load_urdf`] with [`parse_urdf_filling_inertia`].
///
/// # Errors
/// As [`load_urdf`].
pub fn load_urdf_filling_inertia(path: &Path, fill: InertiaFill<'_>) -> Result<Robot, UrdfError> {
    let text = read_text(path)?;
    let mut robot = parse(&text, LoadOptions { fill: Some(fill), ..LoadOptions::default() })?;
    robot.source = Some(path.to_path_buf());
    Ok(robot)
}

fn read_text(path: &Path) -> Result<String, UrdfError> {
    let bytes = std::fs::read(path).map_err(|source| UrdfError::Io { path: path.to_path_buf(), source })?;
    String::from_utf8(bytes)
        .map_err(|e| UrdfError::Xml { message: format!("not a text file: invalid UTF-8 at byte {}", e.utf8_error().valid_up_to()) })
}

fn parse(xml: &str, options: LoadOptions<'_>) -> Result<Robot, UrdfError> {
    let fill = options.fill;
    let (text, mut warnings) = xml::normalise(xml)?;
    let doc = xml::document(&text)?;
    let facts = xml::prepass(&doc)?;
    warnings.extend(facts.warnings.iter().cloned());
    let u = urdf_rs::read_from_string(&xml::for_urdf_rs(&doc, &text))
        .map_err(|e| UrdfError::Xml { message: format!("urdf-rs cannot read the document: {}", e.to_string().replace('\n', " ")) })?;
    if u.links.len() != facts.links.len() || u.joints.len() != facts.joints.len() {
        return Err(UrdfError::Xml {
            message: format!(
                "urdf-rs read {} links and {} joints, the XML has {} and {}",
                u.links.len(),
                u.joints.len(),
                facts.links.len(),
                facts.joints.len()
            ),
        });
    }

    let collisions: Vec<LinkCollision> = facts.links.iter().flat_map(|lf| lf.collisions.iter().cloned()).collect();
    let mut visuals: Vec<LinkVisual> = facts.links.iter().flat_map(|lf| lf.visuals.iter().cloned()).collect();
    for m in visuals.iter_mut().filter_map(|v| v.material.as_mut()) {
        if m.rgba.is_none() {
            m.rgba = m.name.as_ref().and_then(|n| facts.materials.iter().find(|(k, _)| k == n)).map(|(_, c)| *c);
        }
    }
    let mut filled_inertia = Vec::new();
    let mut repaired_inertia = Vec::new();
    let mut b = ModelBuilder::new();
    for (l, lf) in u.links.iter().zip(&facts.links) {
        let inertia = if lf.has_inertial {
            let mut li = link_inertia(&l.inertial);
            if options.repair_inertia {
                if let Some(r) = repair_inertia(&l.name, &mut li) {
                    repaired_inertia.push(r);
                }
            }
            Some(li)
        } else {
            match fill.and_then(|f| f(&l.name, &lf.collisions)) {
                Some(i) => {
                    filled_inertia.push(l.name.clone());
                    Some(i)
                }
                None => None,
            }
        };
        b.add_link(&l.name, inertia)?;
    }
    for (j, jf) in u.joints.iter().zip(&facts.joints) {
        let spec = joint_spec(j, jf.has_limit, &mut warnings)?;
        b.add_joint(spec)?;
    }
    check_mimics(&u.joints, options.mimic, &mut b, &mut warnings)?;
    let model = b.build()?;
    warnings.extend(model.notes().iter().cloned());
    for l in &filled_inertia {
        warnings.push(format!("link `{l}` has no <inertial>: mass properties computed from its collision geometry"));
    }
    for r in &repaired_inertia {
        warnings.push(r.to_string());
    }

    let by_name: HashMap<&str, &urdf_rs::Joint> = u.joints.iter().map(|j| (j.name.as_str(), j)).collect();
    let joints = model.body_joint_names().iter().filter_map(|n| by_name.get(n.as_str())).map(|j| joint_info(j)).collect::<Vec<_>>();
    let mut drive_hints = drive_hints(&model, &by_name, &facts.transmissions, &mut warnings)?;
    for h in &mut drive_hints {
        let has_limit = u.joints.iter().zip(&facts.joints).find(|(j, _)| j.name == h.joint).is_some_and(|(_, jf)| jf.has_limit);
        if let (true, Some(j)) = (has_limit, by_name.get(h.joint.as_str())) {
            let e = j.limit.effort;
            h.effort = (e.is_finite() && e > 0.0).then_some(e);
        }
    }
    Ok(Robot { name: u.name, model, joints, drive_hints, warnings, source: None, collisions, visuals, filled_inertia, repaired_inertia })
}

/// `<inertial>` to the builder's form: inertia rotated from the `<origin rpy>` frame to the
/// link frame, `I_link = R I_origin Rᵀ`, centre of mass at `<origin xyz>`.
fn link_inertia(inertial: &urdf_rs::Inertial) -> LinkInertia {
    let o = &inertial.origin;
    let r = rpy(o.rpy[0], o.rpy[1], o.rpy[2]);
    let i = &inertial.inertia;
    let i_origin = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
    LinkInertia { mass: inertial.mass.value, com: Vector3::from(o.xyz.0), inertia: r * i_origin * r.transpose() }
}

fn kind_name(t: &urdf_rs::JointType) -> &'static str {
    match t {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

fn joint_spec(j: &urdf_rs::Joint, has_limit: bool, warnings: &mut Vec<String>) -> Result<JointSpec, UrdfError> {
    let (kind, limited) = match j.joint_type {
        urdf_rs::JointType::Revolute => (JointType::Revolute, true),
        urdf_rs::JointType::Continuous => (JointType::Revolute, false),
        urdf_rs::JointType::Prismatic => (JointType::Prismatic, true),
        urdf_rs::JointType::Fixed => (JointType::Fixed, false),
        ref other => return Err(UrdfError::UnsupportedJoint { joint: j.name.clone(), kind: kind_name(other).to_string() }),
    };
    let limits = if !limited {
        None
    } else if !has_limit {
        warnings.push(format!(
            "joint `{}` is {} but has no <limit> (URDF requires one); treated as unlimited",
            j.name,
            kind_name(&j.joint_type)
        ));
        None
    } else {
        let l = &j.limit;
        if l.lower > l.upper {
            return Err(UrdfError::InvalidLimit {
                joint: j.name.clone(),
                reason: format!("lower must be ≤ upper, got lower = {}, upper = {}", l.lower, l.upper),
            });
        }
        for (what, v) in [("effort", l.effort), ("velocity", l.velocity)] {
            if v < 0.0 {
                return Err(UrdfError::InvalidLimit { joint: j.name.clone(), reason: format!("{what} must be ≥ 0, got {v}") });
            }
        }
        if l.lower == l.upper {
            warnings.push(format!(
                "joint `{}` <limit> has lower = upper = {} (lower/upper missing?): an empty range; the dynamics ignores it",
                j.name, l.lower
            ));
        }
        Some(JointLimits { lower: l.lower, upper: l.upper, velocity: l.velocity, effort: l.effort })
    };
    let axis = Vector3::from(j.axis.xyz.0);
    let norm = axis.norm();
    if kind != JointType::Fixed && norm > 1e-12 && (norm - 1.0).abs() > 1e-6 {
        warnings.push(format!(
            "joint `{}` <axis xyz=\"{} {} {}\"> is not a unit vector (length {norm}); normalised",
            j.name, axis[0], axis[1], axis[2]
        ));
    }
    let o = &j.origin;
    Ok(JointSpec {
        name: j.name.clone(),
        kind,
        parent: j.parent.link.clone(),
        child: j.child.link.clone(),
        origin_rotation: rpy(o.rpy[0], o.rpy[1], o.rpy[2]),
        origin_position: Vector3::from(o.xyz.0),
        axis,
        limits,
    })
}

/// The relation must name an existing movable joint other than itself; then it is given to
/// the builder ([`MimicMode::Follow`]) or only reported ([`MimicMode::Independent`]).
fn check_mimics(joints: &[urdf_rs::Joint], mode: MimicMode, b: &mut ModelBuilder, warnings: &mut Vec<String>) -> Result<(), UrdfError> {
    let by_name: HashMap<&str, &urdf_rs::Joint> = joints.iter().map(|j| (j.name.as_str(), j)).collect();
    for j in joints {
        let Some(m) = &j.mimic else { continue };
        if j.joint_type == urdf_rs::JointType::Fixed {
            continue;
        }
        let bad = |reason: &str| UrdfError::BadMimic { joint: j.name.clone(), mimicked: m.joint.clone(), reason: reason.into() };
        match by_name.get(m.joint.as_str()) {
            None => return Err(UrdfError::UnknownMimicJoint { joint: j.name.clone(), mimicked: m.joint.clone() }),
            Some(t) if t.name == j.name => return Err(bad("a joint cannot mimic itself")),
            Some(t) if t.joint_type == urdf_rs::JointType::Fixed => return Err(bad("the mimicked joint is fixed")),
            Some(_) if mode == MimicMode::Follow => {
                b.add_mimic(&j.name, &m.joint, m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0))?;
            }
            Some(_) => warnings.push(format!(
                "joint `{}` mimics `{}` (multiplier {}, offset {}): loaded as an independent degree of freedom, \
                 the constraint is not enforced",
                j.name,
                m.joint,
                m.multiplier.unwrap_or(1.0),
                m.offset.unwrap_or(0.0)
            )),
        }
    }
    Ok(())
}

fn joint_info(j: &urdf_rs::Joint) -> JointInfo {
    let kind = match j.joint_type {
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        _ => JointKind::Revolute,
    };
    let axis = Vector3::from(j.axis.xyz.0);
    JointInfo {
        name: j.name.clone(),
        kind,
        parent_link: j.parent.link.clone(),
        child_link: j.child.link.clone(),
        axis: axis / axis.norm(),
        mimic: j.mimic.as_ref().map(|m| Mimic {
            joint: m.joint.clone(),
            multiplier: m.multiplier.unwrap_or(1.0),
            offset: m.offset.unwrap_or(0.0),
        }),
    }
}

/// Assigns the transmissions' drive data to the movable joints.
fn drive_hints(
    model: &Model<f64>,
    joints: &HashMap<&str, &urdf_rs::Joint>,
    transmissions: &[xml::TransmissionFacts],
    warnings: &mut Vec<String>,
) -> Result<Vec<DriveHint>, UrdfError> {
    let mut hints: Vec<DriveHint> =
        model.joint_names().iter().map(|n| DriveHint { joint: n.clone(), rotor_inertia: None, gear_ratio: None, effort: None }).collect();
    for t in transmissions {
        let err = |reason: String| UrdfError::Transmission { transmission: t.label.clone(), reason };
        let a = match t.actuators.as_slice() {
            [] => continue,
            [one] => one,
            many => {
                warnings.push(format!(
                    "transmission `{}` has {} actuators with drive data (a coupled transmission); ignored",
                    t.label,
                    many.len()
                ));
                continue;
            }
        };
        if let Some(ri) = a.rotor_inertia {
            if ri < 0.0 {
                return Err(err(format!("drake:rotor_inertia must be ≥ 0, got {ri}")));
            }
        }
        for (what, v) in [("drake:gear_ratio", a.gear_ratio), ("mechanicalReduction", a.reduction)] {
            if v == Some(0.0) {
                return Err(err(format!("{what} must not be 0")));
            }
        }
        let ratio = match (a.gear_ratio, a.reduction) {
            (Some(g), Some(r)) if g != r => {
                return Err(err(format!("drake:gear_ratio = {g} and mechanicalReduction = {r} disagree")));
            }
            (g, r) => g.or(r),
        };
        let joint = match t.joints.as_slice() {
            [] => {
                warnings.push(format!("transmission `{}` names no joint; its drive data is ignored", t.label));
                continue;
            }
            [one] => one,
            many => {
                warnings.push(format!(
                    "transmission `{}` couples {} joints ({}); its drive data is ignored",
                    t.label,
                    many.len(),
                    many.join(", ")
                ));
                continue;
            }
        };
        let Some(i) = model.joint_index(joint) else {
            if let Some(c) = model.body_index(joint).zip(model.coupling()) {
                let leader = &model.joint_names()[c.1.dof_of_body(c.0)];
                warnings.push(format!(
                    "transmission `{}` drives mimic joint `{joint}`, which follows `{leader}` and has no drive of its own; ignored",
                    t.label
                ));
                continue;
            }
            if joints.contains_key(joint.as_str()) {
                warnings.push(format!("transmission `{}` drives fixed joint `{joint}`; ignored", t.label));
                continue;
            }
            // Vendor files carry transmissions of joints cut away (the Talos arm): drive data
            // is optional, so this is a warning, not an error.
            warnings.push(format!("transmission `{}` names joint `{joint}`, which does not exist; ignored", t.label));
            continue;
        };
        let h = &mut hints[i];
        for (what, slot, new) in [("rotor inertia", &mut h.rotor_inertia, a.rotor_inertia), ("gear ratio", &mut h.gear_ratio, ratio)] {
            if let Some(v) = new {
                match *slot {
                    Some(old) if old != v => {
                        return Err(err(format!("joint `{joint}` already has {what} {old} from another transmission, got {v}")));
                    }
                    _ => *slot = Some(v),
                }
            }
        }
    }
    Ok(hints)
}
