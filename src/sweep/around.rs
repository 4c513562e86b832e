//! `--around PRESET --span 3x --points-per-axis N`: a local grid around a point. Each gain
//! named by a bare `--vary NAME` gets N values spaced evenly in log from value/span to
//! value·span, where value is the preset's; the ends are rounded to 3 significant digits
//! like a grid's inside points ([`super::vary::spaced`]), clipped to the gain's table
//! range (and said), and with N odd and no clip the middle value is the preset's own.

use super::vary::{GRID_DIGITS, MAX_VALUES_PER_AXIS, Values, Vary, round_sig, spaced, targets_of};
use crate::control::{Gains, Shape};

/// The fewest values per axis of a local grid.
pub const MIN_POINTS_PER_AXIS: usize = 2;

/// Why a local grid cannot be built; names the flag.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{flag}: {message}")]
pub struct AroundError {
    pub flag: String,
    pub message: String,
}

fn error(flag: impl Into<String>, message: String) -> AroundError {
    AroundError {
        flag: flag.into(),
        message,
    }
}

/// Parses `--span`: a factor above 1, as `3x` or `3`.
pub fn parse_span(text: &str) -> Result<f64, AroundError> {
    let flag = format!("--span {text}");
    let number = text.trim().strip_suffix(['x', 'X']).unwrap_or(text.trim());
    match number.trim().parse::<f64>() {
        Ok(f) if f.is_finite() && f > 1.0 && f <= 1e6 => Ok(f),
        Ok(_) => Err(error(
            flag,
            "the span is a factor above 1 and at most 1e6: 3x means value/3 .. value·3".into(),
        )),
        Err(_) => Err(error(flag, "expected a factor such as 3x or 1.5x".into())),
    }
}

/// Checks `--points-per-axis`.
pub fn check_points_per_axis(n: usize) -> Result<(), AroundError> {
    if (MIN_POINTS_PER_AXIS..=MAX_VALUES_PER_AXIS).contains(&n) {
        Ok(())
    } else {
        Err(error(
            format!("--points-per-axis {n}"),
            format!("give {MIN_POINTS_PER_AXIS} to {MAX_VALUES_PER_AXIS} values per axis"),
        ))
    }
}

/// One local axis and, if its range was clipped to the gain's table range, a note saying so.
pub fn around_axis(
    preset: &Gains<2>,
    name: &str,
    span: f64,
    n: usize,
) -> Result<(Vary, Option<String>), AroundError> {
    let flag = format!("--vary {name}");
    let targets = targets_of(name).ok_or_else(|| {
        error(
            &flag,
            format!(
                "unknown gain `{name}`; the gains are {}",
                super::vary::valid_names().join(", ")
            ),
        )
    })?;
    let def = targets[0].def();
    if def.shape == Shape::Switch {
        return Err(error(
            &flag,
            format!("{name} is a switch (0 or 1); a span around it is not a grid"),
        ));
    }
    let values: Vec<f64> = targets.iter().filter_map(|&id| preset.get(id)).collect();
    let centre = match values.as_slice() {
        [first, rest @ ..] if rest.iter().all(|v| v == first) => *first,
        [_, ..] => {
            return Err(error(
                &flag,
                format!(
                    "the preset's {name} entries differ ({values:?}); vary each entry (e.g. {name}1) on its own"
                ),
            ));
        }
        [] => return Err(error(&flag, format!("the preset has no {name}"))),
    };
    if centre <= 0.0 {
        return Err(error(
            &flag,
            format!(
                "the preset's {name} is {centre}; a span multiplies and divides it, so give a range instead (--vary {name}=LO..HI:N)"
            ),
        ));
    }
    let (lo, hi) = (
        round_sig(centre / span, GRID_DIGITS),
        round_sig(centre * span, GRID_DIGITS),
    );
    let (clip_lo, clip_hi) = (lo.max(def.min), hi.min(def.max));
    let clipped = (clip_lo, clip_hi) != (lo, hi);
    if clip_lo >= clip_hi || !def.contains(clip_lo) || !def.contains(clip_hi) {
        return Err(error(
            &flag,
            format!(
                "{lo}..{hi} around the preset's {name} = {centre} leaves nothing inside {name}'s range {}",
                def.range_text()
            ),
        ));
    }
    if !clipped && (lo >= centre || centre >= hi) {
        return Err(error(
            format!("--span {span}x"),
            format!(
                "too small to give {name} values apart from {centre} at {GRID_DIGITS} significant digits"
            ),
        ));
    }
    let mut list = spaced(clip_lo, clip_hi, n, true);
    if !clipped && n % 2 == 1 {
        list[n / 2] = centre;
    }
    if !list.windows(2).all(|w| w[0] < w[1]) {
        return Err(error(
            format!("--span {span}x"),
            format!("too small for {n} distinct {name} values around {centre}"),
        ));
    }
    let note = clipped.then(|| {
        format!("--around: {name} = {centre} × {span}^±1 is {lo}..{hi}; clipped to {clip_lo}..{clip_hi}, inside {name}'s range {}", def.range_text())
    });
    let vary = Vary {
        name: name.to_string(),
        targets,
        values: Values::List(list),
    };
    Ok((vary, note))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_local_axis_is_log_spaced_rounded_and_centred_on_the_preset() {
        let mut s = Gains::<2>::default();
        let id = crate::control::GainId::parse::<2>("kr1").expect("kr1");
        s.set(id, 0.12345).expect("set");
        let (v, note) = around_axis(&s, "kr1", 3.0, 5).expect("axis");
        let Values::List(list) = v.values else {
            panic!("a list")
        };
        assert_eq!(list.len(), 5);
        assert_eq!(list[0], 0.0411, "0.12345 / 3 = 0.04115 to 3 digits");
        assert_eq!(list[4], 0.37);
        assert_eq!(list[2], 0.12345, "the centre is the preset's own value");
        for x in [list[1], list[3]] {
            assert_eq!(x, round_sig(x, 3), "{list:?}");
        }
        assert_eq!(note, None);
        assert_eq!(parse_span("3x"), Ok(3.0));
        assert_eq!(parse_span("1.5"), Ok(1.5));
        for bad in ["1x", "0.5x", "x", "-3x", "infx"] {
            assert!(parse_span(bad).is_err(), "{bad}");
        }
        assert!(check_points_per_axis(1).is_err());
        assert!(check_points_per_axis(2).is_ok());
    }
}
