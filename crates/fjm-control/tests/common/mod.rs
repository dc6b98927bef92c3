//! Shared test fixtures: planar2 (robots/planar2/README.md) from fjm-testkit, and its
//! benchmark reference.
#![allow(dead_code, unused_imports)]

use fjm_control::{LinkTrajectory, Signal};
use fjm_plant::Drive;

pub use fjm_testkit::models::one_link;

/// planar2's rigid arm with the link masses scaled by `mass_scale`.
pub fn planar2(mass_scale: f64) -> fjm_dynamics::Model<f64> {
    fjm_testkit::models::planar2_rigid_scaled(mass_scale)
}

/// planar2's benchmark drives with the stiffness scaled by `ks_scale` and both dampings by
/// `damping_scale`.
pub fn drives(ks_scale: f64, damping_scale: f64) -> Vec<Drive> {
    vec![fjm_testkit::models::planar2_drive(ks_scale, damping_scale); 2]
}

/// The benchmark reference of scenarios/planar2_tracking.toml.
pub fn trajectory() -> LinkTrajectory {
    LinkTrajectory::Signals {
        joints: vec![
            Signal::Sine { amplitude: 0.5, omega: 1.0, phase: 0.0, offset: 0.0 },
            Signal::Sine { amplitude: 0.4, omega: 1.3, phase: 0.5, offset: 0.0 },
        ],
    }
}
