//! The look shared by every panel: text sizes (nothing under 11 px), the fonts (the
//! monospace font as a fallback of the proportional one, for "→", "‖" and the like), and
//! the text helpers that keep numbers and arrows the same everywhere.
//!
//! Owns no state; [`install`] is called once per context (the window, and the tests'
//! harness) before the first frame.

use eframe::egui;
use egui::{FontFamily, FontId, TextStyle};

/// The arrow used in every message and label ("Kr2 5 → 8", "Running → Paused").
pub const ARROW: &str = "→";
/// The smallest text anywhere in the window (px at 1 point per pixel).
pub const SMALL_TEXT_PX: f32 = 11.0;

/// Fonts and text sizes for `ctx`; takes effect from the next frame.
pub fn install(ctx: &egui::Context) {
    let mut fonts = egui::FontDefinitions::default();
    // Ubuntu-Light lacks arrows and a few maths symbols; Hack has them.
    let mono = fonts
        .families
        .get(&FontFamily::Monospace)
        .and_then(|f| f.first().cloned());
    if let (Some(mono), Some(prop)) = (mono, fonts.families.get_mut(&FontFamily::Proportional))
        && !prop.contains(&mono)
    {
        prop.push(mono);
    }
    ctx.set_fonts(fonts);
    ctx.all_styles_mut(|style| {
        let sizes = [
            (TextStyle::Small, SMALL_TEXT_PX),
            (TextStyle::Body, 13.0),
            (TextStyle::Button, 13.0),
            (TextStyle::Monospace, 12.5),
            (TextStyle::Heading, 18.0),
        ];
        for (text_style, size) in sizes {
            let family = if text_style == TextStyle::Monospace {
                FontFamily::Monospace
            } else {
                FontFamily::Proportional
            };
            style
                .text_styles
                .insert(text_style, FontId::new(size, family));
        }
    });
}

/// `x` rounded to four significant digits, trailing zeros dropped: 0.01667, 106.1, 15.
pub fn sig4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if !(1e-4..1e6).contains(&a) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Rewrites every decimal number in `text` that has more than four significant digits
/// ("1/kFF = 0.016666666666666666 s" becomes "1/kFF = 0.01667 s"); integers and
/// identifiers ("k = 15000", "epos4") are left alone.
pub fn round_numbers(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < bytes.len() {
        let starts_number = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'));
        if !starts_number {
            let c = text[i..].chars().next().unwrap_or(' ');
            out.push(c);
            i += c.len_utf8();
            continue;
        }
        let mut j = i;
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        let mut is_decimal = false;
        if j + 1 < bytes.len() && bytes[j] == b'.' && bytes[j + 1].is_ascii_digit() {
            is_decimal = true;
            j += 1;
            while j < bytes.len() && bytes[j].is_ascii_digit() {
                j += 1;
            }
        }
        let number = &text[i..j];
        let significant = number
            .trim_start_matches(['0', '.'])
            .chars()
            .filter(char::is_ascii_digit)
            .count();
        match number.parse::<f64>() {
            Ok(v) if is_decimal && significant > 4 => out.push_str(&sig4(v)),
            _ => out.push_str(number),
        }
        i = j;
    }
    out
}

/// Text for display: numbers rounded ([`round_numbers`]) and one arrow style.
pub fn displayable(text: &str) -> String {
    round_numbers(&text.replace("->", ARROW))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_numbers_are_rounded_and_short_ones_kept() {
        assert_eq!(
            round_numbers("κ = 0.02 s is not well below 1/kFF = 0.016666666666666666 s"),
            "κ = 0.02 s is not well below 1/kFF = 0.01667 s"
        );
        assert_eq!(
            round_numbers("max cond(W) = 106.071667"),
            "max cond(W) = 106.1"
        );
        assert_eq!(
            round_numbers("k = 15000, epos4, 1.5"),
            "k = 15000, epos4, 1.5"
        );
        assert_eq!(
            round_numbers("v2.0.1 and x_12.345678"),
            "v2.0.1 and x_12.345678"
        );
    }

    #[test]
    fn one_arrow_style() {
        assert_eq!(displayable("Running -> Paused"), "Running → Paused");
    }
}
