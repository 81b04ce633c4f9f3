//! Numbers for people: a fixed count of significant digits, never a fixed count of decimals.
//!
//! `0.000000` for a 0.2 mm part in metres, or three hundred digits for 1e300, say nothing;
//! every number in the text output and on the pictures goes through [`sig`] (or [`sig_n`]).

/// Significant digits of [`sig`].
pub const DIGITS: usize = 6;

/// `v` with [`DIGITS`] significant digits: plain between 1e-4 and 1e6, scientific outside,
/// trailing zeros dropped (`0.1`, `2.5e-7`, `1e300`, `-3.14159`).
///
/// ```
/// use grasp::numfmt::sig;
/// assert_eq!(sig(0.0), "0");
/// assert_eq!(sig(2.0e-7), "2e-7");
/// assert_eq!(sig(31.415926535), "31.4159");
/// assert_eq!(sig(1e300), "1e300");
/// assert_eq!(sig(-0.00012345678), "-0.000123457");
/// ```
pub fn sig(v: f64) -> String {
    sig_n(v, DIGITS)
}

/// `v` with `digits` significant digits (at least 1), as [`sig`].
pub fn sig_n(v: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    // Round first, so that 999999.7 becomes 1e6 and is written as such.
    let sci = format!("{:.*e}", digits - 1, v);
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if (1e-4..1e6).contains(&a) && (-4..6).contains(&exp) {
        let decimals = (digits as i32 - 1 - exp).max(0) as usize;
        trim(&format!("{v:.decimals$}"))
    } else {
        format!("{}e{exp}", trim(mantissa))
    }
}

fn trim(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_are_significant_not_decimal() {
        assert_eq!(sig(2e-7), "2e-7");
        assert_eq!(sig(4e-8), "4e-8");
        assert_eq!(sig(123456.7), "123457");
        assert_eq!(sig(999999.7), "1e6");
        assert_eq!(sig(1.0), "1");
        assert_eq!(sig(-1e-300), "-1e-300");
        assert_eq!(sig(f64::MAX).len(), "1.79769e308".len());
        assert_eq!(sig_n(0.123456789, 3), "0.123");
        assert_eq!(sig(f64::NAN), "NaN");
    }
}
