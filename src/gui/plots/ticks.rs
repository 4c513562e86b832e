//! The plots' y ticks: 1-2-5 steps, as fine as the plot's height allows, so a short
//! plot still gets three or more labelled ticks (egui_plot's default steps by decades:
//! −16..26 N·m got one label, "0"); on a log axis (values are log10 of the quantity)
//! ticks sit on 1, 2 and 5 of each decade, not on 0.0794 and 0.0631.

use egui_plot::{GridInput, GridMark};

/// The most marks one axis gets (a guard against a degenerate range).
const MAX_MARKS: usize = 200;
/// The plots' smallest grid spacing (px): egui_plot's `base_step_size` is this many
/// pixels' worth of the axis (the plots set it with `grid_spacing`).
pub const GRID_MIN_PX: f32 = 24.0;
/// The least room a y label needs (px): a line of the small text and a little air
/// (the plots' y axes set it with `label_spacing`).
pub const LABEL_MIN_PX: f32 = 15.0;
/// Fewest ticks the spacer aims for.
const FEW_TICKS: usize = 3;

/// The smallest of 1, 2, 5 × 10ⁿ that is at least `min_step`.
pub fn step_125(min_step: f64) -> f64 {
    let decade = 10f64.powf(min_step.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|s| *s >= min_step * (1.0 - 1e-9))
        .unwrap_or(10.0 * decade)
}

/// The range, and the least step whose labels have room (in axis units).
fn usable(input: &GridInput) -> Option<(f64, f64, f64)> {
    let (lo, hi) = input.bounds;
    let base = input.base_step_size;
    let ok = lo.is_finite() && hi.is_finite() && hi > lo && base.is_finite() && base > 0.0;
    ok.then_some((lo, hi, base * f64::from(LABEL_MIN_PX / GRID_MIN_PX)))
}

/// The first and last multiples of `step` inside `[lo, hi]` (an end that is a multiple
/// up to rounding counts).
fn multiple_range(lo: f64, hi: f64, step: f64) -> (i64, i64) {
    (
        (lo / step - 1e-9).ceil() as i64,
        (hi / step + 1e-9).floor() as i64,
    )
}

fn count(lo: f64, hi: f64, step: f64) -> usize {
    let (first, last) = multiple_range(lo, hi, step);
    (last - first + 1).max(0) as usize
}

/// Marks at every multiple of `step` inside `[lo, hi]`.
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<GridMark> {
    let (first, last) = multiple_range(lo, hi, step);
    (first..=last)
        .take(MAX_MARKS)
        .map(|i| GridMark {
            value: i as f64 * step,
            step_size: step,
        })
        .collect()
}

/// The coarsest 1-2-5 step from `finest` up that still leaves [`FEW_TICKS`] marks.
fn coarsest(lo: f64, hi: f64, finest: f64) -> f64 {
    let mut step = step_125(finest);
    loop {
        let next = step_125(step * 1.5);
        if count(lo, hi, next) < FEW_TICKS {
            return step;
        }
        step = next;
    }
}

/// A linear axis: one 1-2-5 step, as coarse as leaves three ticks and never so fine that
/// two labels touch.
pub fn linear(input: GridInput) -> Vec<GridMark> {
    let Some((lo, hi, finest)) = usable(&input) else {
        return Vec::new();
    };
    multiples(lo, hi, coarsest(lo, hi, finest))
}

/// A log axis whose values are log10 of the quantity: decades (every 1, 2, 5 or 10th
/// when they crowd), and 2 and 5 within each decade when there is room.
pub fn log10(input: GridInput) -> Vec<GridMark> {
    let Some((lo, hi, finest)) = usable(&input) else {
        return Vec::new();
    };
    let mut marks = multiples(lo, hi, coarsest(lo, hi, finest.max(1.0)));
    // 2 and 5 are log10(2) ≈ 0.30 and log10(5/2) ≈ 0.40 from their neighbours.
    let inner = 2f64.log10();
    if finest <= inner {
        for d in (lo.floor() as i64)..=(hi.ceil() as i64) {
            for m in [2.0f64, 5.0] {
                let value = d as f64 + m.log10();
                if (lo..=hi).contains(&value) && marks.len() < MAX_MARKS {
                    marks.push(GridMark {
                        value,
                        step_size: inner,
                    });
                }
            }
        }
    }
    marks
}

