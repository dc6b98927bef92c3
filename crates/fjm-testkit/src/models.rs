//! The test robots, built in code (no file I/O, no URDF parser), one way each:
//!
//! - planar2, the 2-link benchmark arm of `robots/planar2/README.md`: two uniform rods in the
//!   vertical y-z plane, both joints about +x ([`planar2_rigid`], with the benchmark drives
//!   [`planar2`], scaled [`planar2_scaled`]);
//! - the rotflex link of `robots/rotflex/README.md` ([`rotflex_rigid`], the numbers in
//!   [`rotflex`]);
//! - small chains: one link with given mass properties ([`one_link`]), a chain of `n` rods
//!   ([`rod_chain`]), and the pieces [`joint`] and [`rod`].
//!
//! The crate's own tests check planar2 and its drives against the shipped
//! `robots/planar2/planar2.urdf` and `planar2.drives.toml`, so a test that uses these models
//! tests the robot users get. Assertions should read constants back from the model
//! (`p.drives()[i].stiffness`, `p.reduction()`), not from here.

use fjm_dynamics::{JointSpec, JointType, LinkInertia, Model, ModelBuilder};
use nalgebra::{Matrix3, Vector3};

/// The numbers of the planar2 benchmark (`robots/planar2/README.md`).
pub mod planar2_numbers {
    /// Link masses m1, m2 [kg].
    pub const MASS: [f64; 2] = [2.0, 1.5];
    /// Link lengths l1, l2 [m] (uniform rods along their local +y, COM mid-link).
    pub const LENGTH: [f64; 2] = [0.5, 0.4];
    /// Rotor inertia J [kg·m²], motor side.
    pub const ROTOR_INERTIA: f64 = 2e-5;
    /// Gear ratio N (r = 1/N).
    pub const GEAR_RATIO: f64 = 100.0;
    /// Joint stiffness Ks [N·m/rad], link side.
    pub const STIFFNESS: f64 = 2000.0;
    /// Motor damping B [N·m·s/rad], motor side.
    pub const MOTOR_DAMPING: f64 = 2e-5;
    /// Link damping b_l [N·m·s/rad], link side.
    pub const LINK_DAMPING: f64 = 0.05;
}

/// The rotflex link (`robots/rotflex/README.md`): revolute about +x, up at q = 0.
pub mod rotflex {
    /// Link mass m [kg].
    pub const MASS: f64 = 0.1;
    /// Pivot-to-COM distance h [m].
    pub const COM_HEIGHT: f64 = 0.15;
    /// Inertia about the pivot J_arm [kg·m²] (I_c,xx = J_arm − m h²).
    pub const PIVOT_INERTIA: f64 = 0.00352;
    /// Gravity used by the models [m/s²].
    pub const G: f64 = 9.81;
}

/// A revolute joint `name` from `parent` to `child` at `origin` (identity rotation) about `axis`,
/// without limits.
pub fn joint(name: &str, parent: &str, child: &str, origin: Vector3<f64>, axis: Vector3<f64>) -> JointSpec {
    JointSpec {
        name: name.into(),
        kind: JointType::Revolute,
        parent: parent.into(),
        child: child.into(),
        origin_rotation: Matrix3::identity(),
        origin_position: origin,
        axis,
        limits: None,
    }
}

/// A uniform rod along +y of length `l` and mass `m`: COM at l/2, I_c = m l²/12 about x and z,
/// a tiny 1e-6 m about its own axis (so the tensor is positive definite).
pub fn rod(m: f64, l: f64) -> LinkInertia {
    let i = m * l * l / 12.0;
    LinkInertia { mass: m, com: Vector3::new(0.0, l / 2.0, 0.0), inertia: Matrix3::from_diagonal(&Vector3::new(i, 1e-6 * m, i)) }
}

