//! Joints: the kinds the builder accepts, the axis (with the coordinate axes as a faster
//! special case), and the joint kernels RBDA calls `jcalc` and the `S_i` operations
//! (`S_iᵀ f`, `S_i x`, `v × S_i x`, `I S_i`, `X⁻¹ S_i`, `Iᴬ S_i`) the algorithms use.

use nalgebra::{Matrix3, RealField, Vector3};

use crate::spatial::{axis_angle, ArticulatedInertia, Force, Motion, RigidInertia, Transform};

/// The kind of a joint as the builder accepts it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum JointType {
    /// Rotation about the joint axis (URDF `revolute` and `continuous`: one angle).
    Revolute,
    /// Translation along the joint axis.
    Prismatic,
    /// No motion: the child is merged into the parent body.
    Fixed,
}

/// Joint axis in the joint (child-body) frame; the coordinate axes get a faster `jcalc`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axis<T: RealField + Copy> {
    /// +x.
    X,
    /// +y.
    Y,
    /// +z.
    Z,
    /// Any other unit vector.
    General(Vector3<T>),
}

impl<T: RealField + Copy> Axis<T> {
    /// The unit axis as a vector.
    pub fn vector(&self) -> Vector3<T> {
        match self {
            Axis::X => Vector3::x(),
            Axis::Y => Vector3::y(),
            Axis::Z => Vector3::z(),
            Axis::General(a) => *a,
        }
    }
}

/// `aᵀ x`.
#[inline(always)]
pub(super) fn axis_dot<T: RealField + Copy>(a: &Axis<T>, x: &Vector3<T>) -> T {
    match a {
        Axis::X => x.x,
        Axis::Y => x.y,
        Axis::Z => x.z,
        Axis::General(a) => a.dot(x),
    }
}

/// `a s`.
#[inline(always)]
pub(super) fn axis_scale<T: RealField + Copy>(a: &Axis<T>, s: T) -> Vector3<T> {
    let z = T::zero();
    match a {
        Axis::X => Vector3::new(s, z, z),
        Axis::Y => Vector3::new(z, s, z),
        Axis::Z => Vector3::new(z, z, s),
        Axis::General(a) => a * s,
    }
}

/// `w × (a s)`.
#[inline(always)]
pub(super) fn cross_axis<T: RealField + Copy>(w: &Vector3<T>, a: &Axis<T>, s: T) -> Vector3<T> {
    let z = T::zero();
    match a {
        Axis::X => Vector3::new(z, w.z * s, -(w.y * s)),
        Axis::Y => Vector3::new(-(w.z * s), z, w.x * s),
        Axis::Z => Vector3::new(w.y * s, -(w.x * s), z),
        Axis::General(a) => w.cross(&(a * s)),
    }
}

/// `M a`.
#[inline(always)]
pub(super) fn axis_column<T: RealField + Copy>(a: &Axis<T>, m: &Matrix3<T>) -> Vector3<T> {
    match a {
        Axis::X => m.column(0).into_owned(),
        Axis::Y => m.column(1).into_owned(),
        Axis::Z => m.column(2).into_owned(),
        Axis::General(a) => m * a,
    }
}

/// `Mᵀ a`.
#[inline(always)]
pub(super) fn axis_row<T: RealField + Copy>(a: &Axis<T>, m: &Matrix3<T>) -> Vector3<T> {
    match a {
        Axis::X => m.row(0).transpose(),
        Axis::Y => m.row(1).transpose(),
        Axis::Z => m.row(2).transpose(),
        Axis::General(a) => m.tr_mul(a),
    }
}

/// A moving joint of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Joint<T: RealField + Copy> {
    /// Revolute about an axis.
    Revolute(Axis<T>),
    /// Prismatic along an axis.
    Prismatic(Axis<T>),
}

impl<T: RealField + Copy> Joint<T> {
    /// Joint transform `X_J(q)` composed with the tree transform `xt = X_T(i)`: `ⁱX_λ(i) = X_J(q_i) X_T(i)`.
    #[inline(always)]
    pub fn jcalc(&self, xt: &Transform<T>, q: T) -> Transform<T> {
        match self {
            Joint::Revolute(axis) => {
                let (s, c) = crate::trig::sin_cos(q);
                let e = &xt.e;
                if crate::fused::fused::<T>() {
                    if let Some(e_new) = rotate_rows_fused(axis, e, s, c) {
                        return Transform { e: e_new, r: xt.r };
                    }
                }
                // E = R(a, q)ᵀ E_T; rows of E_T mix for coordinate axes.
                let e_new = match axis {
                    Axis::X => Matrix3::from_rows(&[e.row(0).into_owned(), e.row(1) * c + e.row(2) * s, e.row(2) * c - e.row(1) * s]),
                    Axis::Y => Matrix3::from_rows(&[e.row(0) * c - e.row(2) * s, e.row(1).into_owned(), e.row(2) * c + e.row(0) * s]),
                    Axis::Z => Matrix3::from_rows(&[e.row(0) * c + e.row(1) * s, e.row(1) * c - e.row(0) * s, e.row(2).into_owned()]),
                    Axis::General(a) => axis_angle(a, q).tr_mul(e),
                };
                Transform { e: e_new, r: xt.r }
            }
            Joint::Prismatic(axis) => {
                let a = axis.vector();
                Transform { e: xt.e, r: xt.r + xt.e.tr_mul(&(a * q)) }
            }
        }
    }

