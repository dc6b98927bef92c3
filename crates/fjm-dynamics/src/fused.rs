//! Fused multiply–add for the spatial kernels, where the target has it.
//!
//! Rust does not contract `a * b + c` into one fused multiply–add (that would change the
//! rounding), so a build for a CPU with FMA (`-C target-cpu=native` on x86-64-v3 and later,
//! or `-C target-feature=+fma`) gets none unless the code asks for it. The kernels here ask
//! for it when both hold: the target has FMA (`cfg(target_feature = "fma")`, known at compile
//! time) and the scalar is `f64` (a `TypeId` test, folded at compile time). Otherwise they
//! are the plain expressions the kernels used before, operation for operation, so a build
//! without FMA (the x86-64 baseline) computes bit-identical results, and other scalars (the
//! dual numbers of the linearization) are untouched. Without FMA hardware `f64::mul_add`
//! would be a slow library call, hence the compile-time gate instead of calling it always.
//!
//! A fused build rounds differently (once per `a b + c` instead of twice): results differ
//! from the baseline build in the last bits, well inside the 1e-9 of the Pinocchio fixtures.

use std::any::TypeId;

use nalgebra::{Matrix3, RealField, Vector3};

/// Whether the kernels fuse for scalar `T` in this build.
#[inline(always)]
pub(crate) fn fused<T: 'static>() -> bool {
    cfg!(target_feature = "fma") && TypeId::of::<T>() == TypeId::of::<f64>()
}

/// `a b + c`: fused where [`fused`] holds, else `a * b + c`.
#[inline(always)]
pub(crate) fn mul_add<T: RealField + Copy>(a: T, b: T, c: T) -> T {
    if fused::<T>() {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// `a b − c d` (fused: `a b + (−c d)` with one rounding of `a b + …`).
#[inline(always)]
fn mul_sub_mul<T: RealField + Copy>(a: T, b: T, c: T, d: T) -> T {
    mul_add(a, b, -(c * d))
}

/// `a × b`; nalgebra's `cross` unless fused.
#[inline(always)]
pub(crate) fn cross<T: RealField + Copy>(a: &Vector3<T>, b: &Vector3<T>) -> Vector3<T> {
    if fused::<T>() {
        Vector3::new(mul_sub_mul(a.y, b.z, a.z, b.y), mul_sub_mul(a.z, b.x, a.x, b.z), mul_sub_mul(a.x, b.y, a.y, b.x))
    } else {
        a.cross(b)
    }
}

/// `aᵀ b`; nalgebra's `dot` unless fused.
#[inline(always)]
pub(crate) fn dot<T: RealField + Copy>(a: &Vector3<T>, b: &Vector3<T>) -> T {
    if fused::<T>() {
        mul_add(a.z, b.z, mul_add(a.y, b.y, a.x * b.x))
    } else {
        a.dot(b)
    }
}

/// `x s + y` for a vector `x` (fused per component).
#[inline(always)]
pub(crate) fn axpy<T: RealField + Copy>(x: &Vector3<T>, s: T, y: &Vector3<T>) -> Vector3<T> {
    if fused::<T>() {
        Vector3::new(mul_add(x.x, s, y.x), mul_add(x.y, s, y.y), mul_add(x.z, s, y.z))
    } else {
        x * s + y
    }
}

/// `E v` as columns, `E₀ v_x + E₁ v_y + E₂ v_z`, fused (only called where [`fused`] holds).
#[inline(always)]
pub(crate) fn mat_vec_fused<T: RealField + Copy>(e: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    let row = |i: usize| mul_add(e[(i, 2)], v.z, mul_add(e[(i, 1)], v.y, e[(i, 0)] * v.x));
    Vector3::new(row(0), row(1), row(2))
}

/// `Eᵀ v`, fused (only called where [`fused`] holds).
#[inline(always)]
pub(crate) fn mat_tr_vec_fused<T: RealField + Copy>(e: &Matrix3<T>, v: &Vector3<T>) -> Vector3<T> {
    let col = |j: usize| mul_add(e[(2, j)], v.z, mul_add(e[(1, j)], v.y, e[(0, j)] * v.x));
    Vector3::new(col(0), col(1), col(2))
}

/// `A B`; nalgebra's product unless fused.
#[inline(always)]
pub(crate) fn mat_mul<T: RealField + Copy>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    if fused::<T>() {
        let c = |j: usize| mat_vec_fused(a, &b.column(j).into_owned());
        Matrix3::from_columns(&[c(0), c(1), c(2)])
    } else {
        a * b
    }
}

/// `Aᵀ B`; nalgebra's `tr_mul` unless fused.
#[inline(always)]
pub(crate) fn mat_tr_mul<T: RealField + Copy>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    if fused::<T>() {
        let c = |j: usize| mat_tr_vec_fused(a, &b.column(j).into_owned());
        Matrix3::from_columns(&[c(0), c(1), c(2)])
    } else {
        a.tr_mul(b)
    }
}

/// `M − x yᵀ`; nalgebra's expression unless fused.
#[inline(always)]
pub(crate) fn sub_outer<T: RealField + Copy>(m: &Matrix3<T>, x: &Vector3<T>, y: &Vector3<T>) -> Matrix3<T> {
    if fused::<T>() {
        Matrix3::from_fn(|i, j| mul_add(-x[i], y[j], m[(i, j)]))
    } else {
        m - x * y.transpose()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernels_match_the_plain_expressions() {
        let a: Matrix3<f64> = Matrix3::new(0.3, -1.2, 0.7, 2.0, 0.1, -0.4, 0.9, 1.1, -2.3);
        let b = Matrix3::new(-0.5, 0.2, 1.4, 0.8, -1.7, 0.6, 0.05, 0.3, 0.9);
        let x: Vector3<f64> = Vector3::new(0.4, -0.9, 1.3);
        let y = Vector3::new(-1.1, 0.25, 0.6);
        let tol = 1e-14;
        assert!((cross(&x, &y) - x.cross(&y)).norm() < tol);
        assert!((dot(&x, &y) - x.dot(&y)).abs() < tol);
        assert!((axpy(&x, 0.7, &y) - (x * 0.7 + y)).norm() < tol);
        assert!((mat_vec_fused(&a, &x) - a * x).norm() < tol);
        assert!((mat_tr_vec_fused(&a, &x) - a.tr_mul(&x)).norm() < tol);
        assert!((mat_mul(&a, &b) - a * b).norm() < tol);
        assert!((mat_tr_mul(&a, &b) - a.tr_mul(&b)).norm() < tol);
        assert!((sub_outer(&a, &x, &y) - (a - x * y.transpose())).norm() < tol);
        // Without FMA in the target they are the plain expressions, bit for bit.
        if !cfg!(target_feature = "fma") {
            assert!(!fused::<f64>());
            assert_eq!(mat_mul(&a, &b), a * b);
            assert_eq!(cross(&x, &y), x.cross(&y));
        }
        assert!(!fused::<f32>());
    }
}
