//! Spatial (6-D) vector algebra after Featherstone, *Rigid Body Dynamics Algorithms* (RBDA), ch. 2.
//!
//! **Order of the 6-vectors: angular part first, then linear** — a motion vector is
//! `[ω; v]`, a force vector is `[n; f]` (RBDA's Plücker coordinates). Every quantity is
//! expressed in the coordinates of one body frame; [`Transform`] changes coordinates.
//!
//! | type | RBDA symbol | meaning |
//! |---|---|---|
//! | [`Motion`] | `v`, `a`, `S` | spatial velocity / acceleration / motion subspace `[ω; v]` |
//! | [`Force`] | `f` | spatial force `[n; f]` (moment about the frame origin, force) |
//! | [`Transform`] | `ᴮX_A` | Plücker transform from A to B coordinates: `E` (3×3 rotation, A→B), `r` (origin of B in A coordinates) |
//! | [`RigidInertia`] | `I` | rigid-body inertia: mass `m`, first moment `h = m c`, rotational inertia `Ī` about the frame origin |
//! | [`ArticulatedInertia`] | `Iᴬ` | symmetric 6×6 articulated-body inertia in blocks `[A B; Bᵀ C]` |
//!
//! All operations work on 3-vectors and 3×3 blocks; nothing allocates. This file holds the
//! vectors, transforms and rotations; `inertia.rs` the inertias (rigid, articulated, and the
//! Coriolis factor `B(I, v)` of [`coriolis_matrix`](crate::coriolis_matrix)).

mod inertia;

use std::any::TypeId;

use nalgebra::{Matrix3, Matrix6, RealField, Vector3, Vector6};

use crate::fused::{cross, dot, fused, mat_mul, mat_tr_vec_fused, mat_vec_fused, mul_add};

pub(crate) use inertia::BiasInertia;
pub use inertia::{ArticulatedInertia, RigidInertia};

/// `E v`. For f64 nalgebra's product (inlined, vectorised), or fused multiply–adds where the
/// target has them ([`crate::fused`]); for other scalars (the dual numbers of the exact
/// linearization and of the tests) written out in the same order, `Σ_j E_ij v_j`:
/// nalgebra's generic product is a call per product there.
#[inline(always)]
pub(crate) fn mat_vec<T: RealField + Copy>(e: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    if fused::<T>() {
        return mat_vec_fused(e, v);
    }
    if TypeId::of::<T>() == TypeId::of::<f64>() {
        return e * v;
    }
    let row = |i: usize| e[(i, 0)] * v.x + e[(i, 1)] * v.y + e[(i, 2)] * v.z;
    Vector3::new(row(0), row(1), row(2))
}

/// `Eᵀ v`, as [`mat_vec`] (f64: nalgebra's `tr_mul`; else `Σ_i E_ij v_i` written out).
#[inline(always)]
pub(crate) fn mat_tr_vec<T: RealField + Copy>(e: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    if fused::<T>() {
        return mat_tr_vec_fused(e, v);
    }
    if TypeId::of::<T>() == TypeId::of::<f64>() {
        return e.tr_mul(v);
    }
    let col = |j: usize| e[(0, j)] * v.x + e[(1, j)] * v.y + e[(2, j)] * v.z;
    Vector3::new(col(0), col(1), col(2))
}

/// The cross-product matrix `[a]×` with `[a]× b = a × b`.
#[inline(always)]
pub fn skew<T: RealField + Copy>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// `Eᵀ S E` for a symmetric `S`: only the upper triangle is computed, then mirrored.
#[inline(always)]
pub(crate) fn sym_congruence<T: RealField + Copy>(e: &Matrix3<T>, s: &Matrix3<T>) -> Matrix3<T> {
    let se = mat_mul(s, e);
    let c = |i: usize, j: usize| {
        if fused::<T>() {
            mul_add(e[(2, i)], se[(2, j)], mul_add(e[(1, i)], se[(1, j)], e[(0, i)] * se[(0, j)]))
        } else {
            e[(0, i)] * se[(0, j)] + e[(1, i)] * se[(1, j)] + e[(2, i)] * se[(2, j)]
        }
    };
    let (m00, m01, m02, m11, m12, m22) = (c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2));
    Matrix3::new(m00, m01, m02, m01, m11, m12, m02, m12, m22)
}

