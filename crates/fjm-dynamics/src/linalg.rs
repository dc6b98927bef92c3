//! Dense Cholesky factorization and solve, in place and generic over the scalar: the one copy
//! the reduced forward dynamics ([`crate::aba`] with mimic joints) and the plant's IMEX
//! integrators share.
//!
//! `A = L Lᵀ` with `L` lower triangular; [`cholesky_in_place`] overwrites the lower triangle
//! of `A` by `L` (the strict upper triangle is left as it was) and [`cholesky_solve`] then
//! solves `A x = b` by the two triangular substitutions `L y = b`, `Lᵀ x = y`. Neither
//! allocates.
//!
//! ```
//! use fjm_dynamics::linalg::{cholesky_in_place, cholesky_solve, CholeskyError};
//! use nalgebra::DMatrix;
//! let mut a = DMatrix::from_row_slice(2, 2, &[4.0, 2.0, 2.0, 3.0]);
//! cholesky_in_place(&mut a).unwrap();
//! let mut x = [2.0f64, 1.0]; // b
//! cholesky_solve(&a, &mut x);
//! assert!((x[0] - 0.5).abs() < 1e-15 && x[1].abs() < 1e-15);
//! let mut not_spd = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
//! assert_eq!(cholesky_in_place(&mut not_spd), Err(CholeskyError::NotPositiveDefinite { pivot: 1 }));
//! ```

use nalgebra::{DMatrix, RealField};

/// Why [`cholesky_in_place`] refused a matrix: the pivot (the diagonal entry of `L` before
/// its square root) of row `pivot` is not positive, or not finite.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CholeskyError {
    /// A finite pivot `≤ 0`: the matrix is not positive definite.
    #[error("matrix is not positive definite (pivot {pivot} is not positive)")]
    NotPositiveDefinite {
        /// The row of the first bad pivot.
        pivot: usize,
    },
    /// A NaN or infinite pivot: the matrix has non-finite entries.
    #[error("matrix has non-finite entries (pivot {pivot} is not finite)")]
    NotFinite {
        /// The row of the first bad pivot.
        pivot: usize,
    },
}

/// Cholesky factorization `A = L Lᵀ` of a symmetric matrix, in place: the lower triangle of
/// `a` (which is all that is read) becomes `L`; the strict upper triangle is left as it was.
/// Does not allocate.
///
/// # Errors
/// [`CholeskyError`] at the first pivot that is not positive and finite; `a` is then
/// partly overwritten.
///
/// # Panics
/// If `a` is not square.
pub fn cholesky_in_place<T: RealField + Copy>(a: &mut DMatrix<T>) -> Result<(), CholeskyError> {
    let n = a.nrows();
    assert_eq!(a.ncols(), n, "cholesky_in_place: {n} × {} is not square", a.ncols());
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if !d.is_finite() {
            return Err(CholeskyError::NotFinite { pivot: j });
        }
        if d <= T::zero() {
            return Err(CholeskyError::NotPositiveDefinite { pivot: j });
        }
        let l = d.sqrt();
        a[(j, j)] = l;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / l;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place (`x` overwrites `b`) with the factor `L` of
/// [`cholesky_in_place`] (its lower triangle is read). Does not allocate.
///
/// # Panics
/// If `b` is longer than `l` is wide.
pub fn cholesky_solve<T: RealField + Copy>(l: &DMatrix<T>, b: &mut [T]) {
    let n = b.len();
    // L y = b
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    // Lᵀ x = y
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 × 3 SPD system with a known factor and solution: `A = L Lᵀ` for
    /// `L = [[2, 0, 0], [1, 2, 0], [0.5, 0.25, 1]]`, and `A x = b` for `x = [1, −2, 0.5]`.
    #[test]
    fn factor_and_solve_a_known_spd_system() {
        let l_want = DMatrix::<f64>::from_row_slice(3, 3, &[2.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.5, 0.25, 1.0]);
        let a = &l_want * l_want.transpose();
        let mut l = a.clone();
        // A marker in the strict upper triangle: it is neither read nor written.
        l[(0, 2)] = 99.0;
        assert_eq!(cholesky_in_place(&mut l), Ok(()));
        for i in 0..3 {
            for j in 0..=i {
                assert!((l[(i, j)] - l_want[(i, j)]).abs() < 1e-15, "L[{i},{j}] = {}", l[(i, j)]);
            }
        }
        assert_eq!((l[(0, 1)], l[(0, 2)], l[(1, 2)]), (a[(0, 1)], 99.0, a[(1, 2)]));
        let x_want = [1.0f64, -2.0, 0.5];
        let b = &a * nalgebra::DVector::from_column_slice(&x_want);
        let mut x = [b[0], b[1], b[2]];
        cholesky_solve(&l, &mut x);
        for i in 0..3 {
            assert!((x[i] - x_want[i]).abs() < 1e-14, "x[{i}] = {}", x[i]);
        }
    }

    #[test]
    fn a_matrix_that_is_not_spd_is_refused_at_its_pivot() {
        // Indefinite (eigenvalues 3, −1): the second pivot is 1 − 4 < 0.
        let mut indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(cholesky_in_place(&mut indefinite), Err(CholeskyError::NotPositiveDefinite { pivot: 1 }));
        // Semidefinite: a zero pivot is refused too.
        let mut singular = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        assert_eq!(cholesky_in_place(&mut singular), Err(CholeskyError::NotPositiveDefinite { pivot: 1 }));
        let mut negative = DMatrix::from_row_slice(1, 1, &[-1.0]);
        assert_eq!(cholesky_in_place(&mut negative), Err(CholeskyError::NotPositiveDefinite { pivot: 0 }));
        for bad in [f64::NAN, f64::INFINITY] {
            let mut m = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, bad]);
            assert_eq!(cholesky_in_place(&mut m), Err(CholeskyError::NotFinite { pivot: 1 }), "{bad}");
        }
        let e = CholeskyError::NotPositiveDefinite { pivot: 1 };
        assert_eq!(e.to_string(), "matrix is not positive definite (pivot 1 is not positive)");
    }

    #[test]
    fn generic_over_dual_numbers() {
        use num_dual::Dual64;
        // d/dε of the solution of (A + ε I) x = b at ε = 0 is −A⁻¹ x.
        let a = [4.0, 2.0, 2.0, 3.0];
        let mut m = DMatrix::from_fn(2, 2, |i, j| Dual64::new(a[2 * i + j], if i == j { 1.0 } else { 0.0 }));
        cholesky_in_place(&mut m).unwrap();
        let mut x = [Dual64::from_re(2.0), Dual64::from_re(1.0)];
        cholesky_solve(&m, &mut x);
        // x = [0.5, 0]; A⁻¹ x = [3/16, −1/8].
        assert!((x[0].re - 0.5).abs() < 1e-15 && x[1].re.abs() < 1e-15);
        assert!((x[0].eps + 3.0 / 16.0).abs() < 1e-15 && (x[1].eps - 0.125).abs() < 1e-15);
    }
}