    /// `S_iᵀ f`: a component pick for the coordinate axes. Does not allocate.
    #[inline(always)]
    pub(crate) fn s_dot(&self, f: &Force<T>) -> T {
        match self {
            Joint::Revolute(a) => axis_dot(a, &f.n),
            Joint::Prismatic(a) => axis_dot(a, &f.f),
        }
    }

    /// `S_i x`.
    #[inline(always)]
    pub(crate) fn s_scale(&self, x: T) -> Motion<T> {
        match self {
            Joint::Revolute(a) => Motion { w: axis_scale(a, x), v: Vector3::zeros() },
            Joint::Prismatic(a) => Motion { w: Vector3::zeros(), v: axis_scale(a, x) },
        }
    }

    /// `m ×ₘ (S_i x)`.
    #[inline(always)]
    pub(crate) fn cross_s(&self, m: &Motion<T>, x: T) -> Motion<T> {
        match self {
            // [ω; v] ×ₘ [a x; 0] = [ω × a x; v × a x]
            Joint::Revolute(a) => Motion { w: cross_axis(&m.w, a, x), v: cross_axis(&m.v, a, x) },
            // [ω; v] ×ₘ [0; a x] = [0; ω × a x]
            Joint::Prismatic(a) => Motion { w: Vector3::zeros(), v: cross_axis(&m.w, a, x) },
        }
    }

    /// `I S_i` for a rigid-body inertia: `[Ī a; −h × a]` (revolute) or `[h × a; m a]` (prismatic).
    #[inline(always)]
    pub(crate) fn inertia_s(&self, inertia: &RigidInertia<T>) -> Force<T> {
        match self {
            Joint::Revolute(a) => Force { n: axis_column(a, &inertia.i), f: -cross_axis(&inertia.h, a, T::one()) },
            Joint::Prismatic(a) => Force { n: cross_axis(&inertia.h, a, T::one()), f: axis_scale(a, inertia.m) },
        }
    }

    /// `X⁻¹ S_i` for `x = ⁱX_A`: the motion subspace in A coordinates,
    /// `[Eᵀa; r × Eᵀa]` (revolute) or `[0; Eᵀa]` (prismatic).
    #[inline(always)]
    pub(crate) fn s_to_parent(&self, x: &Transform<T>) -> Motion<T> {
        match self {
            Joint::Revolute(a) => {
                let w = axis_row(a, &x.e);
                Motion { w, v: x.r.cross(&w) }
            }
            Joint::Prismatic(a) => Motion { w: Vector3::zeros(), v: axis_row(a, &x.e) },
        }
    }

    /// `Iᴬ S_i`: a column of `Iᴬ` for the coordinate axes.
    #[inline(always)]
    pub(crate) fn articulated_s(&self, ia: &ArticulatedInertia<T>) -> Force<T> {
        match self {
            // [A B; Bᵀ C] [a; 0] = [A a; Bᵀ a]
            Joint::Revolute(a) => Force { n: axis_column(a, &ia.a), f: axis_row(a, &ia.b) },
            // [A B; Bᵀ C] [0; a] = [B a; C a]
            Joint::Prismatic(a) => Force { n: axis_column(a, &ia.b), f: axis_column(a, &ia.c) },
        }
    }
}

/// `R(a, q)ᵀ E` for a coordinate axis with fused multiply–adds (`None` for a general axis):
/// rows j, k of E become `E_j c + E_k s` and `E_k c − E_j s` ((j, k) = (1, 2), (2, 0), (0, 1)
/// for x, y, z).
#[inline(always)]
fn rotate_rows_fused<T: RealField + Copy>(axis: &Axis<T>, e: &Matrix3<T>, s: T, c: T) -> Option<Matrix3<T>> {
    use crate::fused::mul_add;
    let (j, k) = match axis {
        Axis::X => (1, 2),
        Axis::Y => (2, 0),
        Axis::Z => (0, 1),
        Axis::General(_) => return None,
    };
    let mut out = *e;
    for col in 0..3 {
        let (ej, ek) = (e[(j, col)], e[(k, col)]);
        out[(j, col)] = mul_add(ej, c, ek * s);
        out[(k, col)] = mul_add(ek, c, -(ej * s));
    }
    Some(out)
}

pub(super) fn classify_axis(a: &Vector3<f64>) -> Axis<f64> {
    let eps = 1e-14;
    if (a - Vector3::x()).norm() < eps {
        Axis::X
    } else if (a - Vector3::y()).norm() < eps {
        Axis::Y
    } else if (a - Vector3::z()).norm() < eps {
        Axis::Z
    } else {
        Axis::General(*a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fused_row_rotation_is_the_rotation_about_each_coordinate_axis() {
        // `rotate_rows_fused` is the path of builds for a target with FMA; called directly (in a
        // build without FMA its products are plain) it must be R(a, q)ᵀ E for a = x, y, z.
        let e = Matrix3::new(0.3, -0.2, 0.9, 0.5, 0.7, -0.1, -0.8, 0.4, 0.2);
        for q in [-2.9, -0.6, 0.0, 0.6, 1.7] {
            let (s, c) = crate::trig::sin_cos(q);
            for (axis, a) in [(Axis::X, Vector3::x()), (Axis::Y, Vector3::y()), (Axis::Z, Vector3::z())] {
                let got = rotate_rows_fused(&axis, &e, s, c).expect("a coordinate axis");
                let want = axis_angle(&a, q).tr_mul(&e);
                assert!((got - want).abs().max() < 1e-15, "axis {a:?}, q = {q}");
            }
            assert!(rotate_rows_fused(&Axis::General(Vector3::new(0.6, 0.8, 0.0)), &e, s, c).is_none());
        }
    }
}
