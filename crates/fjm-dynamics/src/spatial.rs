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
//! All operations work on 3-vectors and 3×3 blocks; nothing allocates.

use std::any::TypeId;

use nalgebra::{Matrix3, Matrix6, RealField, Vector3, Vector6};

/// `E v`. For f64 nalgebra's product (inlined, vectorised); for other scalars (the dual
/// numbers of the consistent reference and the exact linearization) written out in the same
/// order, `Σ_j E_ij v_j`: nalgebra's generic product is a call per product there.
#[inline(always)]
pub(crate) fn mat_vec<T: RealField + Copy>(e: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    if TypeId::of::<T>() == TypeId::of::<f64>() {
        return e * v;
    }
    let row = |i: usize| e[(i, 0)] * v.x + e[(i, 1)] * v.y + e[(i, 2)] * v.z;
    Vector3::new(row(0), row(1), row(2))
}

/// `Eᵀ v`, as [`mat_vec`] (f64: nalgebra's `tr_mul`; else `Σ_i E_ij v_i` written out).
#[inline(always)]
pub(crate) fn mat_tr_vec<T: RealField + Copy>(e: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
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
    let se = s * e;
    let c = |i: usize, j: usize| e[(0, i)] * se[(0, j)] + e[(1, i)] * se[(1, j)] + e[(2, i)] * se[(2, j)];
    let (m00, m01, m02, m11, m12, m22) = (c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2));
    Matrix3::new(m00, m01, m02, m01, m11, m12, m02, m12, m22)
}

/// `[r]× M`, computed as the cross product of `r` with each column of `M`.
#[inline(always)]
pub(crate) fn cross_columns<T: RealField + Copy>(r: &Vector3<T>, m: &Matrix3<T>) -> Matrix3<T> {
    let c0 = r.cross(&m.column(0).into_owned());
    let c1 = r.cross(&m.column(1).into_owned());
    let c2 = r.cross(&m.column(2).into_owned());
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
        Motion { w: self.w.cross(&m.w), v: self.w.cross(&m.v) + self.v.cross(&m.w) }
    }
    /// Force cross product `self ×* f = [ω×n + v×f; ω×f]` (RBDA eq. 2.32).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force { n: self.w.cross(&f.n) + self.v.cross(&f.f), f: self.w.cross(&f.f) }
    }
    /// Scalar product with a force, `mᵀ f` (power).
    #[inline(always)]
    pub fn dot(&self, f: &Force<T>) -> T {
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
        Motion { w: mat_vec(&self.e, &m.w), v: mat_vec(&self.e, &(m.v - self.r.cross(&m.w))) }
    }

    /// `X⁻¹ m = [Eᵀ ω; Eᵀ v + r × Eᵀ ω]` (B to A coordinates).
    #[inline(always)]
    pub fn inv_apply_motion(&self, m: &Motion<T>) -> Motion<T> {
        let w = mat_tr_vec(&self.e, &m.w);
        Motion { w, v: mat_tr_vec(&self.e, &m.v) + self.r.cross(&w) }
    }

    /// `X* f = [E (n − r × f); E f]` (force from A to B coordinates).
    #[inline(always)]
    pub fn apply_force(&self, f: &Force<T>) -> Force<T> {
        Force { n: mat_vec(&self.e, &(f.n - self.r.cross(&f.f))), f: mat_vec(&self.e, &f.f) }
    }

    /// `Xᵀ f = [Eᵀ n + r × Eᵀ f; Eᵀ f]` (force from B to A coordinates).
    #[inline(always)]
    pub fn tr_apply_force(&self, f: &Force<T>) -> Force<T> {
        let ff = mat_tr_vec(&self.e, &f.f);
        Force { n: mat_tr_vec(&self.e, &f.n) + self.r.cross(&ff), f: ff }
    }

    /// Composition `ᶜX_A = ᶜX_B · ᴮX_A` with `self = ᶜX_B`.
    #[inline(always)]
    pub fn compose(&self, b_x_a: &Transform<T>) -> Transform<T> {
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

/// Rigid-body spatial inertia in the frame of its body: mass `m`, first moment `h = m c`
/// (c: centre of mass) and rotational inertia `Ī` about the frame origin (RBDA eq. 2.63):
/// `I = [Ī  [h]×; [h]×ᵀ  m 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia<T: RealField + Copy> {
    /// Mass m.
    pub m: T,
    /// First moment of mass h = m c.
    pub h: Vector3<T>,
    /// Rotational inertia about the frame origin, Ī = I_c − m [c]×².
    pub i: Matrix3<T>,
}

impl<T: RealField + Copy> RigidInertia<T> {
    /// The zero inertia (a massless body).
    pub fn zero() -> Self {
        Self { m: T::zero(), h: Vector3::zeros(), i: Matrix3::zeros() }
    }

