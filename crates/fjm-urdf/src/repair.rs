//! Opt-in repair of physically impossible inertia tensors ([`crate::LoadOptions::repair_inertia`]).
//!
//! A rotational inertia about the centre of mass is physically consistent when its principal
//! moments λ₁, λ₂, λ₃ are positive and each is at most the sum of the other two (the triangle
//! inequality: λ₃ ≤ λ₁ + λ₂ says that the mass distribution has a non-negative second moment
//! along every axis). Vendor files carry tensors that break this (rounded or hand-edited
//! values, placeholder diagonals). The strict loader refuses them; [`repair_inertia`] replaces
//! such a tensor as follows, keeping its principal axes:
//!
//! 1. eigen-decompose `I = R diag(λ) Rᵀ` (the tensor symmetrised first);
//! 2. raise every moment below `ε = 1e-6 · max |λ|` to `ε` (positive definite);
//! 3. if the largest moment still exceeds the sum of the other two by `d > 0`, lower it by
//!    `d/3` and raise the other two by `d/3` each: the Euclidean projection of λ onto the
//!    plane λ_max = λ_a + λ_b, i.e. the nearest tensor in the Frobenius norm with the same
//!    principal axes (and, the set being invariant under rotations, the nearest of all
//!    consistent tensors when step 2 changed nothing);
//! 4. reconstruct `R diag(λ') Rᵀ`.
//!
//! A tensor that the model builder accepts ([`fjm_dynamics::LinkInertia::check_tensor`], a
//! relative tolerance of 1e-9) is left bit-identical, so the repair is idempotent. Mass and
//! centre of mass are never changed.

use std::fmt;

use fjm_dynamics::LinkInertia;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// One replaced tensor: the link and its principal moments before and after.
#[derive(Clone, Debug, PartialEq)]
pub struct InertiaRepair {
    /// The link.
    pub link: String,
    /// Why the tensor was refused (the model builder's reason).
    pub reason: String,
    /// Principal moments before (kg·m², ascending).
    pub old_moments: [f64; 3],
    /// Principal moments after (kg·m², in the order of `old_moments`' axes).
    pub new_moments: [f64; 3],
}

impl fmt::Display for InertiaRepair {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c] = self.old_moments;
        let [x, y, z] = self.new_moments;
        write!(
            f,
            "link `{}`: physically impossible inertia replaced (--repair-inertia): principal moments \
             {a:.6e}, {b:.6e}, {c:.6e} -> {x:.6e}, {y:.6e}, {z:.6e} kg m^2",
            self.link
        )
    }
}

/// Replaces `li.inertia` by the nearest physically consistent tensor (module docs) when the
/// model builder would refuse it; returns what changed, or `None` (and leaves `li` untouched)
/// when the tensor is accepted as it is.
pub fn repair_inertia(link: &str, li: &mut LinkInertia) -> Option<InertiaRepair> {
    let reason = match li.check_tensor(link) {
        Ok(()) => return None,
        Err(e) => e.to_string(),
    };
    if !li.inertia.iter().all(|x| x.is_finite()) {
        return None;
    }
    let (projected, old, new) = nearest_consistent(&li.inertia);
    li.inertia = projected;
    Some(InertiaRepair { link: link.to_string(), reason, old_moments: old, new_moments: new })
}

/// Steps 1–4 of the module docs, unconditionally: the projected tensor and the principal
/// moments before (ascending) and after (same axes).
pub fn nearest_consistent(i: &Matrix3<f64>) -> (Matrix3<f64>, [f64; 3], [f64; 3]) {
    let sym = (i + i.transpose()) * 0.5;
    let eig = SymmetricEigen::new(sym);
    // Ascending order, axes permuted with the moments.
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let lam = Vector3::new(eig.eigenvalues[order[0]], eig.eigenvalues[order[1]], eig.eigenvalues[order[2]]);
    let axes =
        Matrix3::from_columns(&[eig.eigenvectors.column(order[0]), eig.eigenvectors.column(order[1]), eig.eigenvectors.column(order[2])]);
    let old = [lam[0], lam[1], lam[2]];
    let new = project_moments(old);
    let projected = axes * Matrix3::from_diagonal(&Vector3::from(new)) * axes.transpose();
    (projected, old, new)
}

