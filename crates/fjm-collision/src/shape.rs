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
    /// Bounding capsule in the shape frame.
    pub(crate) capsule: Capsule,
}

/// A capsule (the points within `radius` of the segment `a`–`b`) that contains a shape: a
/// second, tighter bound than the sphere for long shapes (cylinders, boxes).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Capsule {
    pub(crate) a: Vector,
    pub(crate) b: Vector,
    pub(crate) radius: f64,
}

impl Capsule {
    /// The capsule moved by `pose`.
    pub(crate) fn at(&self, pose: &Pose) -> Capsule {
        Capsule { a: pose.transform_point(self.a), b: pose.transform_point(self.b), radius: self.radius }
    }

    /// A lower bound on the distance of any two shapes the capsules contain (negative when
    /// the capsules overlap), less 1e-9 m so that rounding cannot make it exceed the true
    /// distance.
    pub(crate) fn lower_bound(&self, other: &Capsule) -> f64 {
        segment_distance_lower(self.a, self.b, other.a, other.b) - self.radius - other.radius - 1e-9
    }
}

/// A bounding capsule of a shape in its own frame: a cylinder's axis segment and radius
/// (parry's cylinders lie along y); a box's longest axis with the radius of its cross-section's
/// half diagonal; the bounding sphere (a segment of length 0) for balls and hulls.
pub(crate) fn capsule_of(shape: &SharedShape) -> Capsule {
    if let Some(c) = shape.as_cylinder() {
        let h = Vector::new(0.0, c.half_height, 0.0);
        return Capsule { a: -h, b: h, radius: c.radius };
    }
    if let Some(c) = shape.as_cuboid() {
        let e = c.half_extents;
        let (axis, long, r) = if e.x >= e.y && e.x >= e.z {
            (Vector::X, e.x, e.y.hypot(e.z))
        } else if e.y >= e.z {
            (Vector::Y, e.y, e.x.hypot(e.z))
        } else {
            (Vector::Z, e.z, e.x.hypot(e.y))
        };
        return Capsule { a: -axis * long, b: axis * long, radius: r };
    }
    let (c, r) = bound_of(shape);
    Capsule { a: c, b: c, radius: r }
}

/// A lower bound on the distance of the segments `p1`–`q1` and `p2`–`q2`, equal to it up to
/// rounding. The squared distance `f(s, t) = |p1 + s·d1 − p2 − t·d2|²` is a convex quadratic on
/// the square `[0, 1]²`; a candidate `(s, t)` (the interior stationary point, else the best
/// clamped point on an edge of the square) gives `f(s, t) ≥ min f`, and convexity gives
/// `min f ≥ f(s, t) − max_y ∇f·(x − y)` over the square's corners `y` (the gap is 0 at the
/// minimiser): the bound holds even where the candidate is poor (nearly parallel segments).
pub(crate) fn segment_distance_lower(p1: Vector, q1: Vector, p2: Vector, q2: Vector) -> f64 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    let c = d1.dot(r);
    let clamp_s = |x: f64| if a > 0.0 { x.clamp(0.0, 1.0) } else { 0.0 };
    let clamp_t = |x: f64| if e > 0.0 { x.clamp(0.0, 1.0) } else { 0.0 };
    let b = d1.dot(d2);
    let denom = a * e - b * b;
    let (s, t) = if denom > 1e-6 * a * e {
        let s = ((b * f - c * e) / denom).clamp(0.0, 1.0);
        let t = (b * s + f) / e;
        if t < 0.0 {
            (clamp_s(-c / a), 0.0)
        } else if t > 1.0 {
            (clamp_s((b - c) / a), 1.0)
        } else {
            (s, t)
        }
    } else {
        // (Nearly) parallel or degenerate: the best of the four endpoints against the other
        // segment (a minimum lies on the square's edge, up to the small tilt).
        let sq = |(s, t): (f64, f64)| (r + d1 * s - d2 * t).length_squared();
        let cands = [(0.0, clamp_t(f / e)), (1.0, clamp_t((b + f) / e)), (clamp_s(-c / a), 0.0), (clamp_s((b - c) / a), 1.0)];
        cands.into_iter().fold(cands[0], |best, x| if sq(x) < sq(best) { x } else { best })
    };
    let w = r + d1 * s - d2 * t;
    let (gs, gt) = (2.0 * d1.dot(w), -2.0 * d2.dot(w));
    let gap = gs * s + gt * t - gs.min(0.0) - gt.min(0.0);
    (w.dot(w) - gap.max(0.0)).max(0.0).sqrt()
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
