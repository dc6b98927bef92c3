//! # fjm-collision
//!
//! Collision geometry of a robot along a run: the URDF's `<collision>` elements (read by
//! `fjm-urdf` as plain data) become [parry3d](https://parry.rs) shapes (f64 build) attached
//! to the bodies of the dynamics model; link poses come from
//! [`fjm_dynamics::forward_kinematics`] (no second kinematics code).
//!
//! - [`CollisionModelBuilder`] → [`CollisionModel`]: shapes per link, the pairs to check
//!   (every pair of links on different, non-adjacent bodies — parent–child bodies and links
//!   welded together are skipped — minus pairs the user or an SRDF disables), and world
//!   obstacles ([`Obstacle`]). The model is immutable once built, and a
//!   [`CollisionWorkspace`] made from it fits it for good.
//! - [`CollisionModel::check`]: one check at a configuration: the signed clearance of every
//!   pair (distance when apart, minus the penetration depth when in contact), the minimum
//!   and its pair, and the contacts; a non-finite configuration (a diverged state) is a
//!   [`CheckError`], not a panic. Pairs are first bounded by their bounding spheres and
//!   capsules: the pairs whose bounds overlap (the only ones that can be in contact) are
//!   computed first, and a pair whose bound is at least the smallest clearance found so far
//!   is skipped (exact: it can be neither the minimum nor in contact). One GJK per pair; for
//!   overlapping shapes parry's penetration solver (EPA) starts from GJK's simplex and keeps
//!   its buffers in the [`CollisionWorkspace`], so a check does not allocate once they have
//!   grown. Each of parry's answers is checked against the shapes' support functions (a
//!   lower and an upper bound that must agree to 1e-10 m); a GJK distance that stopped short
//!   is polished near its direction, and a contact answer that fails or does not hold up is
//!   replaced by the support-function signed distance ([`penetration`]): exact to 1e-9 m,
//!   never a silent depth of 0.
//! - [`inertia_from_geometry`]: mass properties of a link from its collision shapes at a
//!   density (opt-in; for URDFs without `<inertial>`).
//!
//! Meshes: STL (binary or ASCII), COLLADA (`.dae`) and OBJ, scaled by the URDF `scale`,
//! resolved from `package://`, `file://`, relative (to the URDF) or absolute paths with a
//! search path ([`CollisionOptions::mesh_paths`]), become the convex hull of their vertices. A mesh that cannot be found or read is a warning that the link has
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
//! let c = cm.check(&robot.model, &mut ws, &[0.0, 0.0]).unwrap();
//! // base sphere (r = 0.1) at the origin, link b's sphere (r = 0.2) at x = 1: 0.7 apart.
//! assert!((c.min_clearance - 0.7).abs() < 1e-12);
//! assert_eq!(cm.pair_names(c.closest.unwrap()), ("base".to_string(), "b".to_string()));
//! ```

#![warn(missing_docs)]

mod builder;
mod error;
mod inertia;
pub mod mesh;
mod model;
mod obstacle;
pub mod penetration;
mod query;
mod shape;
mod srdf;

pub use builder::CollisionModelBuilder;
pub use error::{CheckError, CollisionError};
pub use inertia::{inertia_from_geometry, shape_mass_properties};
pub use model::{CollisionModel, CollisionOptions, Pair};
pub use obstacle::{Obstacle, ObstacleShape};
pub use query::{signed_distance, Check, CollisionWorkspace, Contact, MAX_REACH};
