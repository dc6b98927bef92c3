//! Numbers for `trajectory.csv`: the shortest text that reads back to the same `f64`, laid
//! out as std's `{}` / `{:e}` ([`fmt_f64`], [`push_f64`]; [`fmt_f64_std`] is the std route
//! they are tested against).

/// A number for CSV: the shortest text that reads back to the same `f64`, in scientific
/// notation outside [1e-4, 1e6).
pub fn fmt_f64(v: f64) -> String {
    let mut out = Vec::with_capacity(25);
    push_f64(&mut out, v);
    String::from_utf8(out).unwrap_or_default()
}

/// What [`fmt_f64`] writes, through `std::fmt` (`{}` in [1e-4, 1e6), else `{:e}`): the same
/// layout and number of digits; where two texts of that length read back to the same `f64`
/// (17 digits, or a tie), the last digit may differ.
pub fn fmt_f64_std(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Appends [`fmt_f64`]'s text of `v` to `out`, without `std::fmt`: the shortest round-trip
/// digits come from `zmij` (as many as std's `{}` and `{:e}` print), laid out as std does
/// (plain decimal in [1e-4, 1e6), else `d.ddde-x`, no `+`; [`fmt_f64_std`]). Zero and
/// non-finite values go through std. Does not allocate once `out` has room.
pub fn push_f64(out: &mut Vec<u8>, v: f64) {
    if v == 0.0 || !v.is_finite() {
        use std::io::Write as _;
        let _ = write!(out, "{v}");
        return;
    }
    let mut buf = zmij::Buffer::new();
    let text = buf.format_finite(v).as_bytes();
    // Fast path: in std's plain range zmij writes plain decimals too, the same text as std's
    // except a trailing ".0" on whole numbers ("100.0" for std's "100").
    if (1e-4..1e6).contains(&v.abs()) && !text.contains(&b'e') {
        out.extend_from_slice(text.strip_suffix(b".0").unwrap_or(text));
        return;
    }
    // text = [-] I [. F] [e [±] X]: the digits I F (leading zeros dropped) are d, and
    // v = ±d · 10^(X − |F|).
    let start = usize::from(text[0] == b'-');
    let body = &text[start..];
    let (mant, exp) = match body.iter().position(|&b| b == b'e') {
        Some(i) => (&body[..i], parse_exp(&body[i + 1..])),
        None => (body, 0),
    };
    let (int, frac) = match mant.iter().position(|&b| b == b'.') {
        Some(i) => (&mant[..i], &mant[i + 1..]),
        None => (mant, &mant[mant.len()..]),
    };
    // zmij writes at most 23 digits (plain from 1e-5 to 1e16: up to five leading zeros).
    let mut all = [0u8; 32];
    all[..int.len()].copy_from_slice(int);
    all[int.len()..int.len() + frac.len()].copy_from_slice(frac);
    let total = int.len() + frac.len();
    let lead = all[..total].iter().position(|&b| b != b'0').unwrap_or(total - 1);
    let d = &all[lead..total];
    let mut nd = d.len();
    let frac = frac.len() as i32;
    // Trailing zeros of d go into the power of ten.
    let mut p = exp - frac;
    while nd > 1 && d[nd - 1] == b'0' {
        nd -= 1;
        p += 1;
    }
    let d = &d[..nd];
    // The scientific exponent; the text has at most 1 + 17 + 2 + 3 (plain) or 1 + 17 + 1 + 1
    // + 4 (scientific) bytes.
    let x = p + nd as i32 - 1;
    let mut o = [0u8; 32];
    let mut k = 0;
    let mut put = |bytes: &[u8]| {
        o[k..k + bytes.len()].copy_from_slice(bytes);
        k += bytes.len();
    };
    if start == 1 {
        put(b"-");
    }
    if (1e-4..1e6).contains(&v.abs()) {
        if x >= 0 {
            let int = (x + 1) as usize;
            if nd <= int {
                put(d);
                put(&b"000000"[..int - nd]);
            } else {
                put(&d[..int]);
                put(b".");
                put(&d[int..]);
            }
        } else {
            put(b"0.");
            put(&b"000"[..(-x - 1) as usize]);
            put(d);
        }
    } else {
        put(&d[..1]);
        if nd > 1 {
            put(b".");
            put(&d[1..]);
        }
        put(if x < 0 { b"e-" } else { b"e" });
        let mut e = [0u8; 3];
        let mut j = e.len();
        let mut m = x.unsigned_abs();
        loop {
            j -= 1;
            e[j] = b'0' + (m % 10) as u8;
            m /= 10;
            if m == 0 {
                break;
            }
        }
        put(&e[j..]);
    }
    out.extend_from_slice(&o[..k]);
}

/// The exponent after `e` in zmij's text (`-7`, `+16`, `16`).
fn parse_exp(b: &[u8]) -> i32 {
    let (sign, digits) = match b.split_first() {
        Some((b'-', rest)) => (-1, rest),
        Some((b'+', rest)) => (1, rest),
        _ => (1, b),
    };
    sign * digits.iter().fold(0i32, |acc, &c| acc * 10 + i32::from(c - b'0'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for v in [0.0, 1.0, -0.1, 1e-20, 123456789.0, 3.0e-5, f64::MIN_POSITIVE, 0.1 + 0.2] {
            assert_eq!(fmt_f64(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(fmt_f64(1e-20), "1e-20");
        assert_eq!(fmt_f64(f64::NAN), "NaN");
    }

    /// SplitMix64, for the formatter test.
    fn mix(state: &mut u64) -> u64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    #[test]
    fn push_f64_writes_what_fmt_f64_writes() {
        let mut last_digit = 0;
        let mut check = |v: f64| {
            let (ours, std) = (fmt_f64(v), fmt_f64_std(v));
            if ours != std {
                // Only ever the last digit of as many, and the text still reads back to v.
                let (o, s) = (ours.as_bytes(), std.as_bytes());
                let differ: Vec<usize> = (0..o.len().max(s.len())).filter(|&i| o.get(i) != s.get(i)).collect();
                let end = std.find('e').unwrap_or(std.len());
                assert!(ours.len() == std.len() && differ == [end - 1], "{v:e} (bits {:#x}): {ours} vs std {std}", v.to_bits());
                last_digit += 1;
            }
            assert!(ours.parse::<f64>().unwrap().to_bits() == v.to_bits() || v.is_nan(), "{ours} does not read back to {v:e}");
        };
        let mut specials = vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            0.1 + 0.2,
            1.0 / 3.0,
        ];
        // The layout's edges: 1e-4 and 1e6 and their neighbours, powers of ten, round numbers.
        for k in -330..=310 {
            let p = 10f64.powi(k);
            specials.extend([p, -p, 1.5 * p, 9.999999999999999 * p, 123.0 * p]);
            specials.extend([f64::from_bits(p.to_bits() + 1), f64::from_bits(p.to_bits().saturating_sub(1))]);
        }
        for v in [1e-4f64, 1e6, 0.0001, 999999.9999999999, 100.0, 1e5, 123456.0, 0.5, 2.0] {
            specials.extend([v, -v, f64::from_bits(v.to_bits() + 1), f64::from_bits(v.to_bits() - 1)]);
        }
        for v in specials {
            check(v);
        }
        let mut state = 7u64;
        for i in 0..400_000 {
            let r = mix(&mut state);
            // Every bit pattern; values of a run (|v| in [1e-9, 1e6]); short decimals.
            let v = match i % 3 {
                0 => f64::from_bits(r),
                1 => (r as f64 / u64::MAX as f64 * 50.0 - 30.0).exp2() * if r & 1 == 0 { 1.0 } else { -1.0 },
                _ => (r % 2_000_001) as f64 / 1000.0 - 1000.0,
            };
            check(v);
        }
        assert!(last_digit < 400, "{last_digit} of 400 000 differ from std in their last digit");
    }
}