/// Steps 2–3 on ascending principal moments.
fn project_moments(l: [f64; 3]) -> [f64; 3] {
    let scale = l.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let floor = 1e-6 * scale;
    let mut n = l.map(|x| x.max(floor));
    // The largest is the last (clamping keeps the order).
    let d = n[2] - (n[0] + n[1]);
    if d > 0.0 {
        n[0] += d / 3.0;
        n[1] += d / 3.0;
        n[2] -= d / 3.0;
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use fjm_dynamics::spatial::rpy;

    fn li(i: Matrix3<f64>) -> LinkInertia {
        LinkInertia { mass: 1.0, com: Vector3::zeros(), inertia: i }
    }

    fn moments(i: &Matrix3<f64>) -> [f64; 3] {
        let mut e: Vec<f64> = SymmetricEigen::new(*i).eigenvalues.iter().copied().collect();
        e.sort_by(f64::total_cmp);
        [e[0], e[1], e[2]]
    }

    fn rotated(d: [f64; 3]) -> Matrix3<f64> {
        let r = rpy(0.3, -0.7, 1.1);
        r * Matrix3::from_diagonal(&Vector3::from(d)) * r.transpose()
    }

    #[test]
    fn triangle_violation_is_projected_onto_the_boundary() {
        // Allegro-like: λ3 = 5 > 1 + 2.
        let mut a = li(rotated([1e-4, 2e-4, 5e-4]));
        assert!(a.check_tensor("l").is_err());
        let r = repair_inertia("l", &mut a).expect("repaired");
        assert!(a.check_tensor("l").is_ok(), "{:?}", a.check_tensor("l"));
        let m = moments(&a.inertia);
        assert!(m.iter().all(|&x| x > 0.0));
        for k in 0..3 {
            assert!(m[k] <= m[(k + 1) % 3] + m[(k + 2) % 3] + 1e-15, "{m:?}");
        }
        // d = 2e-4 moved by d/3 each: (1.667, 2.667, 4.333)e-4, on the boundary.
        let want = [1e-4 + 2e-4 / 3.0, 2e-4 + 2e-4 / 3.0, 5e-4 - 2e-4 / 3.0];
        for k in 0..3 {
            assert!((r.new_moments[k] - want[k]).abs() < 1e-15, "{:?}", r.new_moments);
            assert!((m[k] - want[k]).abs() < 1e-15, "{m:?}");
        }
        assert!((r.old_moments[2] - 5e-4).abs() < 1e-15);
        // The principal axes are kept: the change commutes with the original tensor.
        let orig = rotated([1e-4, 2e-4, 5e-4]);
        assert!((a.inertia * orig - orig * a.inertia).abs().max() < 1e-20);
        assert!(r.to_string().contains("link `l`") && r.to_string().contains("->"));
    }

    #[test]
    fn indefinite_tensor_becomes_positive_definite() {
        let mut a = li(rotated([-1e-3, 2e-3, 2.5e-3]));
        let r = repair_inertia("neg", &mut a).expect("repaired");
        assert!(a.check_tensor("neg").is_ok());
        assert!(moments(&a.inertia).iter().all(|&x| x > 0.0));
        assert!(r.old_moments[0] < 0.0 && r.new_moments[0] > 0.0);
    }

    #[test]
    fn consistent_tensors_stay_bit_identical() {
        for i in [rotated([1e-3, 2e-3, 2.5e-3]), Matrix3::zeros(), rotated([0.0, 1e-3, 1e-3]), Matrix3::identity() * 1e-35] {
            let mut a = li(i);
            assert!(repair_inertia("ok", &mut a).is_none());
            assert_eq!(a.inertia, i, "bit-identical");
        }
    }

    #[test]
    fn repair_is_idempotent() {
        for d in [[1e-4, 2e-4, 5e-4], [-1e-3, 2e-3, 2.5e-3], [0.0, 0.0, 1.0], [1e-6, 1e-6, 1e-6]] {
            let mut a = li(rotated(d));
            let first = repair_inertia("x", &mut a);
            let once = a.inertia;
            assert!(repair_inertia("x", &mut a).is_none(), "{d:?}: second repair changed something");
            assert_eq!(a.inertia, once);
            if d == [1e-6, 1e-6, 1e-6] {
                assert!(first.is_none());
            }
        }
    }

    #[test]
    fn rank_one_dummy_tensor_is_repaired() {
        // ANYmal's dummy `base`: every entry 1e-6, eigenvalues (0, 0, 3e-6).
        let mut a = li(Matrix3::from_element(1e-6));
        let r = repair_inertia("base", &mut a).expect("repaired");
        assert!(a.check_tensor("base").is_ok());
        let [x, y, z] = r.new_moments;
        assert!(x > 0.0 && y > 0.0 && z <= x + y + 1e-18);
    }
}
