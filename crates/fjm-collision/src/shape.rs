//! URDF `<collision>` geometry to parry shapes, and the poses between the frames involved.

use std::path::{Path, PathBuf};

use fjm_dynamics::spatial::rpy;
use fjm_dynamics::Transform;
use fjm_urdf::{CollisionGeometry, LinkCollision};
use nalgebra::{Matrix3, Vector3};
use parry3d_f64::math::{Matrix, Pose, Rotation, Vector};
use parry3d_f64::shape::SharedShape;

use crate::mesh;

/// One collision shape attached to a body.
#[derive(Clone)]
pub(crate) struct LinkShape {
    pub(crate) link: String,
    /// The dynamics body it moves with (`None`: the fixed base).
    pub(crate) body: Option<usize>,
    /// Shape pose in its body frame.
    pub(crate) local: Pose,
    pub(crate) shape: SharedShape,
    /// Bounding sphere in the shape frame: centre, radius.
    pub(crate) bound: (Vector, f64),
}

/// The bounding sphere of a shape in its own frame: centre, radius.
pub(crate) fn bound_of(shape: &SharedShape) -> (Vector, f64) {
    let b = shape.compute_local_bounding_sphere();
    (b.center, b.radius)
}

/// nalgebra rotation matrix and translation to a parry pose.
pub(crate) fn pose(r: &Matrix3<f64>, p: &Vector3<f64>) -> Pose {
    let m = Matrix::from_cols_slice(r.as_slice());
    Pose::from_parts(Vector::new(p[0], p[1], p[2]), Rotation::from_mat3(&m).normalize())
}

/// Pose of frame B in A from the Plücker transform `ᴮX_A` (`E` = Rᵀ, `r` = B's origin in A).
pub(crate) fn pose_of(x: &Transform<f64>) -> Pose {
    pose(&x.e.transpose(), &x.r)
}

/// The shape frame in the link frame from `<origin>`; a URDF cylinder's axis is z, parry's y.
pub(crate) fn origin_pose(xyz: &[f64; 3], rpy_: &[f64; 3], geometry: &CollisionGeometry) -> Pose {
    let p = pose(&rpy(rpy_[0], rpy_[1], rpy_[2]), &Vector3::from(*xyz));
    match geometry {
        CollisionGeometry::Cylinder { .. } => p * Pose::from_rotation(Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2)),
        _ => p,
    }
}

/// The parry shape of one `<collision>`, or `None` with a warning.
pub(crate) fn make_shape(
    c: &LinkCollision,
    base_dir: Option<&Path>,
    mesh_paths: &[PathBuf],
    warnings: &mut Vec<String>,
) -> Option<SharedShape> {
    match &c.geometry {
        CollisionGeometry::Box { size } => Some(SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)),
        CollisionGeometry::Cylinder { radius, length } => Some(SharedShape::cylinder(length / 2.0, *radius)),
        CollisionGeometry::Sphere { radius } => Some(SharedShape::ball(*radius)),
        CollisionGeometry::Mesh { filename, scale } => match mesh::load_convex(filename, scale, base_dir, mesh_paths) {
            Ok(s) => Some(s),
            Err(why) => {
                warnings.push(format!("link `{}`: collision mesh `{filename}` {why}; the link has no collision shape from it", c.link));
                None
            }
        },
        _ => {
            warnings.push(format!("link `{}`: unsupported collision geometry; the link has no collision shape from it", c.link));
            None
        }
    }
}
