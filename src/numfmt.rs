//! Numbers for people: messages, tables and labels show at most four significant digits
//! (`250.00000000000003` reads `250`, `1/60` reads `0.01667`), and very large or small
//! magnitudes in short scientific notation (`1e-4`, `2.5e6`). Pure.

/// `x` rounded to four significant digits, without trailing zeros.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 {
            "∞".into()
        } else {
            "−∞".into()
        };
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e6).contains(&a) {
        let text = format!("{x:.3e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        return format!("{}e{exponent}", trim_zeros(mantissa));
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    trim_zeros(&format!("{x:.decimals$}")).to_string()
}

fn trim_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn rounds_to_four_significant_digits() {
        assert_eq!(num(250.00000000000003), "250");
        assert_eq!(num(1.0 / 60.0), "0.01667");
        assert_eq!(num(106.7638), "106.8");
        assert_eq!(num(10_000.0), "10000");
        assert_eq!(num(-0.5), "-0.5");
        assert_eq!(num(28.256500000000003), "28.26");
        assert_eq!(num(0.0), "0");
    }

    #[test]
    fn extremes_are_short_scientific() {
        assert_eq!(num(1e-4), "1e-4");
        assert_eq!(num(2.5e6), "2.5e6");
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(f64::INFINITY), "∞");
        assert_eq!(num(f64::NAN), "NaN");
    }
}
