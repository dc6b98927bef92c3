//! The 4n state `x = [x1, x2, x3, x4] = [q, θm, q̇, θ̇m]` (paper (5)) and its link-side
//! scaling `T = diag(I, r, I, r)` (docs/math.md §3).
//!
//! The integrators and controllers keep the state flat (`&[f64]`, 4n long, block after
//! block); this module names the blocks so that code reads `x.thetad[i]` instead of
//! `x[3 * n + i]`:
//!
//! ```
//! use fjm_plant::state::{link_side_scale, Block, StateRef};
//! let x = [0.1, 0.2, 10.0, 20.0, 1.0, 2.0, 100.0, 200.0]; // n = 2
//! let s = StateRef::split(&x, 2);
//! assert_eq!((s.q[1], s.theta[0], s.qd[0], s.thetad[1]), (0.2, 10.0, 1.0, 200.0));
//! assert_eq!(Block::Thetad.index(2, 1), 7);
//! // T x puts the motor blocks on the link side: r θm, r θ̇m.
//! let r = [0.01, 0.02];
//! assert_eq!(link_side_scale(&r, Block::Theta.index(2, 1)), 0.02);
//! assert_eq!(link_side_scale(&r, Block::Qd.index(2, 1)), 1.0);
//! ```

use std::ops::Range;

/// One of the four n-blocks of the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Block {
    /// `x1 = q`, link angles.
    Q = 0,
    /// `x2 = θm`, motor angles (motor side).
    Theta = 1,
    /// `x3 = q̇`, link rates.
    Qd = 2,
    /// `x4 = θ̇m`, motor rates (motor side).
    Thetad = 3,
}

impl Block {
    /// The four blocks in state order.
    pub const ALL: [Block; 4] = [Block::Q, Block::Theta, Block::Qd, Block::Thetad];

    /// Index of the block's first entry in a 4n state.
    #[inline(always)]
    pub const fn offset(self, n: usize) -> usize {
        self as usize * n
    }

    /// Index of joint `i` of this block in a 4n state.
    #[inline(always)]
    pub const fn index(self, n: usize, i: usize) -> usize {
        self as usize * n + i
    }

    /// The block's index range in a 4n state.
    #[inline(always)]
    pub const fn range(self, n: usize) -> Range<usize> {
        self as usize * n..(self as usize + 1) * n
    }

    /// The block holding state index `k` (`k < 4n`).
    ///
    /// # Panics
    /// If `k ≥ 4n` or `n = 0`.
    #[inline(always)]
    pub fn of(k: usize, n: usize) -> Block {
        Block::ALL[k / n]
    }

    /// True for the motor-side blocks `θm`, `θ̇m` (the ones `T` scales by `r`).
    #[inline(always)]
    pub const fn is_motor_side(self) -> bool {
        matches!(self, Block::Theta | Block::Thetad)
    }
}

/// `T_kk` of `T = diag(I, r, I, r)`: `r_i` for a motor-side entry `k` (joint `i = k mod n`), 1
/// otherwise; `n = r.len()`. The one definition of the link-side scaling. Does not allocate.
///
/// # Panics
/// If `k ≥ 4n`.
#[inline(always)]
pub fn link_side_scale(r: &[f64], k: usize) -> f64 {
    let n = r.len();
    if Block::of(k, n).is_motor_side() {
        r[k % n]
    } else {
        1.0
    }
}

/// The diagonal of `T` (4n), from [`link_side_scale`].
pub fn link_side_scales(r: &[f64]) -> Vec<f64> {
    (0..4 * r.len()).map(|k| link_side_scale(r, k)).collect()
}

#[inline(always)]
fn check_len(len: usize, n: usize) {
    assert_eq!(len, 4 * n, "state: expected nx = 4n = {}, got {len}", 4 * n);
}

/// The four blocks of a 4n state, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct StateRef<'a, T = f64> {
    /// `q` (n).
    pub q: &'a [T],
    /// `θm` (n).
    pub theta: &'a [T],
    /// `q̇` (n).
    pub qd: &'a [T],
    /// `θ̇m` (n).
    pub thetad: &'a [T],
}

impl<'a, T> StateRef<'a, T> {
    /// Splits a flat state `x` (4n) into its blocks. Does not allocate.
    ///
    /// # Panics
    /// If `x.len() != 4n`.
    #[inline(always)]
    pub fn split(x: &'a [T], n: usize) -> Self {
        check_len(x.len(), n);
        let (q, rest) = x.split_at(n);
        let (theta, rest) = rest.split_at(n);
        let (qd, thetad) = rest.split_at(n);
        Self { q, theta, qd, thetad }
    }

    /// The block `b`.
    #[inline(always)]
    pub fn block(&self, b: Block) -> &'a [T] {
        match b {
            Block::Q => self.q,
            Block::Theta => self.theta,
            Block::Qd => self.qd,
            Block::Thetad => self.thetad,
        }
    }
}

/// The four blocks of a 4n state (or state derivative), mutably borrowed.
#[derive(Debug)]
pub struct StateMut<'a, T = f64> {
    /// `q` (n), or `q̇` for a derivative.
    pub q: &'a mut [T],
    /// `θm` (n).
    pub theta: &'a mut [T],
    /// `q̇` (n).
    pub qd: &'a mut [T],
    /// `θ̇m` (n).
    pub thetad: &'a mut [T],
}

impl<'a, T> StateMut<'a, T> {
    /// Splits a flat state `x` (4n) into its blocks. Does not allocate.
    ///
    /// # Panics
    /// If `x.len() != 4n`.
    #[inline(always)]
    pub fn split(x: &'a mut [T], n: usize) -> Self {
        check_len(x.len(), n);
        let (q, rest) = x.split_at_mut(n);
        let (theta, rest) = rest.split_at_mut(n);
        let (qd, thetad) = rest.split_at_mut(n);
        Self { q, theta, qd, thetad }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_tile_the_state() {
        let n = 3;
        let x: Vec<usize> = (0..4 * n).collect();
        let s = StateRef::split(&x, n);
        for b in Block::ALL {
            assert_eq!(s.block(b), &x[b.range(n)]);
            for i in 0..n {
                assert_eq!(s.block(b)[i], b.index(n, i));
                assert_eq!(Block::of(b.index(n, i), n), b);
            }
        }
    }

    #[test]
    fn scaling_is_r_on_motor_blocks_only() {
        let r = [0.5, 0.25];
        assert_eq!(link_side_scales(&r), vec![1.0, 1.0, 0.5, 0.25, 1.0, 1.0, 0.5, 0.25]);
    }

    #[test]
    #[should_panic(expected = "expected nx = 4n = 8, got 7")]
    fn wrong_length_panics_with_sizes() {
        StateRef::split(&[0.0; 7], 2);
    }
}
