//! A gain's slider that moves relative to where a drag started, at a bounded rate: a
//! logarithmic slider moves one decade per 100 px ([`PX_PER_DECADE`]), a linear one its
//! whole span per 300 px ([`LIN_SPAN_PX`]), and holding Shift moves a tenth of that
//! ([`FINE`]). Clicking never jumps the value to the pointer.
//!
//! egui's own `Slider` paints the rail and handle and takes the keyboard and
//! accessibility requests (`set_value`); under the pointer its own value is discarded and
//! the drag's motion moves the gain instead, so a 35 px drag on Kr2 moves it from 5 to
//! about 11, not to 45.

use crate::control::{GainId, Scale};
use eframe::egui;

/// Pixels of drag per decade on a logarithmic slider.
pub const PX_PER_DECADE: f64 = 100.0;
/// Pixels of drag for the whole span of a linear slider.
pub const LIN_SPAN_PX: f64 = 300.0;
/// The fraction of the normal rate with Shift held.
pub const FINE: f64 = 0.1;

/// The value after a horizontal drag of `dx_px` from `value`, on `id`'s slider scale,
/// within the slider's span.
pub fn dragged_value(id: GainId, value: f64, dx_px: f64, fine: bool) -> f64 {
    let def = id.def();
    let (lo, hi) = (def.slider_min, def.slider_max);
    let rate = if fine { FINE } else { 1.0 };
    let moved = match def.scale {
        Scale::Log => {
            // A log scale has no zero: a value at or below the span starts from its floor.
            let floor = if lo > 0.0 { lo } else { hi * 1e-6 };
            value.max(floor) * 10f64.powf(dx_px / PX_PER_DECADE * rate)
        }
        Scale::Lin => value + dx_px * (hi - lo) / LIN_SPAN_PX * rate,
    };
    moved.clamp(lo, hi)
}

/// What the user did with a slider this frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliderInput {
    /// The value asked for, if it changed (by drag, keys or an accessibility request).
    pub value: Option<f64>,
    pub drag_started: bool,
    pub drag_stopped: bool,
    pub dragging: bool,
    /// The pointer's horizontal motion this frame while dragging (px), and whether Shift
    /// was held: a caller that stops the value (the CAN arm's stability line) moves its
    /// own unstopped value by these, so the drag's asked-for value runs on past the stop.
    pub drag_dx_px: f64,
    pub fine: bool,
}

/// Draws `id`'s slider showing `shown` (its rail as wide as `ui.spacing().slider_width`),
/// with `hover` text; returns what the user asked for.
pub fn gain_slider(ui: &mut egui::Ui, id: GainId, shown: f64, hover: &str) -> SliderInput {
    let def = id.def();
    let mut v = shown;
    let slider = egui::Slider::new(&mut v, def.slider_min..=def.slider_max)
        .text(id.symbol())
        .show_value(false)
        .logarithmic(def.scale == Scale::Log)
        .clamping(egui::SliderClamping::Edits);
    let resp = ui.add(slider).on_hover_text(hover);
    // Under the pointer the slider's own value (egui jumps it to the pointer) is
    // discarded: a press or drag moves the gain relative to where it was, by the drag's
    // own motion. From the keyboard or an accessibility request, the slider's value holds.
    let pointer_on = resp.is_pointer_button_down_on()
        || resp.dragged()
        || resp.drag_stopped()
        || ui
            .input(|i| i.pointer.any_down() || i.pointer.any_pressed() || i.pointer.any_released());
    let mut value = (resp.changed() && v != shown && !pointer_on).then_some(v);
    let fine = ui.input(|i| i.modifiers.shift);
    let mut drag_dx_px = 0.0;
    if resp.dragged() {
        let dx = f64::from(resp.drag_delta().x);
        if dx != 0.0 {
            drag_dx_px = dx;
            let next = dragged_value(id, shown, dx, fine);
            if next != shown {
                value = Some(next);
            }
        }
    }
    let drag = &resp;
    SliderInput {
        value,
        drag_started: drag.drag_started(),
        drag_stopped: drag.drag_stopped(),
        dragging: drag.dragged(),
        drag_dx_px,
        fine,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Gain;

    #[test]
    fn a_log_slider_moves_a_decade_per_100_px_and_a_tenth_of_that_with_shift() {
        let kr2 = GainId::from(Gain::Kr2);
        assert!((dragged_value(kr2, 5.0, 100.0, false) - 50.0).abs() < 1e-9);
        assert!((dragged_value(kr2, 5.0, -100.0, false) - 0.5).abs() < 1e-12);
        let fine = dragged_value(kr2, 5.0, 100.0, true);
        assert!((fine - 5.0 * 10f64.powf(0.1)).abs() < 1e-9, "{fine}");
        // The drag of the report: 35 px from 5.
        let v = dragged_value(kr2, 5.0, 35.0, false);
        assert!(v > 11.0 && v < 11.3, "{v}");
        // Clamped to the span.
        assert_eq!(dragged_value(kr2, 5.0, 1e4, false), kr2.def().slider_max);
    }

    #[test]
    fn a_linear_slider_moves_its_span_per_300_px() {
        let kr1 = GainId::from(Gain::Kr1);
        let span = kr1.def().slider_max - kr1.def().slider_min;
        let v = dragged_value(kr1, 10.0, 30.0, false);
        assert!((v - (10.0 + span / 10.0)).abs() < 1e-9, "{v}");
    }
}
