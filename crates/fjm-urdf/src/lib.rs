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

mod build;
pub mod error;
pub mod mesh;
mod options;
pub mod repair;
mod robot;
mod xml;

use std::path::Path;

use build::parse;
pub use error::UrdfError;
/// Drive data for one movable joint from the URDF's `<transmission>` elements (the one type
/// the plant's drive-file reader takes too).
pub use fjm_dynamics::DriveHint;
pub use options::{InertiaFill, LoadOptions, MimicMode};
pub use repair::{repair_inertia, InertiaRepair};
pub use robot::{CollisionGeometry, JointInfo, JointKind, LinkCollision, LinkVisual, Mimic, Robot, VisualMaterial};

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
