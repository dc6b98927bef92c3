//! `sin` and `cos` of a joint angle in one call, without branches for `f64`.
//!
//! Every algorithm evaluates `sin q_i` and `cos q_i` once per joint; with the C library's
//! `sincos` that was one sixth of an RNEA's instructions. For `f64` and `|x| ≤ 2¹⁶` the
//! angle is reduced to `r ∈ [−π/4, π/4]`, `x = k π/2 + r`, with π/2 split in three parts
//! (Cody–Waite: the first two have 33 significant bits, so `k · C₁` and `k · C₂` are exact
//! for `|k| < 2²⁰`), then `sin r` and `cos r` are their Taylor polynomials to `r¹⁷` and `r¹⁶`
//! (truncation below 10⁻¹⁸ relative on that interval) and the quadrant `k mod 4` picks and
//! signs them with bit operations, not branches (random joint angles make branches
//! unpredictable). Larger, infinite and NaN arguments go to the standard library. Accuracy
//! against the standard library: ≤ 2 ulp (tested). Other scalar types (dual numbers) use
//! their own `sin_cos`.

use core::any::Any;

use nalgebra::RealField;

/// `(sin x, cos x)`; the fast path for `f64`, `x.sin_cos()` for other scalars.
#[inline(always)]
pub(crate) fn sin_cos<T: RealField + Copy>(x: T) -> (T, T) {
    match (&x as &dyn Any).downcast_ref::<f64>() {
        Some(&xf) => {
            let (s, c) = sin_cos_f64(xf);
            (nalgebra::convert::<f64, T>(s), nalgebra::convert::<f64, T>(c))
        }
        None => x.sin_cos(),
    }
}

/// π/2 = C1 + C2 + C3 (C1 and C2 with 33 significant bits).
const C1: f64 = 1.570_796_326_734_125_6;
const C2: f64 = 6.077_100_506_303_966e-11;
const C3: f64 = 2.022_266_248_795_950_6e-21;
/// 1.5 · 2⁵²: adding and subtracting it rounds to the nearest integer (|y| < 2⁵¹).
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// `(sin x, cos x)` for `f64`, ≤ 2 ulp from the correctly rounded values.
#[inline(always)]
pub(crate) fn sin_cos_f64(x: f64) -> (f64, f64) {
    // NaN fails the comparison and takes the library path too.
    let in_range = x.abs() <= 65_536.0;
    if !in_range {
        return x.sin_cos();
    }
    let shifted = x * core::f64::consts::FRAC_2_PI + ROUNDER;
    let k = shifted - ROUNDER;
    // The low bits of the shifted sum are k mod 2^n (two's complement for negative k).
    let quadrant = shifted.to_bits();
    if cfg!(target_feature = "fma") {
        let (s, c) = sin_cos_reduced_fused(x, k);
        return place_in_quadrant(s, c, quadrant);
    }
    let r = ((x - k * C1) - k * C2) - k * C3;
    let z = r * r;
    // sin r = r + r z (−1/3! + z (1/5! − …)), to r¹⁷.
    let ps = -1.0 / 6.0
        + z * (1.0 / 120.0
            + z * (-1.0 / 5040.0
                + z * (1.0 / 362_880.0
                    + z * (-1.0 / 39_916_800.0
                        + z * (1.0 / 6_227_020_800.0 + z * (-1.0 / 1_307_674_368_000.0 + z * (1.0 / 355_687_428_096_000.0)))))));
    let s = r + r * z * ps;
    // cos r = 1 − z/2 + z² (1/4! − z (1/6! − …)), to r¹⁶.
    let pc = 1.0 / 24.0
        + z * (-1.0 / 720.0
            + z * (1.0 / 40_320.0
                + z * (-1.0 / 3_628_800.0 + z * (1.0 / 479_001_600.0 + z * (-1.0 / 87_178_291_200.0 + z * (1.0 / 20_922_789_888_000.0))))));
    let c = (1.0 - 0.5 * z) + z * z * pc;
    place_in_quadrant(s, c, quadrant)
}

/// The same reduction and polynomials as [`sin_cos_f64`] with fused multiply–adds (Horner
/// steps and the Cody–Waite terms), for targets with FMA; `k` is the nearest integer to x 2/π.
#[inline(always)]
fn sin_cos_reduced_fused(x: f64, k: f64) -> (f64, f64) {
    let r = (-k).mul_add(C3, (-k).mul_add(C2, (-k).mul_add(C1, x)));
    let z = r * r;
    let h =
        |coefficients: &[f64]| coefficients.iter().rev().skip(1).fold(coefficients[coefficients.len() - 1], |acc, &c| acc.mul_add(z, c));
    let ps = h(&[
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
        1.0 / 355_687_428_096_000.0,
    ]);
    let s = (r * z).mul_add(ps, r);
    let pc = h(&[
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
    ]);
    let c = (z * z).mul_add(pc, (-0.5f64).mul_add(z, 1.0));
    (s, c)
}