/// planar2's rigid arm with both link masses (and so their inertias) scaled by `mass_scale`;
/// links `base_link`, `link1`, `link2`, joints `shoulder`, `elbow` as in the URDF.
pub fn planar2_rigid_scaled(mass_scale: f64) -> Model<f64> {
    use planar2_numbers::{LENGTH, MASS};
    let mut b = ModelBuilder::new();
    b.add_link("base_link", None).unwrap();
    b.add_link("link1", Some(rod(MASS[0] * mass_scale, LENGTH[0]))).unwrap();
    b.add_link("link2", Some(rod(MASS[1] * mass_scale, LENGTH[1]))).unwrap();
    b.add_joint(joint("shoulder", "base_link", "link1", Vector3::zeros(), Vector3::x())).unwrap();
    b.add_joint(joint("elbow", "link1", "link2", Vector3::new(0.0, LENGTH[0], 0.0), Vector3::x())).unwrap();
    b.build().unwrap()
}

/// planar2's rigid arm.
pub fn planar2_rigid() -> Model<f64> {
    planar2_rigid_scaled(1.0)
}

/// The rotflex link as a rigid model (base `base`, link `arm`, joint `arm_joint`).
pub fn rotflex_rigid() -> Model<f64> {
    use rotflex::{COM_HEIGHT, MASS, PIVOT_INERTIA};
    let ic = PIVOT_INERTIA - MASS * COM_HEIGHT * COM_HEIGHT;
    one_link(LinkInertia {
        mass: MASS,
        com: Vector3::new(0.0, 0.0, COM_HEIGHT),
        inertia: Matrix3::from_diagonal(&Vector3::new(ic, ic, 1e-6)),
    })
}

/// One link `arm` with the given mass properties on a revolute joint `arm_joint` about x at
/// the base `base`.
pub fn one_link(inertia: LinkInertia) -> Model<f64> {
    let mut b = ModelBuilder::new();
    b.add_link("base", None).unwrap();
    b.add_link("arm", Some(inertia)).unwrap();
    b.add_joint(joint("arm_joint", "base", "arm", Vector3::zeros(), Vector3::x())).unwrap();
    b.build().unwrap()
}

/// A planar chain of `n` rods of mass `m` and length `l` (links `link1 … linkn`, joints
/// `j1 … jn`, all about +x, each at the tip of the previous rod).
pub fn rod_chain(n: usize, m: f64, l: f64) -> Model<f64> {
    let mut b = ModelBuilder::new();
    b.add_link("base", None).unwrap();
    for k in 1..=n {
        let parent = if k == 1 { "base".to_string() } else { format!("link{}", k - 1) };
        let origin = if k == 1 { Vector3::zeros() } else { Vector3::new(0.0, l, 0.0) };
        b.add_link(&format!("link{k}"), Some(rod(m, l))).unwrap();
        b.add_joint(joint(&format!("j{k}"), &parent, &format!("link{k}"), origin, Vector3::x())).unwrap();
    }
    b.build().unwrap()
}

#[cfg(feature = "plant")]
mod plants {
    use fjm_plant::{Drive, FjmModel, MotorTorqueDrive};

    use super::planar2_numbers::{GEAR_RATIO, LINK_DAMPING, MOTOR_DAMPING, ROTOR_INERTIA, STIFFNESS};

    /// planar2's benchmark drive (torque input, no input limit) with the stiffness scaled by
    /// `ks_scale` and both dampings (motor and link) by `damping_scale`.
    pub fn planar2_drive(ks_scale: f64, damping_scale: f64) -> Drive {
        Drive::motor_torque(MotorTorqueDrive {
            rotor_inertia: ROTOR_INERTIA,
            gear_ratio: GEAR_RATIO,
            stiffness: STIFFNESS * ks_scale,
            motor_damping: MOTOR_DAMPING * damping_scale,
            link_damping: LINK_DAMPING * damping_scale,
        })
    }

    /// planar2 as a flexible-joint plant with its benchmark drives on both joints.
    pub fn planar2() -> FjmModel {
        planar2_scaled(1.0, 1.0, 1.0)
    }

    /// planar2 with the link masses scaled by `mass`, the joint stiffnesses by `ks` and the
    /// dampings by `damping` (the model-mismatch tests' nominal vs. true plant).
    pub fn planar2_scaled(mass: f64, ks: f64, damping: f64) -> FjmModel {
        let d = planar2_drive(ks, damping);
        FjmModel::new(super::planar2_rigid_scaled(mass), vec![d.clone(), d]).unwrap()
    }
}

#[cfg(feature = "plant")]
pub use plants::{planar2, planar2_drive, planar2_scaled};