/// A tick's label: 3 significant digits, no trailing zeros ("0.05", "2", "1e+04").
pub fn label(value: f64) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let rounded: f64 = format!("{value:.2e}").parse().unwrap_or(value);
    if (1e-3..1e5).contains(&rounded.abs()) {
        format!("{rounded}")
    } else {
        format!("{rounded:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(marks: &[GridMark]) -> Vec<f64> {
        marks.iter().map(|m| m.value).collect()
    }

    /// What egui_plot hands the spacer for a plot `height_px` tall showing `bounds`.
    fn input(bounds: (f64, f64), height_px: f64) -> GridInput {
        GridInput {
            bounds,
            base_step_size: (bounds.1 - bounds.0) / height_px * f64::from(GRID_MIN_PX),
        }
    }

    #[test]
    fn a_short_torque_plot_gets_at_least_three_ticks_on_1_2_5_steps() {
        // −16..26 N·m in an 80 px plot (1280×800): egui_plot's own decades gave "0" only.
        let marks = linear(input((-16.0, 26.0), 80.0));
        assert_eq!(values(&marks), vec![-10.0, 0.0, 10.0, 20.0]);
        // The mass plot, 2.6..3.4 kg.
        let marks = linear(input((2.6, 3.4), 80.0));
        assert_eq!(values(&marks).len(), 5, "{:?}", values(&marks));
        assert!(marks.iter().all(|m| (m.step_size - 0.2).abs() < 1e-12));
        // A taller plot gets a coarser step, still three ticks or more.
        let marks = linear(input((-16.0, 26.0), 300.0));
        assert!(values(&marks).len() >= 3, "{:?}", values(&marks));
    }

    #[test]
    fn labels_never_crowd_closer_than_their_room() {
        for height_px in [40.0, 60.0, 80.0, 120.0, 400.0] {
            for bounds in [(-16.0, 26.0), (2.6, 3.4), (0.0, 45.0), (-0.003, 0.002)] {
                let marks = linear(input(bounds, height_px));
                let px_per_unit = height_px / (bounds.1 - bounds.0);
                for m in &marks {
                    assert!(
                        m.step_size * px_per_unit >= f64::from(LABEL_MIN_PX) - 1e-9,
                        "{bounds:?} at {height_px} px: step {}",
                        m.step_size
                    );
                }
                if height_px >= 80.0 {
                    assert!(marks.len() >= 3, "{bounds:?} at {height_px} px: {marks:?}");
                }
            }
        }
    }

    #[test]
    fn the_step_is_the_finest_1_2_5_step_with_room() {
        assert_eq!(step_125(4.0), 5.0);
        assert_eq!(step_125(0.3), 0.5);
        assert_eq!(step_125(1.0), 1.0);
        assert_eq!(step_125(1.1), 2.0);
        assert_eq!(step_125(0.021), 0.05);
        assert_eq!(step_125(6.0), 10.0);
    }

    #[test]
    fn a_log_axis_ticks_on_1_2_and_5_of_each_decade() {
        let marks = log10(input((-1.35, 0.5), 120.0));
        let mut labels: Vec<(f64, String)> = marks
            .iter()
            .map(|m| (m.value, label(10f64.powf(m.value))))
            .collect();
        labels.sort_by(|a, b| a.0.total_cmp(&b.0));
        let labels: Vec<String> = labels.into_iter().map(|(_, l)| l).collect();
        assert_eq!(labels, vec!["0.05", "0.1", "0.2", "0.5", "1", "2"]);
        // Twelve decades in 80 px: every 5th decade, nothing in between.
        let marks = log10(input((-3.0, 9.0), 80.0));
        assert_eq!(values(&marks), vec![0.0, 5.0]);
        let marks = log10(input((-3.0, 9.0), 200.0));
        assert_eq!(values(&marks), vec![-2.0, 0.0, 2.0, 4.0, 6.0, 8.0]);
    }

    #[test]
    fn labels_have_three_significant_digits_and_no_trailing_zeros() {
        assert_eq!(label(2.000_000_000_000_000_4), "2");
        assert_eq!(label(0.05), "0.05");
        assert_eq!(label(0.079_432_8), "0.0794");
        assert_eq!(label(25.0), "25");
        assert_eq!(label(1e6), "1e6");
        assert_eq!(label(0.0), "0");
    }

    #[test]
    fn a_degenerate_range_gets_no_marks() {
        for bounds in [(1.0, 1.0), (f64::NAN, 1.0), (0.0, f64::INFINITY)] {
            let input = GridInput {
                bounds,
                base_step_size: 1.0,
            };
            assert!(linear(input).is_empty(), "{bounds:?}");
        }
    }
}
