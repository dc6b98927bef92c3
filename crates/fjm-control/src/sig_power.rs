//! `sig(v)^γ = |v|^γ sign(v)` for a whole vector at once (the RAFSMC's surface term), as
//! `exp(γ ln|v|)` with a branch-free logarithm and exponential that the compiler vectorises.
//!
//! * **ln a**, a normal: `a = 2^e m` with `m ∈ [√½, √2)` (bit manipulation), then
//!   `ln m = 2 atanh s = 2 (s + s³/3 + … + s²³/23)`, `s = (m − 1)/(m + 1)`, `|s| ≤ 0.1716`:
//!   the first omitted term is below 2·10⁻¹⁹ of the sum.
//!   Both polynomials are evaluated by Estrin's scheme (short dependency chains).
//! * **exp y**: `y = k ln 2 + r`, `k = round(y / ln 2)`, `|r| ≤ ½ ln 2`, with ln 2 in two parts
//!   (Cody–Waite: `k · LN2_HI` exact), then the Taylor polynomial of degree 13 of `e^r`
//!   (first omitted term < 4·10⁻¹⁸), scaled by `2^k` built from its bits.
//!
//! Accuracy: the relative error against `f64::powf` is a few ulp (≤ 1·10⁻¹⁵) for |v| of order
//! one, growing with |ln|v|| because `γ ln|v|` is rounded to its own ulp: ≤ 2·10⁻¹³ over the
//! whole range handled here, |v| ∈ [2⁻¹⁰²², 2¹⁰⁰⁰] (tested against `powf` at 1·10⁻¹², on a
//! log-uniform sample of that range, for γ from 0.01 to 0.999). Zero, subnormal, larger, infinite
//! and NaN entries go to `powf` in a second, scalar pass, run only when the first saw one
//! (`sig(0)^γ = 0`).

/// Smallest |v| of the fast path (the smallest normal number).
const MIN_FAST: f64 = f64::MIN_POSITIVE;
/// Largest |v| of the fast path: keeps `2^k` of the result a normal number for every γ < 1.
const MAX_FAST: f64 = 1.0715086071862673e301; // 2^1000

/// Bits of √½: mantissas are reduced to [√½, √2).
const SQRT_HALF_BITS: u64 = 0x3fe6_a09e_667f_3bcd;
const MANT_MASK: u64 = (1 << 52) - 1;
/// 2^52: `from_bits(EXP_MAGIC | j) − 2^52 = j` for an integer 0 ≤ j < 2^52.
const TWO52: f64 = 4_503_599_627_370_496.0;
const EXP_MAGIC: u64 = 0x4330_0000_0000_0000;
/// 1.5 · 2^52: adding it rounds to an integer held in the low mantissa bits.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// ln 2 = LN2_HI + LN2_LO, LN2_HI with its low 21 mantissa bits zero (k · LN2_HI is exact
/// for |k| < 2^21).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const INV_LN2: f64 = std::f64::consts::LOG2_E;

/// ln a for a normal positive finite `a` (no check).
#[inline(always)]
fn ln_normal(a: f64) -> f64 {
    let bits = a.to_bits();
    // bits − bits(√½) + 1024·2^52: its exponent field is e + 1024, its mantissa that of m/√½.
    let shifted = bits.wrapping_sub(SQRT_HALF_BITS).wrapping_add(1 << 62);
    let e = f64::from_bits(EXP_MAGIC | (shifted >> 52)) - TWO52 - 1024.0;
    let m = f64::from_bits((shifted & MANT_MASK) + SQRT_HALF_BITS);
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    // P(z) = Σ_{j=0}^{10} z^j / (2j + 3), by Estrin's scheme (a shallow dependency chain: the
    // loop is latency-bound, not throughput-bound).
    let z2 = z * z;
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let a0 = 1.0 / 3.0 + z * (1.0 / 5.0);
    let a1 = 1.0 / 7.0 + z * (1.0 / 9.0);
    let a2 = 1.0 / 11.0 + z * (1.0 / 13.0);
    let a3 = 1.0 / 15.0 + z * (1.0 / 17.0);
    let a4 = 1.0 / 19.0 + z * (1.0 / 21.0);
    let b0 = a0 + z2 * a1;
    let b1 = a2 + z2 * a3;
    let b2 = a4 + z2 * (1.0 / 23.0);
    let p = (b0 + z4 * b1) + z8 * b2;
    let ln_m = 2.0 * s + 2.0 * s * (z * p);
    e * LN2_HI + (e * LN2_LO + ln_m)
}

