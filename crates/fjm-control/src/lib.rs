//! # fjm-control
//!
//! Controllers for flexible-joint manipulators behind one [`Controller`] trait:
//! the [`rafsmc`] (robust-adaptive finite-time sliding mode control, made well-posed for n
//! joints — docs/deviations.md §3), and the [`baselines`] (boundary-layer SMC, PD + gravity
//! compensation, composite control). The [`reference`] module makes the desired states, the
//! [`surface`] module designs C, [`spec`] builds a controller from scenario data ([`kind`]
//! names the built-in kinds and presets), [`signals`]
//! says what a controller's diagnostics and internal states mean.

#![warn(missing_docs)]

pub mod baselines;
pub mod config;
pub mod controller;
pub mod coordinates;
pub mod error;
pub mod kind;
pub mod rafsmc;
pub mod reference;
pub mod sampled_check;
pub mod sig_power;
pub mod signals;
pub mod spec;
pub mod surface;

pub use baselines::{BlSmc, BlSmcConfig, Composite, CompositeConfig, PdConfig, PdGravity};
pub use config::{ControllerConfig, CustomSpec, DesignContext};
pub use controller::{Controller, ReferenceSample};
pub use coordinates::Coordinates;
pub use error::ControlError;
pub use kind::{preset_names, ControllerKind};
pub use rafsmc::{Adaptation, BoundFunction, Rafsmc, RafsmcConfig, Switching};
pub use reference::{ConsistentReference, ExplicitReference, LinkTrajectory, Reference, Signal, Waypoint};
pub use sampled_check::{numerical_law, sampled_loop_check, LinearLaw, SampledLoopReport, Verdict, MARGINAL_POLE_TS};
pub use signals::{EstimateKind, SignalLayout};
pub use spec::{build_controller, ControllerSpec};
pub use surface::{
    coupled_zero_dynamics, design_surface, link_rows, smooth_loop_report, SmoothLoopReport, SurfaceDesign, SurfaceSpec, DEFAULT_POLE_LIMIT,
    KAPPA_MAX,
};
