//! The coordinates in which the RAFSMC forms its surface, norms and fractional powers
//! (docs/controller.md, docs/paper-reproduction.md).
//!
//! fjm's state is `x = [q, θm, q̇, θ̇m]` (4n). The paper writes its single-link example on
//! `[α, θm, α̇, θ̇m]` with `α = q − θm` (55). `C x̂`, `‖C‖`, `h = ‖x̂‖`, `sig(x̂)^γ` and `‖x‖` are not
//! coordinate-free, so the same controller gives other numbers in the other coordinates:
//! [`Coordinates::Paper`] forms all of them on
//!
//! ```text
//! P e = [e_q − e_θ, e_θ, ė_q − ė_θ, ė_θ]   (per joint; e = T x̂, T = 1 without consistent units)
//! ```
//!
//! with the surface expressed there, `C_P = C P⁻¹` (the same linear surface, so the designed
//! zero-dynamics poles and C T B are unchanged; an explicit C is read as `C_P`).

use fjm_plant::Block;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// The coordinates of the RAFSMC's error (scenario key `coordinates`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Coordinates {
    /// fjm's `[q, θm, q̇, θ̇m]` (default).
    #[default]
    Fjm,
    /// The paper's (55) `[α, θm, α̇, θ̇m]`, `α = q − θm` per joint.
    Paper,
}

impl Coordinates {
    /// Maps a 4n vector in fjm's order to these coordinates, in place (`v = P v` for
    /// [`Coordinates::Paper`], nothing for [`Coordinates::Fjm`]). Does not allocate.
    #[inline]
    pub fn map_in_place(self, n: usize, v: &mut [f64]) {
        if self == Coordinates::Paper {
            for i in 0..n {
                v[Block::Q.index(n, i)] -= v[Block::Theta.index(n, i)];
                v[Block::Qd.index(n, i)] -= v[Block::Thetad.index(n, i)];
            }
        }
    }

    /// `‖P (scale ∘ v)‖₂` of a 4n vector in fjm's order. Does not allocate.
    pub fn norm(self, n: usize, scale: &[f64], v: &[f64]) -> f64 {
        let mut sum = 0.0;
        for i in 0..n {
            for (link, motor) in [(Block::Q.index(n, i), Block::Theta.index(n, i)), (Block::Qd.index(n, i), Block::Thetad.index(n, i))] {
                let (a, m) = (scale[link] * v[link], scale[motor] * v[motor]);
                let a = if self == Coordinates::Paper { a - m } else { a };
                sum += a * a + m * m;
            }
        }
        sum.sqrt()
    }

    /// A surface matrix acting on fjm's order, rewritten to act on these coordinates:
    /// `C_P = C P⁻¹` (the θm columns gain the q columns: `c_θ + c_q`).
    pub fn surface_from_fjm(self, n: usize, c: &DMatrix<f64>) -> DMatrix<f64> {
        let mut out = c.clone();
        if self == Coordinates::Paper {
            for (link, motor) in [(Block::Q.offset(n), Block::Theta.offset(n)), (Block::Qd.offset(n), Block::Thetad.offset(n))] {
                for j in 0..n {
                    let col = c.column(link + j) + c.column(motor + j);
                    out.set_column(motor + j, &col);
                }
            }
        }
        out
    }

    /// The inverse of [`Coordinates::surface_from_fjm`]: `C = C_P P`.
    pub fn surface_to_fjm(self, n: usize, c: &DMatrix<f64>) -> DMatrix<f64> {
        let mut out = c.clone();
        if self == Coordinates::Paper {
            for (link, motor) in [(Block::Q.offset(n), Block::Theta.offset(n)), (Block::Qd.offset(n), Block::Thetad.offset(n))] {
                for j in 0..n {
                    let col = c.column(motor + j) - c.column(link + j);
                    out.set_column(motor + j, &col);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surface_round_trip_and_same_linear_surface() {
        let n = 2;
        let c = DMatrix::from_fn(n, 4 * n, |i, j| (1 + i * 7 + j * 3) as f64 * if j % 3 == 0 { -1.0 } else { 1.0 });
        let cp = Coordinates::Paper.surface_from_fjm(n, &c);
        assert_eq!(Coordinates::Paper.surface_to_fjm(n, &cp), c);
        let e = [0.3, -1.2, 0.7, 2.0, -0.4, 0.9, 1.1, -0.6];
        let mut pe = e;
        Coordinates::Paper.map_in_place(n, &mut pe);
        assert_eq!(pe, [0.3 - 0.7, -1.2 - 2.0, 0.7, 2.0, -0.4 - 1.1, 0.9 + 0.6, 1.1, -0.6]);
        let s_fjm = &c * nalgebra::DVector::from_column_slice(&e);
        let s_paper = &cp * nalgebra::DVector::from_column_slice(&pe);
        assert!((s_fjm - s_paper).norm() < 1e-12);
        let ones = [1.0; 8];
        let norm = pe.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((Coordinates::Paper.norm(n, &ones, &e) - norm).abs() < 1e-14);
        assert!((Coordinates::Fjm.norm(n, &ones, &e) - e.iter().map(|v| v * v).sum::<f64>().sqrt()).abs() < 1e-14);
        assert_eq!(Coordinates::Fjm.surface_from_fjm(n, &c), c);
    }
}
