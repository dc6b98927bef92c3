//! Spatial inertias (RBDA §2.13–2.15): the rigid-body inertia `I`, the articulated-body
//! inertia `Iᴬ`, and `B(I, v)`, the bias-inertia factor of the Coriolis matrix
//! (Echeandia & Wensing 2021; see [`coriolis`](crate::algorithms::coriolis)).

use nalgebra::{Matrix3, Matrix6, RealField, Vector3};

use super::{cross_columns, mat_tr_vec, mat_vec, skew, sym_congruence, Force, Motion, Transform};
use crate::fused::{axpy, cross, dot, fused, mat_mul, mat_tr_mul, mul_add, sub_outer};

/// Rigid-body spatial inertia in the frame of its body: mass `m`, first moment `h = m c`
/// (c: centre of mass) and rotational inertia `Ī` about the frame origin (RBDA eq. 2.63):
/// `I = [Ī  [h]×; [h]×ᵀ  m 1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidInertia<T: RealField + Copy> {
    /// Mass m.
    pub m: T,
    /// First moment of mass h = m c.
    pub h: Vector3<T>,
    /// Rotational inertia about the frame origin, `Ī = I_c − m [c]×²`.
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
        Force { n: mat_vec(&self.i, &m.w) + cross(&self.h, &m.v), f: m.v * self.m - cross(&self.h, &m.w) }
    }

    /// Expresses an inertia given in B coordinates in A coordinates, `Xᵀ I X` with `x = ᴮX_A`.
    #[inline(always)]
    pub fn transform_to_parent(&self, x: &Transform<T>) -> RigidInertia<T> {
        // y = Eᵀ h, h_A = y + m r; Ī_A = Eᵀ Ī E − [r]×[y]× − [y]×[r]× − m [r]×²  (RBDA 2.66).
        // With [a]×[b]× = b aᵀ − (a·b) 1 and p = y + ½ m r:
        // Ī_A = Eᵀ Ī E − (p rᵀ + r pᵀ) + 2 (r·p) 1
        let r = x.r;
        if fused::<T>() {
            let rot = sym_congruence(&x.e, &self.i);
            let y = mat_tr_vec(&x.e, &self.h);
            let p = axpy(&r, self.m * nalgebra::convert::<f64, T>(0.5), &y);
            let rp2 = dot(&r, &p) * nalgebra::convert::<f64, T>(2.0);
            // Ī_A,kl = rot_kl − p_k r_l − r_k p_l (+ 2 r·p on the diagonal)
            let e = |k: usize, l: usize| mul_add(-p[k], r[l], mul_add(-r[k], p[l], rot[(k, l)]));
            let (i01, i02, i12) = (e(0, 1), e(0, 2), e(1, 2));
            let i = Matrix3::new(e(0, 0) + rp2, i01, i02, i01, e(1, 1) + rp2, i12, i02, i12, e(2, 2) + rp2);
            return RigidInertia { m: self.m, h: axpy(&r, self.m, &y), i };
        }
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
        Self { a: sub_outer(&self.a, &un, &u.n), b: sub_outer(&self.b, &un, &u.f), c: sub_outer(&self.c, &uf, &u.f) }
    }

    /// `Xᵀ Iᴬ X` with `x = ᴮX_A`: expresses an inertia in B coordinates in A coordinates.
    #[inline(always)]
    pub fn transform_to_parent(&self, x: &Transform<T>) -> Self {
        // Rotate: A' = EᵀAE, B' = EᵀBE, C' = EᵀCE; then translate by r:
        // A'' = A' − B'[r]× + [r]×B'ᵀ − [r]×C'[r]×,  B'' = B' + [r]×C',  C'' = C'
        let a1 = sym_congruence(&x.e, &self.a);
        let b1 = mat_tr_mul(&x.e, &mat_mul(&self.b, &x.e));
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

impl RigidInertia<f64> {
    /// Casts to another scalar type (e.g. dual numbers).
    pub fn cast<U: RealField + Copy>(&self) -> RigidInertia<U> {
        RigidInertia { m: nalgebra::convert(self.m), h: self.h.map(nalgebra::convert), i: self.i.map(nalgebra::convert) }
    }
}

/// `B(I, v) = [t 0; [b]× 0]` (6×6 in blocks), the form every body's and every composite
/// body's `B` takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct BiasInertia<T: RealField + Copy> {
    /// Angular–angular block.
    pub(crate) t: Matrix3<T>,
    /// The linear–angular block is `[b]×`.
    pub(crate) b: Vector3<T>,
}

impl<T: RealField + Copy> BiasInertia<T> {
    pub(crate) fn zero() -> Self {
        Self { t: Matrix3::zeros(), b: Vector3::zeros() }
    }

    /// `B(I, v)` for a rigid-body inertia and a motion in the same coordinates.
    #[inline(always)]
    pub(crate) fn new(i: &RigidInertia<T>, v: &Motion<T>) -> Self {
        let (w, vl, h) = (&v.w, &v.v, &i.h);
        // p = m v + ω × h;  n = Ī ω + h × v
        let p = vl * i.m + w.cross(h);
        let n = i.i * w + h.cross(vl);
        // [ω]×Ī − Ī[ω]× = W + Wᵀ with W = [ω]×Ī (Ī symmetric)
        let wi = cross_columns(w, &i.i);
        // [v]×[h]× + [h]×[v]× = h vᵀ + v hᵀ − 2 (h·v) 1
        let hv2 = h.dot(vl) * nalgebra::convert::<f64, T>(2.0);
        let half = nalgebra::convert::<f64, T>(0.5);
        let t = Matrix3::from_fn(|r, c| {
            let sym = wi[(r, c)] + wi[(c, r)] - (h[r] * vl[c] + vl[r] * h[c]);
            let diag = if r == c { hv2 } else { T::zero() };
            // −[n]×
            let nx = match (r, c) {
                (0, 1) => n.z,
                (0, 2) => -n.y,
                (1, 0) => -n.z,
                (1, 2) => n.x,
                (2, 0) => n.y,
                (2, 1) => -n.x,
                _ => T::zero(),
            };
            (sym + diag + nx) * half
        });
        Self { t, b: -p }
    }

    /// `B m = [t ω; b × ω]`.
    #[inline(always)]
    pub(crate) fn mul_motion(&self, m: &Motion<T>) -> Force<T> {
        Force { n: self.t * m.w, f: self.b.cross(&m.w) }
    }

    /// Angular part of `Bᵀ m = [tᵀ ω − b × v; 0]`.
    #[inline(always)]
    pub(crate) fn tr_mul_motion_n(&self, m: &Motion<T>) -> Vector3<T> {
        self.t.tr_mul(&m.w) - self.b.cross(&m.v)
    }

    #[inline(always)]
    pub(crate) fn add_assign(&mut self, o: &Self) {
        self.t += o.t;
        self.b += o.b;
    }
}

#[cfg(test)]
mod tests {
    use super::super::rpy;
    use super::*;

    fn tf() -> Transform<f64> {
        Transform::from_pose(&rpy(0.3, -0.7, 1.1), &Vector3::new(0.2, -0.5, 0.9))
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
}
