//! A gain row's slider and what a drag on it does: live sends at a bounded rate (or
//! staged values while "apply together" is on), one gain-history entry per drag, and on
//! a CAN arm the stop at the stability warning line.
//!
//! The stop: on a CAN arm (real or virtual), a drag (or a slider key) that would take a
//! gain into the region where the discrete-stability check warns stops at the warning
//! line, and a small confirm ("past the stability warning: allow Kr2 up to …?") asks
//! before it may go past. Every figure of the check rises with its gains, so the warned
//! region of a gain is above its line; the line is found by bisection on the check
//! itself, with the other gains as shown.

use super::{DRAG_SEND_INTERVAL_S, GainsPanel, PENDING_AMBER, SYMBOL_W, displayable, fixed_width};
use crate::control::{GainId, Gains};
use crate::gui::gain_slider::{dragged_value, gain_slider};
use crate::gui::session::Session;
use eframe::egui;
use egui::RichText;

/// The label of the stop's button that lets the drag go past the line.
pub const ALLOW_LABEL: &str = "Allow";
/// The label of the stop's button that keeps the gain at the line.
pub const KEEP_AT_LINE_LABEL: &str = "Keep at the line";

/// The question the stop asks: "past the stability warning: allow Kr2 up to 45 N·m·s/rad?".
pub fn allow_question(id: GainId, value: f64) -> String {
    format!(
        "past the stability warning: allow {} up to {}?",
        id.symbol(),
        id.value_text(value)
    )
}

/// A drag stopped at a gain's stability warning line, waiting for the user.
#[derive(Debug, Clone, PartialEq)]
pub struct DragStop {
    pub id: GainId,
    /// Where the drag stopped (the warning line, or an allowance past it).
    pub line: f64,
    /// The value the drag asked for.
    pub asked: f64,
}

/// The drag in progress: the gain, the value it shows (stopped), the value the pointer
/// asked for (not stopped), and where it started.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Drag {
    id: GainId,
    shown: f64,
    asked: f64,
    start: f64,
}

/// Bisection steps of the line search: a relative precision far below a pixel.
const LINE_STEPS: usize = 60;

impl GainsPanel {
    /// The gain ids `gains` has stability warnings for.
    fn warned_ids(&mut self, session: &Session, gains: &Gains<2>) -> Vec<GainId> {
        self.stability_warnings(session, gains)
            .into_iter()
            .map(|w| w.id)
            .collect()
    }