/// `[r]× M`, computed as the cross product of `r` with each column of `M`.
#[inline(always)]
pub(crate) fn cross_columns<T: RealField + Copy>(r: &Vector3<T>, m: &Matrix3<T>) -> Matrix3<T> {
    let c0 = cross(r, &m.column(0).into_owned());
    let c1 = cross(r, &m.column(1).into_owned());
    let c2 = cross(r, &m.column(2).into_owned());
    Matrix3::from_columns(&[c0, c1, c2])
}

/// Spatial motion vector `[ω; v]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<T: RealField + Copy> {
    /// Angular part ω.
    pub w: Vector3<T>,
    /// Linear part v (velocity of the point at the frame origin).
    pub v: Vector3<T>,
}

/// Spatial force vector `[n; f]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<T: RealField + Copy> {
    /// Moment about the frame origin.
    pub n: Vector3<T>,
    /// Linear force.
    pub f: Vector3<T>,
}

impl<T: RealField + Copy> Motion<T> {
    /// Builds `[ω; v]`.
    #[inline(always)]
    pub fn new(w: Vector3<T>, v: Vector3<T>) -> Self {
        Self { w, v }
    }
    /// The zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Self { w: Vector3::zeros(), v: Vector3::zeros() }
    }
    /// Motion cross product `self ×ₘ m = [ω×mω; ω×mv + v×mω]` (RBDA eq. 2.31).
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion { w: cross(&self.w, &m.w), v: cross(&self.w, &m.v) + cross(&self.v, &m.w) }
    }
    /// Force cross product `self ×* f = [ω×n + v×f; ω×f]` (RBDA eq. 2.32).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force { n: cross(&self.w, &f.n) + cross(&self.v, &f.f), f: cross(&self.w, &f.f) }
    }
    /// Scalar product with a force, `mᵀ f` (power).
    #[inline(always)]
    pub fn dot(&self, f: &Force<T>) -> T {
        if fused::<T>() {
            return dot(&self.w, &f.n) + dot(&self.v, &f.f);
        }
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }
    /// `self · s`, scaled motion.
    #[inline(always)]
    pub fn scale(&self, s: T) -> Motion<T> {
        Motion { w: self.w * s, v: self.v * s }
    }
    /// As a 6-vector `[ω; v]`.
    pub fn to_vector(&self) -> Vector6<T> {
        Vector6::new(self.w.x, self.w.y, self.w.z, self.v.x, self.v.y, self.v.z)
    }
}

impl<T: RealField + Copy> core::ops::Add for Motion<T> {
    type Output = Motion<T>;
    #[inline(always)]
    fn add(self, o: Motion<T>) -> Motion<T> {
        Motion { w: self.w + o.w, v: self.v + o.v }
    }
}

impl<T: RealField + Copy> core::ops::Sub for Motion<T> {
    type Output = Motion<T>;
    #[inline(always)]
    fn sub(self, o: Motion<T>) -> Motion<T> {
        Motion { w: self.w - o.w, v: self.v - o.v }
    }
}

impl<T: RealField + Copy> Force<T> {
    /// Builds `[n; f]`.
    #[inline(always)]
    pub fn new(n: Vector3<T>, f: Vector3<T>) -> Self {
        Self { n, f }
    }
    /// The zero force.
    #[inline(always)]
    pub fn zero() -> Self {
        Self { n: Vector3::zeros(), f: Vector3::zeros() }
    }
    /// `self · s`, scaled force.
    #[inline(always)]
    pub fn scale(&self, s: T) -> Force<T> {
        Force { n: self.n * s, f: self.f * s }
    }
    /// As a 6-vector `[n; f]`.
    pub fn to_vector(&self) -> Vector6<T> {
        Vector6::new(self.n.x, self.n.y, self.n.z, self.f.x, self.f.y, self.f.z)
    }
}

