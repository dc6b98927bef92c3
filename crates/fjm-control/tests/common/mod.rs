//! Shared test fixtures: the planar2 benchmark (robots/planar2/README.md) built in code.
#![allow(dead_code)]

use fjm_control::{LinkTrajectory, Signal};
use fjm_dynamics::{JointSpec, JointType, LinkInertia, ModelBuilder};
use fjm_plant::Drive;
use nalgebra::{Matrix3, Vector3};

pub fn planar2(mass_scale: f64) -> fjm_dynamics::Model<f64> {
    let mut b = ModelBuilder::new();
    b.add_link("base", None).unwrap();
    let rod = |m: f64, l: f64| LinkInertia {
        mass: m,
        com: Vector3::new(0.0, l / 2.0, 0.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(m * l * l / 12.0, 1e-6 * m, m * l * l / 12.0)),
    };
    b.add_link("l1", Some(rod(2.0 * mass_scale, 0.5))).unwrap();
    b.add_link("l2", Some(rod(1.5 * mass_scale, 0.4))).unwrap();
    let joint = |name: &str, p: &str, c: &str, y: f64| JointSpec {
        name: name.into(),
        kind: JointType::Revolute,
        parent: p.into(),
        child: c.into(),
        origin_rotation: Matrix3::identity(),
        origin_position: Vector3::new(0.0, y, 0.0),
        axis: Vector3::x(),
        limits: None,
    };
    b.add_joint(joint("shoulder", "base", "l1", 0.0)).unwrap();
    b.add_joint(joint("elbow", "l1", "l2", 0.5)).unwrap();
    b.build().unwrap()
}

/// One link on a revolute joint about x at the base, with the given mass properties.
pub fn one_link(inertia: LinkInertia) -> fjm_dynamics::Model<f64> {
    let mut b = ModelBuilder::new();
    b.add_link("base", None).unwrap();
    b.add_link("arm", Some(inertia)).unwrap();
    b.add_joint(JointSpec {
        name: "arm_joint".into(),
        kind: JointType::Revolute,
        parent: "base".into(),
        child: "arm".into(),
        origin_rotation: Matrix3::identity(),
        origin_position: Vector3::zeros(),
        axis: Vector3::x(),
        limits: None,
    })
    .unwrap();
    b.build().unwrap()
}

pub fn drives(ks_scale: f64, damping_scale: f64) -> Vec<Drive> {
    (0..2).map(|_| Drive::motor_torque(2e-5, 100.0, 2000.0 * ks_scale, 2e-5 * damping_scale, 0.05 * damping_scale)).collect()
}

pub fn trajectory() -> LinkTrajectory {
    LinkTrajectory::Signals {
        joints: vec![
            Signal::Sine { amplitude: 0.5, omega: 1.0, phase: 0.0, offset: 0.0 },
            Signal::Sine { amplitude: 0.4, omega: 1.3, phase: 0.5, offset: 0.0 },
        ],
    }
}