/// e^y for y with `2^round(y / ln 2)` a normal number (|y| ≤ 708; no check).
#[inline(always)]
fn exp_normal(y: f64) -> f64 {
    let t = y * INV_LN2 + ROUND_MAGIC;
    let kf = t - ROUND_MAGIC;
    let r = (y - kf * LN2_HI) - kf * LN2_LO;
    // Σ_{j=0}^{13} r^j / j!, by Estrin's scheme.
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let a0 = 1.0 + r;
    let a1 = 0.5 + r * (1.0 / 6.0);
    let a2 = 1.0 / 24.0 + r * (1.0 / 120.0);
    let a3 = 1.0 / 720.0 + r * (1.0 / 5_040.0);
    let a4 = 1.0 / 40_320.0 + r * (1.0 / 362_880.0);
    let a5 = 1.0 / 3_628_800.0 + r * (1.0 / 39_916_800.0);
    let a6 = 1.0 / 479_001_600.0 + r * (1.0 / 6_227_020_800.0);
    let b0 = a0 + r2 * a1;
    let b1 = a2 + r2 * a3;
    let b2 = a4 + r2 * a5;
    let p = (b0 + r4 * b1) + r8 * (b2 + r4 * a6);
    // The low bits of t hold k (two's complement); (k + 1023) << 52 is 2^k.
    let scale = f64::from_bits(t.to_bits().wrapping_add(1023) << 52);
    p * scale
}

/// `out[i] = sig(v[i])^γ = |v[i]|^γ sign(v[i])` for γ ∈ (0, 1) (module docs for the
/// accuracy). Does not allocate.
///
/// # Panics
/// If `out` and `v` differ in length.
pub fn sig_pow(v: &[f64], gamma: f64, out: &mut [f64]) {
    assert_eq!(v.len(), out.len(), "sig_pow: {} inputs, {} outputs", v.len(), out.len());
    if !fast_pass_dispatch(v, gamma, out) {
        return;
    }
    // The rare rest (zero, subnormal, huge, non-finite), exactly.
    for (o, &x) in out.iter_mut().zip(v) {
        let a = x.abs();
        if !(MIN_FAST..=MAX_FAST).contains(&a) {
            *o = if a == 0.0 { 0.0 } else { a.powf(gamma).copysign(x) };
        }
    }
}

/// The branch-free first pass (the compiler vectorises it): every entry through
/// `exp(γ ln|v|)`, entries outside the fast range with a placeholder; true if there was one.
#[inline(always)]
fn fast_pass(v: &[f64], gamma: f64, out: &mut [f64]) -> bool {
    let mut rare = false;
    // Two passes (γ ln|v| into `out`, then the exponential in place): each loop keeps fewer
    // constants live, so the vector registers hold them instead of reloading every iteration.
    for (o, &x) in out.iter_mut().zip(v) {
        let a = x.abs();
        let fast = (MIN_FAST..=MAX_FAST).contains(&a);
        rare |= !fast;
        let a = if fast { a } else { 1.0 };
        *o = gamma * ln_normal(a);
    }
    for (o, &x) in out.iter_mut().zip(v) {
        *o = exp_normal(*o).copysign(x);
    }
    rare
}

/// [`fast_pass`] compiled for AVX2: four lanes instead of the baseline's two. Only the vector
/// width changes; every entry goes through the same IEEE operations in the same order (no FMA
/// contraction, which Rust never does on its own), so the result is bit-identical to the
/// baseline build's (tested).
#[cfg(all(target_arch = "x86_64", not(target_feature = "avx2")))]
#[target_feature(enable = "avx2")]
fn fast_pass_avx2(v: &[f64], gamma: f64, out: &mut [f64]) -> bool {
    fast_pass(v, gamma, out)
}