    /// From mass, centre of mass `c` and rotational inertia `i_c` about the centre of mass
    /// (all in the body frame).
    pub fn from_com(m: T, c: Vector3<T>, i_c: Matrix3<T>) -> Self {
        let cx = skew(&c);
        Self { m, h: c * m, i: i_c - cx * cx * m }
    }

    /// Centre of mass (`h / m`); the frame origin for a massless body.
    pub fn com(&self) -> Vector3<T> {
        if self.m > T::zero() {
            self.h / self.m
        } else {
            Vector3::zeros()
        }
    }

    /// Rotational inertia about the centre of mass.
    pub fn inertia_at_com(&self) -> Matrix3<T> {
        let c = self.com();
        let cx = skew(&c);
        self.i + cx * cx * self.m
    }

    /// `I m = [Ī ω + h × v; m v − h × ω]`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion<T>) -> Force<T> {
        Force { n: mat_vec(&self.i, &m.w) + self.h.cross(&m.v), f: m.v * self.m - self.h.cross(&m.w) }
    }

    /// Expresses an inertia given in B coordinates in A coordinates, `Xᵀ I X` with `x = ᴮX_A`.
    #[inline(always)]
    pub fn transform_to_parent(&self, x: &Transform<T>) -> RigidInertia<T> {
        // y = Eᵀ h, h_A = y + m r; Ī_A = Eᵀ Ī E − [r]×[y]× − [y]×[r]× − m [r]×²  (RBDA 2.66).
        // With [a]×[b]× = b aᵀ − (a·b) 1 and p = y + ½ m r:
        // Ī_A = Eᵀ Ī E − (p rᵀ + r pᵀ) + 2 (r·p) 1
        let r = x.r;
        let y = x.e.tr_mul(&self.h);
        let p = y + r * (self.m * nalgebra::convert::<f64, T>(0.5));
        let rp2 = r.dot(&p) * nalgebra::convert::<f64, T>(2.0);
        let rot = sym_congruence(&x.e, &self.i);
        let i = Matrix3::new(
            rot[(0, 0)] - (p.x * r.x + p.x * r.x) + rp2,
            rot[(0, 1)] - (p.x * r.y + r.x * p.y),
            rot[(0, 2)] - (p.x * r.z + r.x * p.z),
            rot[(0, 1)] - (p.x * r.y + r.x * p.y),
            rot[(1, 1)] - (p.y * r.y + p.y * r.y) + rp2,
            rot[(1, 2)] - (p.y * r.z + r.y * p.z),
            rot[(0, 2)] - (p.x * r.z + r.x * p.z),
            rot[(1, 2)] - (p.y * r.z + r.y * p.z),
            rot[(2, 2)] - (p.z * r.z + p.z * r.z) + rp2,
        );
        RigidInertia { m: self.m, h: y + r * self.m, i }
    }

    /// Sum of two inertias in the same frame.
    pub fn add(&self, o: &RigidInertia<T>) -> RigidInertia<T> {
        RigidInertia { m: self.m + o.m, h: self.h + o.h, i: self.i + o.i }
    }

    /// As a 6×6 matrix `[Ī [h]×; [h]×ᵀ m1]`.
    pub fn to_matrix(&self) -> Matrix6<T> {
        let mut out = Matrix6::zeros();
        let hx = skew(&self.h);
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.i);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * self.m));
        out
    }
}

/// Symmetric 6×6 articulated-body inertia `Iᴬ = [A B; Bᵀ C]` (A, C symmetric 3×3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia<T: RealField + Copy> {
    /// Angular–angular block.
    pub a: Matrix3<T>,
    /// Angular–linear block.
    pub b: Matrix3<T>,
    /// Linear–linear block.
    pub c: Matrix3<T>,
}

impl<T: RealField + Copy> ArticulatedInertia<T> {
    /// The zero inertia.
    pub fn zero() -> Self {
        Self { a: Matrix3::zeros(), b: Matrix3::zeros(), c: Matrix3::zeros() }
    }

    /// From a rigid-body inertia.
    #[inline(always)]
    pub fn from_rigid(i: &RigidInertia<T>) -> Self {
        Self { a: i.i, b: skew(&i.h), c: Matrix3::identity() * i.m }
    }

