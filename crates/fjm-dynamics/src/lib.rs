//! # fjm-dynamics
//!
//! Rigid-body dynamics of fixed-base kinematic trees, generic over the scalar
//! (`T: RealField + Copy`; `f64` is the fast path, dual numbers give exact derivatives;
//! [`rnea_time_derivatives`] is f64 only):
//!
//! - [`rnea`]: inverse dynamics `τ = D(q) q̈ + C(q, q̇) q̇ + g(q)`
//! - [`rnea_time_derivatives`]: `τ`, `τ̇`, `τ̈` along a trajectory from `q … q⁗`, one f64 pass
//!   (second-order Taylor mode; equal to [`rnea`] on second-order dual numbers to rounding)
//! - [`crba`]: the joint-space mass matrix `D(q)`
//! - [`aba`]: forward dynamics `q̈ = D(q)⁻¹ (τ − C q̇ − g)` in O(n)
//! - [`coriolis_matrix`]: `C(q, q̇)` with `Ḋ − 2C` skew-symmetric
//! - [`gravity`] `g(q)`, [`bias`] `C q̇ + g`, [`kinetic_energy`], [`potential_energy`],
//!   [`forward_kinematics`]
//!
//! A [`Model`] is immutable and validated ([`ModelBuilder`]); a [`Workspace`] holds every
//! buffer, sized once. Mimic joints ([`ModelBuilder::add_mimic`]) follow their leader: the
//! model's coordinates are then the independent joints, `q = G q_r + b`, and every algorithm
//! returns the reduced quantities `Gᵀ D G`, `Gᵀ C G`, `Gᵀ g`, … ([`mimic`]). The hot calls do not allocate. Spatial vectors are ordered
//! `[angular; linear]` (Featherstone); see [`spatial`].
//!
//! ```
//! use fjm_dynamics::{ModelBuilder, JointSpec, JointType, LinkInertia, Workspace, rnea};
//! use nalgebra::{Matrix3, Vector3};
//! let mut b = ModelBuilder::new();
//! b.add_link("base", None).unwrap();
//! b.add_link("arm", Some(LinkInertia { mass: 1.0, com: Vector3::new(0.5, 0.0, 0.0),
//!     inertia: Matrix3::from_diagonal(&Vector3::new(1e-3, 0.02, 0.02)) })).unwrap();
//! b.add_joint(JointSpec { name: "shoulder".into(), kind: JointType::Revolute,
//!     parent: "base".into(), child: "arm".into(), origin_rotation: Matrix3::identity(),
//!     origin_position: Vector3::zeros(), axis: Vector3::y(), limits: None }).unwrap();
//! let model = b.build().unwrap();
//! let mut ws = Workspace::new(&model);
//! let mut tau = [0.0];
//! rnea(&model, &mut ws, &[0.0], &[0.0], &[0.0], &mut tau);
//! // Holding a 1 kg point at 0.5 m against gravity about +y: τ = −m g l.
//! assert!((tau[0] - (-9.81 * 0.5)).abs() < 1e-12);
//! ```

#![warn(missing_docs)]
// The algorithms index bodies by i, λ(i) and S_i as RBDA does; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod algorithms;
pub mod drive_hint;
pub mod error;
mod fused;
pub mod linalg;
pub mod mimic;
pub mod model;
pub mod random;
pub mod spatial;
mod trig;
pub mod workspace;

pub use algorithms::{
    aba, bias, coriolis_matrix, crba, forward_kinematics, gravity, kinetic_energy, potential_energy, rnea, rnea_time_derivatives,
    TaylorWorkspace,
};
pub use drive_hint::DriveHint;
pub use error::ModelError;
pub use mimic::Coupling;
pub use model::{Axis, Joint, JointLimits, JointSpec, JointType, LinkInertia, Model, ModelBuilder, STANDARD_GRAVITY};
pub use spatial::{ArticulatedInertia, Force, Motion, RigidInertia, Transform};
pub use workspace::Workspace;