/// [`fast_pass`] in the widest form this CPU runs: the AVX2 copy when the build does not
/// already assume AVX2 and the CPU has it (std caches the CPUID check), else the build's own.
#[inline]
#[allow(unsafe_code)] // the one call of a `#[target_feature]` function, after its CPUID check
fn fast_pass_dispatch(v: &[f64], gamma: f64, out: &mut [f64]) -> bool {
    #[cfg(all(target_arch = "x86_64", not(target_feature = "avx2")))]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked on the line above), the only requirement
        // of `fast_pass_avx2`.
        return unsafe { fast_pass_avx2(v, gamma, out) };
    }
    fast_pass(v, gamma, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A log-uniform sample of |v| over [2^-1022, 2^1000], both signs (SplitMix64).
    fn sample(count: usize) -> Vec<f64> {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        (0..count)
            .map(|i| {
                state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
                let mut z = state;
                z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
                let u = (z ^ (z >> 31)) as f64 / u64::MAX as f64;
                let v = (2f64).powf(-1022.0 + 2022.0 * u);
                if i % 2 == 0 {
                    v
                } else {
                    -v
                }
            })
            .collect()
    }

    fn rel(a: f64, b: f64) -> f64 {
        if a == b {
            0.0
        } else {
            (a - b).abs() / b.abs()
        }
    }

    #[test]
    fn matches_powf_to_1e_12_over_the_whole_fast_range() {
        let v = sample(20_000);
        let mut out = vec![0.0; v.len()];
        for gamma in [0.01, 0.3, 0.5, 0.7, 0.9, 0.999] {
            sig_pow(&v, gamma, &mut out);
            let worst = v.iter().zip(&out).map(|(&x, &o)| rel(o, x.abs().powf(gamma).copysign(x))).fold(0.0, f64::max);
            assert!(worst <= 1e-12, "γ = {gamma}: worst relative error {worst:e}");
        }
    }

    #[test]
    fn is_a_few_ulp_for_errors_of_order_one() {
        // |v| ∈ [1e-6, 1e2], where controller errors live.
        let v: Vec<f64> = (0..10_000).map(|i| 1e-6 * (1e8f64).powf(i as f64 / 9_999.0)).collect();
        let mut out = vec![0.0; v.len()];
        sig_pow(&v, 0.7, &mut out);
        let worst = v.iter().zip(&out).map(|(&x, &o)| rel(o, x.powf(0.7))).fold(0.0, f64::max);
        assert!(worst <= 2e-15, "worst relative error {worst:e}");
    }

    #[test]
    fn ln2_splits_exactly() {
        assert_eq!(LN2_HI.to_bits() & ((1 << 21) - 1), 0);
        assert_eq!(LN2_HI + LN2_LO, std::f64::consts::LN_2);
        assert!((LN2_LO - 1.9082149292705877e-10).abs() < 1e-25);
    }

    #[test]
    fn kernels_agree_with_std() {
        for &a in &[
            f64::MIN_POSITIVE,
            1e-300,
            1e-10,
            0.5,
            std::f64::consts::FRAC_1_SQRT_2,
            0.70709,
            1.0,
            1.0 + 1e-15,
            std::f64::consts::SQRT_2,
            1.4143,
            2.0,
            10.0,
            1e300,
        ] {
            let (l, ls) = (ln_normal(a), a.ln());
            assert!((l - ls).abs() <= 4.0 * f64::EPSILON * ls.abs().max(1e-300) || l == ls, "ln({a:e}) = {l:e}, std {ls:e}");
        }
        assert_eq!(ln_normal(1.0), 0.0);
        for &y in &[-708.0, -300.0, -1.0, -1e-10, 0.0, 1e-12, 0.3465, 0.5, 1.0, 50.0, 700.0] {
            let (e, es) = (exp_normal(y), y.exp());
            assert!(rel(e, es) <= 4.0 * f64::EPSILON, "exp({y:e}) = {e:e}, std {es:e}");
        }
    }

    #[test]
    fn special_values_take_the_exact_path() {
        let v = [0.0, -0.0, 5e-324, -1e-310, 1e302, -f64::INFINITY, f64::NAN, 1.0, -1.0, 8.0];
        let mut out = [0.0; 10];
        sig_pow(&v, 0.5, &mut out);
        assert_eq!(out[0], 0.0);
        assert_eq!(out[1], 0.0);
        assert_eq!(out[2], (5e-324f64).powf(0.5));
        assert_eq!(out[3], -(1e-310f64).powf(0.5));
        assert_eq!(out[4], (1e302f64).powf(0.5));
        assert_eq!(out[5], -f64::INFINITY);
        assert!(out[6].is_nan());
        assert_eq!(&out[7..], &[1.0, -1.0, 8f64.sqrt()]);
    }

    #[test]
    fn the_dispatched_pass_is_bit_identical_to_the_baseline_pass() {
        // Lengths 0..=37 cover every remainder of 2-, 4- and 8-lane loops; the values span the
        // fast range and include entries that need the exact pass. The test profile (workspace
        // opt-level 1) vectorises neither copy, so there this checks the dispatch and the
        // kernel; `cargo test --release -p fjm-control --lib sig_power` checks the vector code.
        #[cfg(all(target_arch = "x86_64", not(target_feature = "avx2")))]
        eprintln!("dispatched pass: {}", if std::arch::is_x86_feature_detected!("avx2") { "AVX2" } else { "baseline (no AVX2 here)" });
        let mut v = sample(37);
        v[5] = 0.0;
        v[11] = f64::NAN;
        for len in 0..=v.len() {
            for gamma in [0.05, 0.5, 0.7, 0.95] {
                let (mut base, mut wide) = (vec![0.0; len], vec![0.0; len]);
                let rare_base = fast_pass(&v[..len], gamma, &mut base);
                let rare_wide = fast_pass_dispatch(&v[..len], gamma, &mut wide);
                assert_eq!(rare_base, rare_wide, "len {len}");
                for (i, (b, w)) in base.iter().zip(&wide).enumerate() {
                    assert_eq!(b.to_bits(), w.to_bits(), "len {len}, γ {gamma}, entry {i}: {b:e} vs {w:e}");
                }
            }
        }
    }
}
