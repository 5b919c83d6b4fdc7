//! Correctly rounded `f32` parsing, fast for the plain decimals mesh files are made of.
//!
//! `[-+]digits[.digits]` with at most 19 significant digits is read as an integer mantissa `m` and
//! a count `k` of fraction digits. When `m < 2^53` and `k ≤ 22`, both `m` and `10^k` are exact in
//! `f64`, so `m / 10^k` is the correctly rounded `f64` (Clinger's fast path). Rounding that to
//! `f32` is correct too unless the `f64` landed exactly on the midpoint between two `f32`s, which
//! the low bits show; then, and for every other form (exponents, `inf`, `nan`, long mantissas), the
//! general parser of `fast-float2` decides.

const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// Parses a number at the start of `s`; returns it and how many bytes it used.
#[inline]
pub(crate) fn parse_f32(s: &[u8]) -> Option<(f32, usize)> {
    if let Some(r) = fast_path(s) {
        return Some(r);
    }
    fast_float2::parse_partial::<f32, _>(s).ok()
}

/// The fast path alone: `None` where the general parser is needed.
#[inline]
pub(crate) fn fast_path(s: &[u8]) -> Option<(f32, usize)> {
    let mut i = 0;
    let negative = match s.first() {
        Some(b'-') => {
            i = 1;
            true
        }
        Some(b'+') => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut m: u64 = 0;
    let mut digits = 0u32;
    let start = i;
    i = accumulate_digits(s, i, &mut m, &mut digits);
    let int_digits = i - start;
    let mut frac = 0usize;
    if s.get(i) == Some(&b'.') {
        i += 1;
        let fs = i;
        i = accumulate_digits(s, i, &mut m, &mut digits);
        frac = i - fs;
    }
    if int_digits + frac == 0 || digits > 19 || frac > 22 || m >= 1 << 53 {
        return None;
    }
    if matches!(s.get(i), Some(b'e' | b'E')) {
        return None;
    }
    let value = m as f64 / POW10[frac];
    let bits = value.to_bits();
    // Exactly halfway between two f32s (29 low bits are 1 followed by zeros): let the exact parser decide.
    if bits & ((1 << 29) - 1) == 1 << 28 || (value != 0.0 && !(1e-37..1e38).contains(&value)) {
        return None;
    }
    let v = value as f32;
    Some((if negative { -v } else { v }, i))
}

/// Adds the decimal digits at `s[i..]` to the mantissa `m` (wrapping: the caller checks the digit
/// count), counting them; returns where they end.
#[inline(always)]
fn accumulate_digits(s: &[u8], mut i: usize, m: &mut u64, digits: &mut u32) -> usize {
    while let Some(&b) = s.get(i) {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        *m = m.wrapping_mul(10).wrapping_add(u64::from(d));
        *digits += 1;
        i += 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(s: &str) {
        let exact: f32 = s.parse().unwrap();
        let (got, used) = parse_f32(s.as_bytes()).unwrap();
        assert_eq!(used, s.len(), "{s}");
        assert_eq!(got.to_bits(), exact.to_bits(), "{s}: {got} vs {exact}");
    }

    #[test]
    fn plain_decimals_round_like_std() {
        for s in [
            "0",
            "-0",
            "1",
            "+1",
            "2.",
            "0.5",
            "-12.345678",
            "39.0304642",
            "0.000001",
            "123456789.123456789",
            "1e2",
            "-3.1e-2",
            "16777217",
            "16777219",
            "0.1",
            "3.4028235e38",
            "1.17549435e-38",
        ] {
            check(s);
        }
        // Pseudo-random decimals with up to 17 digits around typical model sizes.
        let mut x: u64 = 0x2545F4914F6CDD1D;
        for _ in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let digits = (x % 17 + 1) as usize;
            let point = (x >> 8) as usize % (digits + 1);
            let mantissa = format!("{:0width$}", (x >> 12) % 10u64.pow(digits as u32), width = digits);
            let s = format!("{}{}.{}", if x & 1 == 1 { "-" } else { "" }, &mantissa[..point], &mantissa[point..]);
            check(&s);
        }
    }

    #[test]
    fn halfway_values_are_exact() {
        // 1 + 2^-24 is halfway between two f32s; the decimal is exact in f64.
        check("1.000000059604644775390625");
        check("1.0000000596046448");
        check("1.0000000596046447");
    }

    #[test]
    fn other_forms_go_to_the_general_parser() {
        assert!(parse_f32(b"inf").unwrap().0.is_infinite());
        assert!(parse_f32(b"NaN").unwrap().0.is_nan());
        assert_eq!(parse_f32(b"3.1+e2").unwrap(), (3.1, 3), "stops before the malformed exponent");
        assert!(parse_f32(b"x").is_none());
        assert!(parse_f32(b".").is_none());
        assert!(parse_f32(b"-").is_none());
    }
}
