//! Exact decimal-seconds parsing to integer microseconds, and the float-to-microseconds rule
//! for JSON formats.
//!
//! **QaRule for text decimals** ([`parse_micros`]): `[+-]digits[.digits]` (a `,` separator only
//! when the caller allows a decimal comma), no exponent. Digits past the sixth decimal must all
//! be `0`; a non-zero one is [`TimeError::TooPrecise`] (the value is not representable exactly,
//! and the readers reject the record rather than round it silently).
//! **QaRule for JSON floats** ([`micros_from_f64`]): the float is written in its shortest
//! round-trip form (what the writing tool most likely wrote) and that text is parsed, rounding
//! half away from zero at the microsecond: JSON floats are binary, so digits past the
//! microsecond are float noise or sub-microsecond precision the pipeline does not keep.

use std::fmt;

/// Largest magnitude accepted, in seconds (about 31,700 years): keeps every product in `i64`.
pub const MAX_SECONDS: i64 = 1_000_000_000_000;

/// Why a decimal did not convert.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeError {
    /// Nothing but whitespace.
    Empty,
    /// Not a decimal number.
    Invalid,
    /// A non-zero digit beyond the sixth decimal.
    TooPrecise,
    /// Beyond ±[`MAX_SECONDS`], or not finite.
    OutOfRange,
}

impl fmt::Display for TimeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TimeError::Empty => "an empty value",
            TimeError::Invalid => "not a decimal number",
            TimeError::TooPrecise => "more precise than a microsecond",
            TimeError::OutOfRange => "out of range",
        })
    }
}

/// How to treat digits beyond the microsecond.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rounding {
    /// Non-zero digits there are an error.
    Exact,
    /// Round half away from zero.
    Nearest,
}

/// Parses decimal seconds exactly into microseconds (see the module doc for the rule).
pub fn parse_micros(text: &[u8], decimal_comma: bool) -> Result<i64, TimeError> {
    parse(text, decimal_comma, Rounding::Exact)
}

/// Converts float seconds from a JSON file to microseconds (see the module doc for the rule).
pub fn micros_from_f64(seconds: f64) -> Result<i64, TimeError> {
    if !seconds.is_finite() || seconds.abs() > MAX_SECONDS as f64 {
        return Err(TimeError::OutOfRange);
    }
    // Rust's `Display` for f64 is the shortest round-trip form and never uses an exponent.
    parse(seconds.to_string().as_bytes(), false, Rounding::Nearest)
}

/// Microseconds as seconds text with up to 6 decimals, trailing zeros removed ("1.5", "-0.000001").
pub fn format_micros(us: i64) -> String {
    let sign = if us < 0 { "-" } else { "" };
    let abs = us.unsigned_abs();
    let (whole, frac) = (abs / 1_000_000, abs % 1_000_000);
    if frac == 0 {
        return format!("{sign}{whole}");
    }
    let digits = format!("{frac:06}");
    format!("{sign}{whole}.{}", digits.trim_end_matches('0'))
}

fn parse(text: &[u8], decimal_comma: bool, rounding: Rounding) -> Result<i64, TimeError> {
    let t = text.trim_ascii();
    if t.is_empty() {
        return Err(TimeError::Empty);
    }
    let (negative, body) = match t[0] {
        b'-' => (true, &t[1..]),
        b'+' => (false, &t[1..]),
        _ => (false, t),
    };
    let sep = body
        .iter()
        .position(|&b| b == b'.' || (decimal_comma && b == b','));
    let (int_part, frac_part) = match sep {
        Some(i) => (&body[..i], &body[i + 1..]),
        None => (body, &body[body.len()..]),
    };
    if int_part.is_empty() && frac_part.is_empty() {
        return Err(TimeError::Invalid);
    }
    let whole = parse_digits(int_part)?;
    let frac = parse_fraction(frac_part, rounding)?;
    let magnitude = whole
        .checked_mul(1_000_000)
        .and_then(|w| w.checked_add(frac))
        .filter(|&m| m <= MAX_SECONDS * 1_000_000)
        .ok_or(TimeError::OutOfRange)?;
    Ok(if negative { -magnitude } else { magnitude })
}

/// The integer part; an empty part (".5") is zero.
fn parse_digits(d: &[u8]) -> Result<i64, TimeError> {
    let mut v: i64 = 0;
    for &b in d {
        if !b.is_ascii_digit() {
            return Err(TimeError::Invalid);
        }
        v = v
            .checked_mul(10)
            .and_then(|v| v.checked_add(i64::from(b - b'0')))
            .filter(|&v| v <= MAX_SECONDS)
            .ok_or(TimeError::OutOfRange)?;
    }
    Ok(v)
}