    /// The warning line of `ids` (moved together) over `base`: the largest value within
    /// the slider's span that brings no stability warning the span's lowest value does
    /// not have. `None` when the whole span is free of new warnings.
    pub fn warning_line(
        &mut self,
        session: &Session,
        base: &Gains<2>,
        ids: &[GainId],
    ) -> Option<f64> {
        let def = ids.first()?.def();
        let with = |v: f64| {
            let mut g = *base;
            for &id in ids {
                let _ = g.set(id, v);
            }
            g
        };
        let floor = self.warned_ids(session, &with(def.slider_min));
        let warned = |this: &mut Self, v: f64| {
            this.warned_ids(session, &with(v))
                .iter()
                .any(|id| !floor.contains(id))
        };
        let (mut lo, mut hi) = (def.slider_min, def.slider_max);
        if !warned(self, hi) {
            return None;
        }
        for _ in 0..LINE_STEPS {
            let mid = 0.5 * (lo + hi);
            if warned(self, mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(lo)
    }

    /// The value allowed past the line for a gain by an earlier confirmation, if any.
    pub fn allowance(&self, id: GainId) -> Option<f64> {
        self.allowed.iter().find(|(g, _)| *g == id).map(|(_, v)| *v)
    }

    /// Lets drags of `ids` go up to `value`.
    pub(super) fn allow(&mut self, ids: &[GainId], value: f64) {
        for &id in ids {
            let v = self.allowance(id).map_or(value, |a| a.max(value));
            self.allowed.retain(|(g, _)| *g != id);
            self.allowed.push((id, v));
        }
    }

    /// Where a slider that starts at `start` and asks for `asked` stops: at the warning
    /// line (or an allowance past it) on a CAN arm, nowhere on the simulated arm. Never
    /// below where it started.
    fn stop_at_line(&mut self, session: &Session, id: GainId, start: f64, asked: f64) -> f64 {
        if !self.on_can_arm || asked <= start || self.allowance(id).is_some_and(|a| asked <= a) {
            return asked;
        }
        let ids = self.linked(id);
        let base = self.shown_gains(session);
        let Some(line) = self.warning_line(session, &base, &ids) else {
            return asked;
        };
        let limit = self.allowance(id).map_or(line, |a| a.max(line)).max(start);
        if asked <= limit {
            return asked;
        }
        self.stop = Some(DragStop {
            id,
            line: limit,
            asked,
        });
        limit
    }

    /// Sends (or stages) a slider's value. On a CAN arm the stop at the line is the
    /// slider's guard, so the value goes straight to the backend.
    fn send_slider(&mut self, session: &mut Session, id: GainId, v: f64) {
        let changes = self.linked(id).into_iter().map(|g| (g, v)).collect();
        if self.staging.on {
            self.staging.stage(&session.desired, changes);
        } else if self.on_can_arm {
            session.request_gains(changes);
        } else {
            self.propose(session, changes);
        }
    }

    /// A gain's slider, `rail` px long, showing `value`, and what a drag on it sends:
    /// live, at most one value per [`DRAG_SEND_INTERVAL_S`], the last one when it ends,
    /// and one gain-history entry for the whole drag.
    pub(super) fn slider_cell(
        &mut self,
        ui: &mut egui::Ui,
        session: &mut Session,
        id: GainId,
        value: f64,
        rail: f32,
        hover: &str,
    ) {
        let shown = match self.drag {
            Some(d) if d.id == id => d.shown,
            _ => value,
        };
        let input = fixed_width(ui, rail + SYMBOL_W, |ui| {
            ui.spacing_mut().slider_width = rail;
            // A stable id: a bar shown above the row mid-drag must not end the drag.
            ui.push_id(("gain-slider", id.key()), |ui| {
                gain_slider(ui, id, shown, hover)
            })
            .inner
        });
        if input.drag_started {
            self.drag = Some(Drag {
                id,
                shown: value,
                asked: value,
                start: value,
            });
            self.stop = None;
            if !self.staging.on {
                session.gain_drag_active();
            }
        }
        let drag = self.drag.filter(|d| d.id == id && input.dragging);
        let asked = match drag {
            Some(d) if input.drag_dx_px != 0.0 => {
                Some(dragged_value(id, d.asked, input.drag_dx_px, input.fine))
            }
            Some(_) => None,
            None => input.value,
        };
        let now_s = ui.input(|i| i.time);
        if let Some(asked) = asked {
            let start = drag.map_or(value, |d| d.start);
            let v = self.stop_at_line(session, id, start, asked);
            if let Some(d) = drag {
                self.drag = Some(Drag {
                    shown: v,
                    asked,
                    ..d
                });
            }
            let due = drag.is_none()
                || self
                    .last_drag_send_s
                    .is_none_or(|t| now_s - t >= DRAG_SEND_INTERVAL_S);
            if v != value && due {
                if drag.is_some() {
                    self.last_drag_send_s = Some(now_s);
                }
                self.send_slider(session, id, v);
            }
        }
        if input.drag_stopped {
            let current = self.shown_gains(session).get(id);
            if let Some(d) = self.drag.take()
                && d.id == id
                && Some(d.shown) != current
            {
                self.send_slider(session, id, d.shown);
            }
            self.last_drag_send_s = None;
            session.gain_drag_ended();
        }
    }

    /// The stop's confirm, under the row of its gain: allow the gain up to what the drag asked for (and send or
    /// stage that value), or keep it at the line.
    pub(super) fn drag_stop_ui(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        let Some(stop) = self.stop.clone() else {
            return;
        };
        let mut past = self.shown_gains(session);
        for id in self.linked(stop.id) {
            let _ = past.set(id, stop.asked);
        }
        let warnings = self.stability_warnings(session, &past);
        egui::Frame::group(ui.style())
            .stroke(egui::Stroke::new(1.5, PENDING_AMBER))
            .show(ui, |ui| {
                ui.colored_label(
                    PENDING_AMBER,
                    RichText::new(displayable(&allow_question(stop.id, stop.asked))).strong(),
                );
                ui.label(
                    RichText::new(format!(
                        "The drag stopped at {} on the CAN arm.",
                        stop.id.value_text(stop.line)
                    ))
                    .small(),
                );
                for w in &warnings {
                    ui.colored_label(
                        PENDING_AMBER,
                        RichText::new(displayable(&w.message)).small(),
                    );
                }
                ui.horizontal(|ui| {
                    if ui.button(ALLOW_LABEL).clicked() {
                        self.stop = None;
                        let ids = self.linked(stop.id);
                        self.allow(&ids, stop.asked);
                        self.send_slider(session, stop.id, stop.asked);
                    }
                    if ui.button(KEEP_AT_LINE_LABEL).clicked() {
                        self.stop = None;
                    }
                });
            });
    }
}
