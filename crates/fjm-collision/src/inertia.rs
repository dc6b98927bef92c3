//! Mass properties from collision geometry (opt-in, for links without `<inertial>`).

use fjm_dynamics::LinkInertia;
use fjm_urdf::{CollisionGeometry, LinkCollision};
use nalgebra::{Matrix3, Vector3};
use parry3d_f64::shape::SharedShape;

use crate::shape::origin_pose;

/// Mass, centre of mass and inertia about the centre of mass of one primitive at `density`
/// (kg/m³), in its own shape frame (URDF axes: a cylinder about z). `None` for a mesh.
pub fn shape_mass_properties(geometry: &CollisionGeometry, density: f64) -> Option<LinkInertia> {
    let c = LinkCollision { link: String::new(), name: None, xyz: [0.0; 3], rpy: [0.0; 3], geometry: geometry.clone() };
    combine(&[c], density)
}

/// Mass properties of a link from its collision shapes (box, cylinder, sphere; meshes are
/// skipped) at uniform `density` (kg/m³), in the link frame: the shapes' masses add, the
/// inertia about the common centre of mass by the parallel-axis theorem (overlaps counted
/// twice). `None` when the link has no primitive shape or `density` is not positive.
///
/// Pass it to [`fjm_urdf::parse_urdf_filling_inertia`] as
/// `&|_, c| inertia_from_geometry(c, 1000.0)`.
pub fn inertia_from_geometry(collisions: &[LinkCollision], density: f64) -> Option<LinkInertia> {
    combine(collisions, density)
}

fn combine(collisions: &[LinkCollision], density: f64) -> Option<LinkInertia> {
    if !(density.is_finite() && density > 0.0) {
        return None;
    }
    let mut parts: Vec<(f64, Vector3<f64>, Matrix3<f64>)> = Vec::new();
    for c in collisions {
        let shape = match &c.geometry {
            CollisionGeometry::Box { size } => SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
            CollisionGeometry::Cylinder { radius, length } => SharedShape::cylinder(length / 2.0, *radius),
            CollisionGeometry::Sphere { radius } => SharedShape::ball(*radius),
            _ => continue,
        };
        let mp = shape.mass_properties(density);
        let at = origin_pose(&c.xyz, &c.rpy, &c.geometry);
        let com = at.transform_point(mp.local_com);
        let i = mp.reconstruct_inertia_matrix();
        let r = parry3d_f64::math::Matrix::from_quat(at.rotation);
        let r = Matrix3::from_column_slice(&r.to_cols_array());
        let i = Matrix3::from_column_slice(&i.to_cols_array());
        parts.push((mp.mass(), Vector3::new(com.x, com.y, com.z), r * i * r.transpose()));
    }
    let m: f64 = parts.iter().map(|p| p.0).sum();
    if parts.is_empty() || m <= 0.0 {
        return None;
    }
    let com = parts.iter().map(|p| p.1 * p.0).sum::<Vector3<f64>>() / m;
    let mut inertia = Matrix3::zeros();
    for (mi, ci, ii) in &parts {
        let d = ci - com;
        // I = I_i + m_i (‖d‖² 1 − d dᵀ)
        inertia += ii + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *mi;
    }
    Some(LinkInertia { mass: m, com, inertia })
}