/// The fractional part as microseconds (0..=1_000_000 after rounding up).
fn parse_fraction(d: &[u8], rounding: Rounding) -> Result<i64, TimeError> {
    if !d.iter().all(u8::is_ascii_digit) {
        return Err(TimeError::Invalid);
    }
    let mut us: i64 = 0;
    for i in 0..6 {
        let digit = d.get(i).map_or(0, |&b| i64::from(b - b'0'));
        us = us * 10 + digit;
    }
    let rest = d.get(6..).unwrap_or(&[]);
    if rest.iter().all(|&b| b == b'0') {
        return Ok(us);
    }
    match rounding {
        Rounding::Exact => Err(TimeError::TooPrecise),
        Rounding::Nearest => Ok(if rest[0] >= b'5' { us + 1 } else { us }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn ok(s: &str) -> i64 {
        parse_micros(s.as_bytes(), false).unwrap_or(i64::MIN)
    }

    #[test]
    fn exact_values() {
        assert_eq!(ok("0"), 0);
        assert_eq!(ok("1.5"), 1_500_000);
        assert_eq!(ok("22.425"), 22_425_000);
        assert_eq!(ok(" 0.000001 "), 1);
        assert_eq!(ok("-3.25"), -3_250_000);
        assert_eq!(ok("+7"), 7_000_000);
        assert_eq!(ok(".5"), 500_000);
        assert_eq!(ok("5."), 5_000_000);
        assert_eq!(ok("1.2345670000"), 1_234_567);
        assert_eq!(ok("259.04942"), 259_049_420);
    }

    #[test]
    fn rejects_bad_text() {
        let err = |s: &str| parse_micros(s.as_bytes(), false).err();
        assert_eq!(err(""), Some(TimeError::Empty));
        assert_eq!(err("  "), Some(TimeError::Empty));
        assert_eq!(err("."), Some(TimeError::Invalid));
        assert_eq!(err("-"), Some(TimeError::Invalid));
        assert_eq!(err("1e3"), Some(TimeError::Invalid));
        assert_eq!(err("1.2.3"), Some(TimeError::Invalid));
        assert_eq!(err("NA"), Some(TimeError::Invalid));
        assert_eq!(err("1,5"), Some(TimeError::Invalid));
        assert_eq!(err("0.0000001"), Some(TimeError::TooPrecise));
        assert_eq!(err("99999999999999999999999"), Some(TimeError::OutOfRange));
        assert_eq!(err("1000000000001"), Some(TimeError::OutOfRange));
    }

    #[test]
    fn decimal_comma_only_when_allowed() {
        assert_eq!(parse_micros(b"1,25", true), Ok(1_250_000));
        assert_eq!(parse_micros(b"1,25", false), Err(TimeError::Invalid));
    }

    #[test]
    fn floats_round_to_nearest_micro() {
        assert_eq!(micros_from_f64(22.425), Ok(22_425_000));
        assert_eq!(micros_from_f64(0.1 + 0.2), Ok(300_000));
        assert_eq!(micros_from_f64(1.0000005), Ok(1_000_001));
        assert_eq!(micros_from_f64(-1.0000005), Ok(-1_000_001));
        assert_eq!(micros_from_f64(0.9999996), Ok(1_000_000));
        assert_eq!(micros_from_f64(f64::NAN), Err(TimeError::OutOfRange));
        assert_eq!(micros_from_f64(1e300), Err(TimeError::OutOfRange));
        assert_eq!(micros_from_f64(1e-300), Ok(0));
    }

    #[test]
    fn formats() {
        assert_eq!(format_micros(0), "0");
        assert_eq!(format_micros(1_500_000), "1.5");
        assert_eq!(format_micros(-1), "-0.000001");
    }

    proptest! {
        #[test]
        fn round_trip(us in -MAX_SECONDS * 1_000_000..=MAX_SECONDS * 1_000_000) {
            prop_assert_eq!(parse_micros(format_micros(us).as_bytes(), false), Ok(us));
        }

        #[test]
        fn padded_fraction_round_trip(whole in 0i64..1_000_000, frac in 0i64..1_000_000, zeros in 0usize..8) {
            let text = format!("{whole}.{frac:06}{}", "0".repeat(zeros));
            prop_assert_eq!(parse_micros(text.as_bytes(), false), Ok(whole * 1_000_000 + frac));
        }

        #[test]
        fn never_panics(s in ".{0,40}") {
            let _ = parse_micros(s.as_bytes(), true);
        }

        #[test]
        fn float_matches_text(us in -1_000_000_000_000i64..1_000_000_000_000) {
            // Floats of values with ≤ 6 decimals and ≤ 15 significant digits come back exactly.
            let seconds = us as f64 / 1e6;
            if seconds.abs() < 1e9 {
                prop_assert_eq!(micros_from_f64(seconds), Ok(us));
            }
        }
    }
}