impl<T: RealField + Copy> core::ops::Add for Force<T> {
    type Output = Force<T>;
    #[inline(always)]
    fn add(self, o: Force<T>) -> Force<T> {
        Force { n: self.n + o.n, f: self.f + o.f }
    }
}

impl<T: RealField + Copy> core::ops::Sub for Force<T> {
    type Output = Force<T>;
    #[inline(always)]
    fn sub(self, o: Force<T>) -> Force<T> {
        Force { n: self.n - o.n, f: self.f - o.f }
    }
}

impl<T: RealField + Copy> core::ops::AddAssign for Force<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Force<T>) {
        self.n += o.n;
        self.f += o.f;
    }
}

/// Plücker transform `ᴮX_A = rot(E) · xlt(r)` (RBDA eq. 2.24): motion vectors from A to B
/// coordinates. `E` rotates A coordinates into B coordinates; `r` is the origin of B expressed
/// in A coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform<T: RealField + Copy> {
    /// Rotation from A to B coordinates.
    pub e: Matrix3<T>,
    /// Position of B's origin in A coordinates.
    pub r: Vector3<T>,
}

impl<T: RealField + Copy> Transform<T> {
    /// The identity transform.
    pub fn identity() -> Self {
        Self { e: Matrix3::identity(), r: Vector3::zeros() }
    }

    /// From a frame pose: frame B sits at `p` in A with orientation `R` (columns: B's axes
    /// in A coordinates). Then `E = Rᵀ`, `r = p`.
    pub fn from_pose(rotation: &Matrix3<T>, position: &Vector3<T>) -> Self {
        Self { e: rotation.transpose(), r: *position }
    }

    /// `X m = [E ω; E (v − r × ω)]`.
    #[inline(always)]
    pub fn apply_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion { w: mat_vec(&self.e, &m.w), v: mat_vec(&self.e, &(m.v - cross(&self.r, &m.w))) }
    }

    /// `X⁻¹ m = [Eᵀ ω; Eᵀ v + r × Eᵀ ω]` (B to A coordinates).
    #[inline(always)]
    pub fn inv_apply_motion(&self, m: &Motion<T>) -> Motion<T> {
        let w = mat_tr_vec(&self.e, &m.w);
        Motion { w, v: mat_tr_vec(&self.e, &m.v) + cross(&self.r, &w) }
    }

    /// `X* f = [E (n − r × f); E f]` (force from A to B coordinates).
    #[inline(always)]
    pub fn apply_force(&self, f: &Force<T>) -> Force<T> {
        Force { n: mat_vec(&self.e, &(f.n - cross(&self.r, &f.f))), f: mat_vec(&self.e, &f.f) }
    }

    /// `Xᵀ f = [Eᵀ n + r × Eᵀ f; Eᵀ f]` (force from B to A coordinates).
    #[inline(always)]
    pub fn tr_apply_force(&self, f: &Force<T>) -> Force<T> {
        let ff = mat_tr_vec(&self.e, &f.f);
        Force { n: mat_tr_vec(&self.e, &f.n) + cross(&self.r, &ff), f: ff }
    }

    /// Composition `ᶜX_A = ᶜX_B · ᴮX_A` with `self = ᶜX_B`.
    #[inline(always)]
    pub fn compose(&self, b_x_a: &Transform<T>) -> Transform<T> {
        if fused::<T>() {
            return Transform { e: mat_mul(&self.e, &b_x_a.e), r: b_x_a.r + mat_tr_vec_fused(&b_x_a.e, &self.r) };
        }
        Transform { e: self.e * b_x_a.e, r: b_x_a.r + b_x_a.e.tr_mul(&self.r) }
    }

    /// The inverse `ᴬX_B`.
    pub fn inverse(&self) -> Transform<T> {
        Transform { e: self.e.transpose(), r: -(self.e * self.r) }
    }

    /// Orientation of B in A (`Eᵀ`).
    pub fn rotation(&self) -> Matrix3<T> {
        self.e.transpose()
    }

    /// As a 6×6 motion-transform matrix `[E 0; −E[r]× E]`.
    pub fn to_matrix(&self) -> Matrix6<T> {
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.e);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.e);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-(self.e * skew(&self.r))));
        x
    }
}

