//! The optional `[collision]` section: self-collision and obstacle checks along a run
//! (`fjm-collision`), every k-th control sample, summarised in `summary.json`.
//!
//! Without the section nothing is built and the loop does no collision work at all.

use std::path::PathBuf;

use fjm_collision::{
    CheckError, CollisionError, CollisionModel, CollisionModelBuilder, CollisionOptions, CollisionWorkspace, Obstacle, ObstacleShape, Pair,
};
use fjm_dynamics::Model;
use serde::{Deserialize, Serialize};

fn one() -> usize {
    1
}
fn yes() -> bool {
    true
}

/// `[collision]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollisionSpec {
    /// Check every k-th control sample (k ≥ 1; sample 0 is always checked).
    #[serde(default = "one")]
    pub check_every: usize,
    /// Check pairs of the robot's own links (all but parent–child and disabled pairs).
    #[serde(default = "yes")]
    pub self_collision: bool,
    /// World obstacles.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// Link pairs never checked (like SRDF `disable_collisions`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub disabled_pairs: Vec<[String; 2]>,
    /// An SRDF whose `<disable_collisions>` pairs are never checked, relative to the scenario
    /// file (links it names that the robot lacks are warnings).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub srdf: Option<PathBuf>,
    /// End the run at the first check that finds a contact.
    #[serde(default)]
    pub stop_at_first_contact: bool,
    /// Directories searched for collision meshes, relative to the scenario file.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub mesh_paths: Vec<PathBuf>,
}

/// One obstacle in the world frame (`kind` = `box`, `sphere`, `cylinder` or `plane`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// A box of full edge lengths `size`, centred at `xyz`, turned by `rpy`.
    Box {
        /// Name in reports (default `obstacle[k]`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Edge lengths \[m\].
        size: [f64; 3],
        /// Centre \[m\].
        #[serde(default)]
        xyz: [f64; 3],
        /// Roll, pitch, yaw \[rad\].
        #[serde(default)]
        rpy: [f64; 3],
    },
    /// A ball.
    Sphere {
        /// Name in reports.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Radius \[m\].
        radius: f64,
        /// Centre \[m\].
        #[serde(default)]
        xyz: [f64; 3],
    },
    /// A cylinder about its z axis.
    Cylinder {
        /// Name in reports.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Radius \[m\].
        radius: f64,
        /// Full length \[m\].
        length: f64,
        /// Centre \[m\].
        #[serde(default)]
        xyz: [f64; 3],
        /// Roll, pitch, yaw \[rad\].
        #[serde(default)]
        rpy: [f64; 3],
    },
    /// The solid half-space below the plane through `point` with outward `normal`.
    Plane {
        /// Name in reports.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Outward normal (any length > 0).
        normal: [f64; 3],
        /// A point of the plane \[m\].
        #[serde(default)]
        point: [f64; 3],
    },
}

impl ObstacleSpec {
    /// The collision crate's obstacle, named `obstacle[k]` when unnamed.
    pub fn to_obstacle(&self, k: usize) -> Obstacle {
        let named = |n: &Option<String>| n.clone().unwrap_or_else(|| format!("obstacle[{k}]"));
        match self {
            ObstacleSpec::Box { name, size, xyz, rpy } => {
                Obstacle { name: named(name), shape: ObstacleShape::Box { size: *size }, xyz: *xyz, rpy: *rpy }
            }
            ObstacleSpec::Sphere { name, radius, xyz } => {
                Obstacle { name: named(name), shape: ObstacleShape::Sphere { radius: *radius }, xyz: *xyz, rpy: [0.0; 3] }
            }
            ObstacleSpec::Cylinder { name, radius, length, xyz, rpy } => {
                Obstacle { name: named(name), shape: ObstacleShape::Cylinder { radius: *radius, length: *length }, xyz: *xyz, rpy: *rpy }
            }
            ObstacleSpec::Plane { name, normal, point } => {
                Obstacle { name: named(name), shape: ObstacleShape::Plane { normal: *normal }, xyz: *point, rpy: [0.0; 3] }
            }
        }
    }
}

/// The first check that found a contact.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FirstContact {
    /// Sample time \[s\].
    pub t: f64,
    /// The deepest pair in contact then (link, link or obstacle).
    pub links: [String; 2],
    /// Its penetration depth \[m\].
    pub penetration_depth: f64,
}

/// The `collision` entry of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CollisionSummary {
    /// The first contact, or `null`.
    pub first_contact: Option<FirstContact>,
    /// Smallest signed clearance over the checks \[m\] (negative: penetration); `null` when
    /// there was no pair to check.
    pub min_clearance: Option<f64>,
    /// Its pair.
    pub min_clearance_pair: Option<[String; 2]>,
    /// When it occurred \[s\].
    pub min_clearance_t: Option<f64>,
    /// Checks done.
    pub checks: usize,
    /// Checks that found a contact.
    pub checks_in_contact: usize,
    /// Pairs per check.
    pub pairs: usize,
    /// Whether the run ended at the first contact (`stop_at_first_contact`).
    pub stopped_at_first_contact: bool,
    /// Meshes that could not be loaded (the link has no shape from them).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// Why a `[collision]` section cannot be turned into checks. The message (`Display`) says