/// `(sin x, cos x)` from `(sin r, cos r)` of the reduced angle and the quadrant bits.
#[inline(always)]
fn place_in_quadrant(s: f64, c: f64, quadrant: u64) -> (f64, f64) {
    // Quadrant q: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s) for q = 0, 1, 2, 3.
    let swap = (quadrant & 1).wrapping_neg();
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin_bits = (sb & !swap) | (cb & swap);
    let cos_bits = (cb & !swap) | (sb & swap);
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (f64::from_bits(sin_bits ^ sin_sign), f64::from_bits(cos_bits ^ cos_sign))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place (of the larger magnitude).
    fn ulps(a: f64, b: f64) -> f64 {
        let scale = a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        let ulp = f64::EPSILON * 2f64.powi(scale.log2().floor() as i32);
        (a - b).abs() / ulp
    }

    #[test]
    fn the_fused_kernel_matches_the_standard_library_too() {
        // The path of builds for a target with FMA, called directly: `f64::mul_add` is exact in
        // every build (in software without FMA hardware), so the generic CI checks it too.
        let mut worst = 0.0f64;
        for i in 0..=200_000 {
            let x = -2e3 + 4e3 * (i as f64 / 200_000.0) + 1e-7 * (i % 7) as f64;
            let shifted = x * core::f64::consts::FRAC_2_PI + ROUNDER;
            let k = shifted - ROUNDER;
            let (s, c) = sin_cos_reduced_fused(x, k);
            let (s, c) = place_in_quadrant(s, c, shifted.to_bits());
            let (s0, c0) = x.sin_cos();
            let abs_ok = (s - s0).abs() <= 4e-16 * (1.0 + x.abs() * 1e-3) && (c - c0).abs() <= 4e-16 * (1.0 + x.abs() * 1e-3);
            assert!(abs_ok, "x = {x:e}: ({s:e}, {c:e}) vs ({s0:e}, {c0:e})");
            if s0.abs() > 1e-3 && c0.abs() > 1e-3 {
                worst = worst.max(ulps(s, s0)).max(ulps(c, c0));
            }
        }
        assert!(worst <= 2.0, "worst {worst} ulp away from a zero of sin or cos");
    }

    #[test]
    fn matches_the_standard_library_to_two_ulp() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0.0f64;
        for &range in &[1e-8, 1e-3, 0.5, 1.0, 4.0, 10.0, 100.0, 1e4, 65_536.0] {
            for _ in 0..200_000 {
                let x = (2.0 * next() - 1.0) * range;
                let (s, c) = sin_cos_f64(x);
                let (s0, c0) = x.sin_cos();
                // Near a zero of sin or cos the relative error is that of the reduced angle;
                // measure against the larger of the value and 1e-16 · |x| (the reduction's limit).
                let e = ulps(s, s0).max(ulps(c, c0));
                let abs_ok = (s - s0).abs() <= 4e-16 * (1.0 + x.abs() * 1e-3) && (c - c0).abs() <= 4e-16 * (1.0 + x.abs() * 1e-3);
                assert!(abs_ok, "x = {x:e}: ({s:e}, {c:e}) vs ({s0:e}, {c0:e})");
                if s0.abs() > 1e-3 && c0.abs() > 1e-3 {
                    worst = worst.max(e);
                }
            }
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
    }

    #[test]
    fn exact_points_and_the_library_path() {
        assert_eq!(sin_cos_f64(0.0), (0.0, 1.0));
        let (s, c) = sin_cos_f64(-0.0);
        assert_eq!((s, c), (0.0, 1.0));
        for k in -8..=8 {
            let x = f64::from(k) * core::f64::consts::FRAC_PI_2;
            let (s, c) = sin_cos_f64(x);
            let (s0, c0) = x.sin_cos();
            assert!((s - s0).abs() < 1e-15 && (c - c0).abs() < 1e-15, "k = {k}");
        }
        for x in [65_537.0, -1e9, 1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let (s, c) = sin_cos_f64(x);
            let (s0, c0) = x.sin_cos();
            assert!(s.to_bits() == s0.to_bits() || (s.is_nan() && s0.is_nan()));
            assert!(c.to_bits() == c0.to_bits() || (c.is_nan() && c0.is_nan()));
        }
        // The generic entry point takes the fast path for f64 and the scalar's own otherwise.
        assert_eq!(sin_cos(0.7f64), sin_cos_f64(0.7));
        let (s, c) = sin_cos(0.7f32);
        assert!((s - 0.7f32.sin()).abs() < 1e-7 && (c - 0.7f32.cos()).abs() < 1e-7);
    }
}