impl Transform<f64> {
    /// Casts to another scalar type (e.g. dual numbers).
    pub fn cast<U: RealField + Copy>(&self) -> Transform<U> {
        Transform { e: self.e.map(nalgebra::convert), r: self.r.map(nalgebra::convert) }
    }
}

/// Rotation matrix about a unit axis by `angle` (Rodrigues): `R = 1 + sin θ [a]× + (1 − cos θ) [a]×²`.
#[inline(always)]
pub fn axis_angle<T: RealField + Copy>(axis: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, c) = crate::trig::sin_cos(angle);
    let ax = skew(axis);
    Matrix3::identity() + ax * s + ax * ax * (T::one() - c)
}

/// Rotation from URDF roll–pitch–yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy<T: RealField + Copy>(roll: T, pitch: T, yaw: T) -> Matrix3<T> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tf() -> Transform<f64> {
        Transform::from_pose(&rpy(0.3, -0.7, 1.1), &Vector3::new(0.2, -0.5, 0.9))
    }

    #[test]
    fn transform_matches_matrix_forms() {
        let x = tf();
        let xm = x.to_matrix();
        let m = Motion::new(Vector3::new(1.0, 2.0, -0.5), Vector3::new(-0.3, 0.4, 0.8));
        assert!((xm * m.to_vector() - x.apply_motion(&m).to_vector()).norm() < 1e-14);
        let back = x.inv_apply_motion(&x.apply_motion(&m));
        assert!((back.to_vector() - m.to_vector()).norm() < 1e-14);
        let f = Force::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(1.0, 0.5, -2.0));
        assert!((xm.transpose() * f.to_vector() - x.tr_apply_force(&f).to_vector()).norm() < 1e-14);
        let xinv_t = xm.try_inverse().unwrap().transpose();
        assert!((xinv_t * f.to_vector() - x.apply_force(&f).to_vector()).norm() < 1e-13);
        let y = Transform::from_pose(&rpy(-0.2, 0.1, 0.4), &Vector3::new(1.0, 0.0, 0.3));
        assert!((y.compose(&x).to_matrix() - y.to_matrix() * xm).norm() < 1e-13);
        assert!((x.inverse().to_matrix() - xm.try_inverse().unwrap()).norm() < 1e-13);
    }

    #[test]
    fn cross_products_are_dual() {
        let a: Motion<f64> = Motion::new(Vector3::new(0.3, -1.0, 0.2), Vector3::new(0.5, 0.1, -0.4));
        let m = Motion::new(Vector3::new(1.0, 2.0, -0.5), Vector3::new(-0.3, 0.4, 0.8));
        let f = Force::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(1.0, 0.5, -2.0));
        // (a ×ₘ m) · f = −m · (a ×* f)
        let lhs = a.cross_motion(&m).dot(&f);
        let rhs = -m.dot(&a.cross_force(&f));
        assert!((lhs - rhs).abs() < 1e-14);
    }

    #[test]
    fn rotations_are_orthonormal() {
        let r = rpy(0.4, 0.5, -1.2);
        assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-14);
        let ax = Vector3::new(1.0, 2.0, 2.0) / 3.0;
        let q = axis_angle(&ax, 0.7);
        assert!((q * ax - ax).norm() < 1e-15);
        let rz = axis_angle(&Vector3::z(), 0.3);
        assert!((rz - rpy(0.0, 0.0, 0.3)).norm() < 1e-15);
    }
}
