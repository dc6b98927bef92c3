//! Seeded random models and states for tests and benchmarks (after spatial_v2's `autoTree`
//! and RigidBodyDynamics.jl's `rand_chain_mechanism`). Deterministic for a given seed on
//! every platform; no external RNG.

use nalgebra::{Matrix3, Vector3};

use crate::model::{JointSpec, JointType, LinkInertia, Model, ModelBuilder};
use crate::spatial::{axis_angle, rpy};

/// SplitMix64: a small, good-quality deterministic generator.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// Uniform integer in [0, n).
    pub fn below(&mut self, n: usize) -> usize {
        (self.uniform() * n as f64) as usize % n.max(1)
    }
    /// A vector with entries uniform in [lo, hi).
    pub fn vector(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.range(lo, hi)).collect()
    }
}

/// Shape of a random model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Topology {
    /// Serial chain: parent(i) = i − 1.
    Chain,
    /// Random tree: parent(i) uniform among the earlier bodies.
    Tree,
    /// Random forest: parent(i) uniform among the fixed base and the earlier bodies, so that
    /// several bodies hang from the base (several roots, as a two-arm robot on a fixed torso).
    Forest,
}

/// A random valid inertia about the centre of mass (positive definite, triangle inequality).
pub fn random_link_inertia(rng: &mut SplitMix64) -> LinkInertia {
    let mass = rng.range(0.5, 3.0);
    // Second moments of a solid ellipsoid-like body: I = diag(b+c, a+c, a+b) rotated.
    let (a, b, c) = (rng.range(0.005, 0.05), rng.range(0.005, 0.05), rng.range(0.005, 0.05));
    let d = Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b));
    let r = rpy(rng.range(-3.0, 3.0), rng.range(-1.5, 1.5), rng.range(-3.0, 3.0));
    LinkInertia {
        mass,
        com: Vector3::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2), rng.range(-0.2, 0.2)),
        inertia: r * d * r.transpose() * mass,
    }
}

/// A seeded random model with `n` moving bodies: revolute joints about coordinate and
/// general axes, some prismatic joints (when `with_prismatic`), and one fixed joint with a
/// massive child every fourth body (exercises the merge).
pub fn random_model(n: usize, seed: u64, topology: Topology, with_prismatic: bool) -> Model<f64> {
    random_builder(n, &mut SplitMix64::new(seed), topology, with_prismatic).build().expect("random models are valid")
}

/// [`random_model`] where every third movable joint (`joint2`, `joint5`, …) mimics an
/// earlier one (`joint{i}` follows `joint{i-1}` or `joint{i-2}`, so chains of mimics occur)
/// with a multiplier in ±[0.5, 2] and an offset in [−0.5, 0.5]: nv < nb.
pub fn random_mimic_model(n: usize, seed: u64, topology: Topology, with_prismatic: bool) -> Model<f64> {
    let mut rng = SplitMix64::new(seed);
    let mut b = random_builder(n, &mut rng, topology, with_prismatic);
    for i in (2..n).step_by(3) {
        let leader = i - 1 - rng.below(2);
        let m = rng.range(0.5, 2.0) * if rng.below(2) == 0 { -1.0 } else { 1.0 };
        b.add_mimic(&format!("joint{i}"), &format!("joint{leader}"), m, rng.range(-0.5, 0.5)).expect("fresh follower");
    }
    b.build().expect("random models are valid")
}

fn random_builder(n: usize, rng: &mut SplitMix64, topology: Topology, with_prismatic: bool) -> ModelBuilder {
    let mut b = ModelBuilder::new();
    b.add_link("base", None).expect("fresh name");
    let mut link_names = vec!["base".to_string()];
    let mut movable: Vec<String> = Vec::new();
    for i in 0..n {
        let parent = match topology {
            Topology::Chain => link_names.last().unwrap().clone(),
            Topology::Tree => {
                if movable.is_empty() {
                    "base".to_string()
                } else {
                    movable[rng.below(movable.len())].clone()
                }
            }
            Topology::Forest => match rng.below(movable.len() + 1) {
                0 => "base".to_string(),
                k => movable[k - 1].clone(),
            },
        };
        let name = format!("link{i}");
        b.add_link(&name, Some(random_link_inertia(rng))).expect("fresh name");
        let axis = match rng.below(4) {
            0 => Vector3::x(),
            1 => Vector3::y(),
            2 => Vector3::z(),
            _ => Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0) + 1.5),
        };
        let kind = if with_prismatic && rng.below(5) == 0 { JointType::Prismatic } else { JointType::Revolute };
        b.add_joint(JointSpec {
            name: format!("joint{i}"),
            kind,
            parent: parent.clone(),
            child: name.clone(),
            origin_rotation: rpy(rng.range(-3.0, 3.0), rng.range(-1.5, 1.5), rng.range(-3.0, 3.0)),
            origin_position: Vector3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), rng.range(0.05, 0.4)),
            axis,
            limits: None,
        })
        .expect("fresh name");
        let mut tip = name.clone();
        if i % 4 == 3 {
            let fixed = format!("link{i}_fixed");
            b.add_link(&fixed, Some(random_link_inertia(rng))).expect("fresh name");
            b.add_joint(JointSpec {
                name: format!("joint{i}_fixed"),
                kind: JointType::Fixed,
                parent: name.clone(),
                child: fixed.clone(),
                origin_rotation: axis_angle(&Vector3::new(0.0, 0.6, 0.8), rng.range(-3.0, 3.0)),
                origin_position: Vector3::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2), rng.range(0.0, 0.3)),
                axis: Vector3::z(),
                limits: None,
            })
            .expect("fresh name");
            tip = fixed;
        }
        movable.push(name.clone());
        link_names.push(tip);
    }
    b
}

/// A random state `(q, q̇, q̈/τ)` with entries in [−π, π), [−2, 2) and [−5, 5).
pub fn random_state(n: usize, rng: &mut SplitMix64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (rng.vector(n, -core::f64::consts::PI, core::f64::consts::PI), rng.vector(n, -2.0, 2.0), rng.vector(n, -5.0, 5.0))
}