    /// `Iᴬ m`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion<T>) -> Force<T> {
        Force { n: mat_vec(&self.a, &m.w) + mat_vec(&self.b, &m.v), f: mat_tr_vec(&self.b, &m.w) + mat_vec(&self.c, &m.v) }
    }

    /// `Iᴬ − U Uᵀ / d` with `U = [u_n; u_f]` given as a force.
    #[inline(always)]
    pub fn sub_rank_one(&self, u: &Force<T>, d_inv: T) -> Self {
        let un = u.n * d_inv;
        let uf = u.f * d_inv;
        Self { a: self.a - un * u.n.transpose(), b: self.b - un * u.f.transpose(), c: self.c - uf * u.f.transpose() }
    }

    /// `Xᵀ Iᴬ X` with `x = ᴮX_A`: expresses an inertia in B coordinates in A coordinates.
    #[inline(always)]
    pub fn transform_to_parent(&self, x: &Transform<T>) -> Self {
        // Rotate: A' = EᵀAE, B' = EᵀBE, C' = EᵀCE; then translate by r:
        // A'' = A' − B'[r]× + [r]×B'ᵀ − [r]×C'[r]×,  B'' = B' + [r]×C',  C'' = C'
        let a1 = sym_congruence(&x.e, &self.a);
        let b1 = x.e.tr_mul(&(self.b * x.e));
        let c1 = sym_congruence(&x.e, &self.c);
        let r = &x.r;
        // [r]× C' (column by column), and B'[r]× = −([r]× B'ᵀ)ᵀ
        let rc = cross_columns(r, &c1);
        let rbt = cross_columns(r, &b1.transpose());
        // [r]× C'[r]× = −[r]× ([r]× C')ᵀ, symmetric
        let rcr = cross_columns(r, &rc.transpose());
        // A'' = A' + rbt + rbtᵀ + rcr  (−B'[r]× = rbtᵀ… see above; −[r]×C'[r]× = rcr)
        let a = Matrix3::new(
            a1[(0, 0)] + rbt[(0, 0)] + rbt[(0, 0)] + rcr[(0, 0)],
            a1[(0, 1)] + rbt[(0, 1)] + rbt[(1, 0)] + rcr[(0, 1)],
            a1[(0, 2)] + rbt[(0, 2)] + rbt[(2, 0)] + rcr[(0, 2)],
            a1[(0, 1)] + rbt[(0, 1)] + rbt[(1, 0)] + rcr[(0, 1)],
            a1[(1, 1)] + rbt[(1, 1)] + rbt[(1, 1)] + rcr[(1, 1)],
            a1[(1, 2)] + rbt[(1, 2)] + rbt[(2, 1)] + rcr[(1, 2)],
            a1[(0, 2)] + rbt[(0, 2)] + rbt[(2, 0)] + rcr[(0, 2)],
            a1[(1, 2)] + rbt[(1, 2)] + rbt[(2, 1)] + rcr[(1, 2)],
            a1[(2, 2)] + rbt[(2, 2)] + rbt[(2, 2)] + rcr[(2, 2)],
        );
        Self { a, b: b1 + rc, c: c1 }
    }

    /// Adds another inertia in place.
    #[inline(always)]
    pub fn add_assign(&mut self, o: &Self) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }

    /// As a 6×6 matrix.
    pub fn to_matrix(&self) -> Matrix6<T> {
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.a);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.b);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&self.b.transpose());
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.c);
        out
    }
}

impl Transform<f64> {
    /// Casts to another scalar type (e.g. dual numbers).
    pub fn cast<U: RealField + Copy>(&self) -> Transform<U> {
        Transform { e: self.e.map(nalgebra::convert), r: self.r.map(nalgebra::convert) }
    }
}

impl RigidInertia<f64> {
    /// Casts to another scalar type (e.g. dual numbers).
    pub fn cast<U: RealField + Copy>(&self) -> RigidInertia<U> {
        RigidInertia { m: nalgebra::convert(self.m), h: self.h.map(nalgebra::convert), i: self.i.map(nalgebra::convert) }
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
    fn inertia_transforms_match_congruence() {
        let x = tf();
        let i_c = Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.2, 0.03, -0.02, 0.03, 0.25);
        let i = RigidInertia::from_com(2.5, Vector3::new(0.1, -0.2, 0.05), i_c);
        let expect = x.to_matrix().transpose() * i.to_matrix() * x.to_matrix();
        assert!((i.transform_to_parent(&x).to_matrix() - expect).norm() < 1e-13);
        let ia = ArticulatedInertia::from_rigid(&i);
        assert!((ia.transform_to_parent(&x).to_matrix() - expect).norm() < 1e-13);
        let m = Motion::new(Vector3::new(1.0, 2.0, -0.5), Vector3::new(-0.3, 0.4, 0.8));
        assert!((i.mul_motion(&m).to_vector() - i.to_matrix() * m.to_vector()).norm() < 1e-14);
        assert!((ia.mul_motion(&m).to_vector() - i.to_matrix() * m.to_vector()).norm() < 1e-14);
        assert!((i.inertia_at_com() - i_c).norm() < 1e-14);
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
