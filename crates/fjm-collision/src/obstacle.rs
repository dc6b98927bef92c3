//! World obstacles: their description and their parry shape.

use fjm_dynamics::spatial::rpy;
use nalgebra::Vector3;
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::shape::SharedShape;

use crate::shape::{bound_of, capsule_of, pose, Capsule};
use crate::CollisionError;

/// A world obstacle's shape (centred at its pose; a cylinder's axis is z, as in URDF).
#[derive(Clone, Debug, PartialEq)]
pub enum ObstacleShape {
    /// Full edge lengths (m).
    Box {
        /// Along x, y, z.
        size: [f64; 3],
    },
    /// A ball.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder about z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// The half-space `n·(p − p0) ≤ 0` below a plane through the pose's position with
    /// outward unit normal `normal` (in world coordinates; the rotation is ignored).
    Plane {
        /// Outward normal (normalised on construction).
        normal: [f64; 3],
    },
}

/// An obstacle fixed in the world frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Name in reports (`obstacle[k]` when the scenario gives none).
    pub name: String,
    /// Shape.
    pub shape: ObstacleShape,
    /// Position (m).
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    pub rpy: [f64; 3],
}

/// An obstacle as the check uses it: world pose, parry shape, world bounding sphere
/// (centre, radius; radius +∞ for a plane).
#[derive(Clone)]
pub(crate) struct PlacedObstacle {
    pub(crate) pose: Pose,
    pub(crate) shape: SharedShape,
    pub(crate) bound: (Vector, f64),
    /// World bounding capsule (unused for a plane).
    pub(crate) capsule: Capsule,
    pub(crate) is_plane: bool,
}

impl Obstacle {
    /// Validates the obstacle and places its shape in the world.
    ///
    /// # Errors
    /// [`CollisionError::BadObstacle`] for a size that is not positive and finite, a
    /// non-finite pose or a zero plane normal.
    pub(crate) fn place(&self) -> Result<PlacedObstacle, CollisionError> {
        let bad = |reason: String| CollisionError::BadObstacle { name: self.name.clone(), reason };
        let positive = |what: &str, v: &[f64]| {
            if v.iter().all(|x| x.is_finite() && *x > 0.0) {
                Ok(())
            } else {
                Err(bad(format!("{what} must be positive and finite, got {v:?}")))
            }
        };
        if self.xyz.iter().chain(&self.rpy).any(|x| !x.is_finite()) {
            return Err(bad(format!("pose must be finite, got xyz {:?}, rpy {:?}", self.xyz, self.rpy)));
        }
        let mut at = pose(&rpy(self.rpy[0], self.rpy[1], self.rpy[2]), &Vector3::from(self.xyz));
        let shape = match &self.shape {
            ObstacleShape::Box { size } => {
                positive("size", size)?;
                SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)
            }
            ObstacleShape::Sphere { radius } => {
                positive("radius", &[*radius])?;
                SharedShape::ball(*radius)
            }
            ObstacleShape::Cylinder { radius, length } => {
                positive("radius", &[*radius])?;
                positive("length", &[*length])?;
                at *= Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2));
                SharedShape::cylinder(length / 2.0, *radius)
            }
            ObstacleShape::Plane { normal } => {
                let n = Vector::new(normal[0], normal[1], normal[2]);
                if !(n.length() > 1e-12 && n.is_finite()) {
                    return Err(bad(format!("plane normal must be non-zero and finite, got {normal:?}")));
                }
                at = Pose::from_translation(Vector::new(self.xyz[0], self.xyz[1], self.xyz[2]));
                SharedShape::halfspace(n.normalize())
            }
        };
        let is_plane = matches!(self.shape, ObstacleShape::Plane { .. });
        let bound = if is_plane {
            (Vector::ZERO, f64::INFINITY)
        } else {
            let (c, r) = bound_of(&shape);
            (at.transform_point(c), r)
        };
        let capsule =
            if is_plane { Capsule { a: Vector::ZERO, b: Vector::ZERO, radius: f64::INFINITY } } else { capsule_of(&shape).at(&at) };
        Ok(PlacedObstacle { pose: at, shape, bound, capsule, is_plane })
    }
}