/// what is wrong; [`CollisionSpecError::key`] names the key at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CollisionSpecError {
    /// `check_every = 0`.
    #[error("must be ≥ 1, got 0")]
    CheckEveryZero,
    /// The robot's collision shapes cannot be built.
    #[error("{0}")]
    Model(#[source] CollisionError),
    /// `disabled_pairs[index]` names a link the robot does not have.
    #[error("{source}")]
    DisabledPair {
        /// Position in `disabled_pairs`.
        index: usize,
        /// The collision crate's error.
        #[source]
        source: CollisionError,
    },
    /// The SRDF cannot be read or is not valid.
    #[error("{0}")]
    Srdf(#[source] CollisionError),
    /// `obstacles[index]` is not a valid obstacle.
    #[error("{source}")]
    Obstacle {
        /// Position in `obstacles`.
        index: usize,
        /// The collision crate's error.
        #[source]
        source: CollisionError,
    },
}

impl CollisionSpecError {
    /// The scenario key at fault (`collision.check_every`, `collision.disabled_pairs[1]`,
    /// `collision.srdf`, `collision.obstacles[0]`, or `collision`).
    pub fn key(&self) -> String {
        match self {
            Self::CheckEveryZero => "collision.check_every".into(),
            Self::Model(_) => "collision".into(),
            Self::DisabledPair { index, .. } => format!("collision.disabled_pairs[{index}]"),
            Self::Srdf(_) => "collision.srdf".into(),
            Self::Obstacle { index, .. } => format!("collision.obstacles[{index}]"),
        }
    }
}

/// The smallest clearance seen so far.
#[derive(Clone, Copy, Debug)]
struct MinClearance {
    clearance: f64,
    pair: Pair,
    t: f64,
}

/// The first check that found a contact, with its deepest pair.
#[derive(Clone, Copy, Debug)]
struct FirstHit {
    t: f64,
    pair: Pair,
    depth: f64,
}

/// The checks of one run: the collision model, its buffers and the running statistics.
#[derive(Debug)]
pub struct CollisionMonitor {
    model: Model<f64>,
    cm: CollisionModel,
    ws: CollisionWorkspace,
    every: usize,
    stop: bool,
    checks: usize,
    in_contact: usize,
    min: Option<MinClearance>,
    first: Option<FirstHit>,
    stopped: bool,
}

impl CollisionMonitor {
    /// A monitor for `robot` with the section's options; mesh paths are taken as given.
    ///
    /// # Errors
    /// [`CollisionSpecError`], whose [`key`](CollisionSpecError::key) names the key at fault
    /// (`collision.disabled_pairs[1]`, `collision.obstacles[0]`).
    pub fn new(
        robot: &fjm_urdf::Robot,
        spec: &CollisionSpec,
        mesh_paths: Vec<PathBuf>,
        srdf: Option<&std::path::Path>,
    ) -> Result<Self, CollisionSpecError> {
        if spec.check_every == 0 {
            return Err(CollisionSpecError::CheckEveryZero);
        }
        let mut builder = CollisionModelBuilder::new(robot, &CollisionOptions { mesh_paths }).map_err(CollisionSpecError::Model)?;
        builder.self_collision(spec.self_collision);
        for (index, [a, b]) in spec.disabled_pairs.iter().enumerate() {
            builder.disable_pair(a, b).map_err(|source| CollisionSpecError::DisabledPair { index, source })?;
        }
        if let Some(p) = srdf {
            builder.disable_srdf_file(p).map_err(CollisionSpecError::Srdf)?;
        }
        for (index, o) in spec.obstacles.iter().enumerate() {
            builder.add_obstacle(o.to_obstacle(index)).map_err(|source| CollisionSpecError::Obstacle { index, source })?;
        }
        let cm = builder.build();
        let ws = CollisionWorkspace::new(&robot.model, &cm);
        Ok(Self {
            model: robot.model.clone(),
            cm,
            ws,
            every: spec.check_every,
            stop: spec.stop_at_first_contact,
            checks: 0,
            in_contact: 0,
            min: None,
            first: None,
            stopped: false,
        })
    }

    /// Checks control sample `k` at time `t` with link positions `q` when `k` is a multiple of
    /// `check_every`. Returns `true` when the run should stop (first contact with
    /// `stop_at_first_contact`). Does not allocate.
    ///
    /// # Errors
    /// [`CheckError`] when `q` cannot be checked (a diverged state: non-finite, or a shape
    /// beyond [`fjm_collision::MAX_REACH`]); the statistics so far are kept unchanged, and
    /// the run makes it its divergence.
    pub fn sample(&mut self, k: usize, t: f64, q: &[f64]) -> Result<bool, CheckError> {
        if !k.is_multiple_of(self.every) {
            return Ok(false);
        }
        let c = self.cm.check(&self.model, &mut self.ws, q)?;
        self.checks += 1;
        if let Some(p) = c.closest {
            if self.min.is_none_or(|m| c.min_clearance < m.clearance) {
                self.min = Some(MinClearance { clearance: c.min_clearance, pair: p, t });
            }
        }
        if let Some(d) = c.deepest {
            self.in_contact += 1;
            if self.first.is_none() {
                self.first = Some(FirstHit { t, pair: d.pair, depth: d.depth });
                if self.stop {
                    self.stopped = true;
                    return Ok(true);
                }
            }
        }
        Ok(false)
    }

    /// The statistics so far.
    pub fn summary(&self) -> CollisionSummary {
        let names = |p: Pair| {
            let (a, b) = self.cm.pair_names(p);
            [a, b]
        };
        CollisionSummary {
            first_contact: self.first.map(|f| FirstContact { t: f.t, links: names(f.pair), penetration_depth: f.depth }),
            min_clearance: self.min.map(|m| m.clearance),
            min_clearance_pair: self.min.map(|m| names(m.pair)),
            min_clearance_t: self.min.map(|m| m.t),
            checks: self.checks,
            checks_in_contact: self.in_contact,
            pairs: self.cm.n_pairs(),
            stopped_at_first_contact: self.stopped,
            warnings: self.cm.warnings().to_vec(),
        }
    }
}
