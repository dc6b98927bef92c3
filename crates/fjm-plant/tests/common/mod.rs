//! The test robots of fjm-testkit under the names these tests use.
#![allow(dead_code, unused_imports)]

pub use fjm_testkit::models::rotflex::{COM_HEIGHT as H, G, MASS as M, PIVOT_INERTIA as JARM};
pub use fjm_testkit::models::{joint, planar2, planar2_rigid, rod, rotflex_rigid};

/// The joint names of `model`.
pub fn names(model: &fjm_dynamics::Model<f64>) -> Vec<String> {
    model.joint_names().to_vec()
}
