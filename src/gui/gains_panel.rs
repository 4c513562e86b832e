//! The gains panel: a slider and a typed field per gain, linked vector gains, reset to
//! Table 2, inline validation and the paper's warnings, and pending/confirmed marks.
//!
//! Sends only `SetGains` / `SetAllGains` / `SetBaselineKr1` through the [`Session`]; what
//! it shows as confirmed comes from the backend's `GainsApplied` events.

use super::session::{Session, fmt_num};
use crate::control::{Gain, GainId, Gains, Scale, Shape};
use eframe::egui;
use egui::{Color32, RichText, SliderClamping};

/// Colours shared by the panels.
pub const OK_GREEN: Color32 = Color32::from_rgb(90, 190, 110);
pub const PENDING_AMBER: Color32 = Color32::from_rgb(230, 170, 40);
pub const ERROR_RED: Color32 = Color32::from_rgb(235, 80, 70);

/// The slider's span: the useful bench range from the gain table (the typed field takes
/// the gain's full range).
pub fn slider_range(id: GainId) -> (f64, f64) {
    let def = id.def();
    (def.slider_min, def.slider_max)
}

/// The panel's groups, in the paper's order; every row of the gain table is in one.
const GROUPS: [(&str, &[Gain]); 6] = [
    ("Adaptation Γ", &[Gain::Gamma]),
    (
        "Auxiliary filter and sliding adaptation",
        &[Gain::KFf, Gain::Kappa, Gain::Omega1, Gain::Omega2],
    ),
    ("Tracking", &[Gain::Kr1, Gain::Kr2]),
    ("Sliding surface Λ", &[Gain::Lambda]),
    (
        "Initial W, LS baseline, boundary layers",
        &[Gain::W0K, Gain::LsBeta, Gain::LsP0, Gain::EpsR, Gain::EpsW],
    ),
    ("Baselines", &[Gain::BaselineKr1]),
];

/// Text for display: numbers rounded, one arrow style, and the one symbol the GUI's
/// fonts lack ("≪") spelled in ASCII (see [`super::style::displayable`]).
pub fn displayable(text: &str) -> String {
    super::style::displayable(&text.replace('≪', "<<"))
}

/// Widths of the columns of a gain row, so that fields, units, `def` buttons and dots
/// line up whatever the symbol and unit (points).
const SYMBOL_W: f32 = 54.0;
const FIELD_W: f32 = 60.0;
const UNIT_W: f32 = 60.0;
const DEF_W: f32 = 30.0;

/// Lays out `add` in exactly `width` points (wider content still shows).
pub fn fixed_width<R>(ui: &mut egui::Ui, width: f32, add: impl FnOnce(&mut egui::Ui) -> R) -> R {
    ui.allocate_ui_with_layout(
        egui::vec2(width, ui.spacing().interact_size.y),
        egui::Layout::left_to_right(egui::Align::Center),
        |ui| {
            ui.set_min_width(width);
            add(ui)
        },
    )
    .inner
}

/// A small coloured dot (confirmed green, pending amber) with an explanation on hover.
pub fn status_dot(ui: &mut egui::Ui, colour: Color32, hover: &str) {
    let (rect, resp) = ui.allocate_exact_size(egui::vec2(10.0, 10.0), egui::Sense::hover());
    ui.painter().circle_filled(rect.center(), 4.0, colour);
    resp.on_hover_text(hover);
}

/// Amber while a gain change waits for the backend, green once it applied it.
fn applied_dot(ui: &mut egui::Ui, pending: bool) {
    if pending {
        status_dot(
            ui,
            PENDING_AMBER,
            "sent; waiting for the backend to apply it",
        );
    } else {
        status_dot(ui, OK_GREEN, "applied by the backend");
    }
}

/// The backend's last rejection, under the row of the gain it named.
fn backend_rejection(ui: &mut egui::Ui, session: &Session, id: GainId) {
    if let Some((Some(rid), reason)) = &session.last_rejection
        && *rid == id
    {
        ui.colored_label(ERROR_RED, format!("backend: {}", displayable(reason)));
    }
}

/// The label of a gain's typed field (also its accessible name).
pub fn field_name(id: GainId) -> String {
    format!("{} value", id.symbol())
}

#[derive(Debug, Clone, Default)]
struct FieldState {
    text: String,
    /// The value the text was last filled from, and the text it was filled with.
    shown: Option<f64>,
    filled: String,
    error: Option<String>,
}

/// One row per gain, grouped as in the paper.
pub struct GainsPanel {
    fields: Vec<(GainId, FieldState)>,
    /// Move all elements of Γ together.
    pub link_gamma: bool,
    /// Move all elements of Λ together.
    pub link_lambda: bool,
}

impl Default for GainsPanel {
    fn default() -> Self {
        Self {
            fields: GainId::all::<2>()
                .into_iter()
                .map(|id| (id, FieldState::default()))
                .collect(),
            link_gamma: false,
            link_lambda: false,
        }
    }
}

impl GainsPanel {
    /// The typed-field error shown for a gain, if any.
    pub fn error(&self, id: GainId) -> Option<&str> {
        self.field(id).and_then(|f| f.error.as_deref())
    }

    fn field(&self, id: GainId) -> Option<&FieldState> {
        self.fields.iter().find(|(g, _)| *g == id).map(|(_, f)| f)
    }

    fn field_mut(&mut self, id: GainId) -> Option<&mut FieldState> {
        self.fields
            .iter_mut()
            .find(|(g, _)| *g == id)
            .map(|(_, f)| f)
    }

    fn linked(&self, id: GainId) -> Vec<GainId> {
        let linked = match id.gain {
            Gain::Gamma => self.link_gamma,
            Gain::Lambda => self.link_lambda,
            _ => false,
        };
        if linked {
            (0..id.def().len(2))
                .map(|i| GainId::new(id.gain, i))
                .collect()
        } else {
            vec![id]
        }
    }

    /// Checks a typed value against the gain's range and the rate, as the backend will.
    fn check(session: &Session, ids: &[GainId], value: f64) -> Result<(), String> {
        let mut candidate: Gains<2> = session.desired;
        for id in ids {
            candidate.set(*id, value).map_err(|e| e.to_string())?;
        }
        candidate
            .validate(session.scenario.rate_hz)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        ui.horizontal(|ui| {
            if ui
                .button("Reset all to Table 2")
                .on_hover_text("Send the paper's Table 2 gains (and the project's defaults)")
                .clicked()
            {
                session.request_all_gains(Gains::default());
            }
            let pending = GainId::all::<2>().iter().any(|id| session.is_pending(*id));
            if pending {
                status_dot(ui, PENDING_AMBER, "a change awaits the backend");
                ui.colored_label(PENDING_AMBER, "pending");
            } else {
                status_dot(ui, OK_GREEN, "every gain applied by the backend");
                ui.colored_label(OK_GREEN, "confirmed");
            }
        });
        let warnings = session.desired.warnings();
        for (title, gains) in GROUPS {
            ui.add_space(4.0);
            ui.horizontal(|ui| {
                ui.label(RichText::new(title).strong());
                match gains.first() {
                    Some(Gain::Gamma) => {
                        ui.checkbox(&mut self.link_gamma, "link γ1 = γ2");
                    }
                    Some(Gain::Lambda) => {
                        ui.checkbox(&mut self.link_lambda, "link λ1 = λ2");
                    }
                    _ => {}
                }
            });
            for gain in gains {
                for i in 0..gain.def().len(2) {
                    let id = GainId::new(*gain, i);
                    if gain.def().shape == Shape::Switch {
                        Self::switch_row(ui, session, id);
                    } else {
                        self.row(ui, session, id, &warnings);
                    }
                }
            }
        }
    }

    /// A switch of the table as a checkbox, sent like any other gain.
    fn switch_row(ui: &mut egui::Ui, session: &mut Session, id: GainId) {
        let desired = session.desired.get(id).unwrap_or(0.0);
        let mut on = desired != 0.0;
        ui.horizontal(|ui| {
            let resp = ui
                .checkbox(&mut on, id.symbol())
                .on_hover_text(id.def().doc_line());
            if resp.changed() {
                session.request_gains(vec![(id, if on { 1.0 } else { 0.0 })]);
            }
            applied_dot(ui, session.is_pending(id));
        });
        backend_rejection(ui, session, id);
    }

    fn row(
        &mut self,
        ui: &mut egui::Ui,
        session: &mut Session,
        id: GainId,
        warnings: &[crate::control::GainWarning],
    ) {
        let spec = id.def();
        let desired = session.desired.get(id).unwrap_or(0.0);
        let pending = session.is_pending(id);
        let (lo, hi) = slider_range(id);
        ui.horizontal(|ui| {
            // Tight gaps, so a row fits the panel at 1280 px.
            ui.spacing_mut().item_spacing.x = 4.0;
            let label = if spec.unit.is_empty() {
                id.symbol()
            } else {
                format!("{} ({})", id.symbol(), spec.unit)
            };
            let mut v = desired;
            let slider = egui::Slider::new(&mut v, lo..=hi)
                .text(id.symbol())
                .show_value(false)
                .logarithmic(spec.scale == Scale::Log)
                .clamping(SliderClamping::Edits);
            // The rail takes what the fixed columns leave, within reason.
            let gaps = 5.0 * ui.spacing().item_spacing.x + 14.0;
            let rail = (ui.available_width() - SYMBOL_W - FIELD_W - UNIT_W - DEF_W - gaps)
                .clamp(50.0, 180.0);
            let resp = fixed_width(ui, rail + SYMBOL_W, |ui| {
                ui.spacing_mut().slider_width = rail;
                ui.add(slider)
            })
            .on_hover_text(format!(
                "{}: {} {}",
                label,
                spec.doc_line(),
                spec.range_text()
            ));
            // Live while dragging; the steps of one drag make one gain-history entry.
            if resp.dragged() {
                session.gain_drag_active();
            }
            if resp.drag_stopped() {
                session.gain_drag_ended();
            }
            if resp.changed() && v != desired {
                let changes = self.linked(id).into_iter().map(|g| (g, v)).collect();
                session.request_gains(changes);
            }
            let Some(field) = self.field_mut(id) else {
                return;
            };
            let focused_id = ui.memory(|m| m.focused());
            let edit_id = ui.make_persistent_id(("gain-field", id.key()));
            if focused_id != Some(edit_id) && field.shown != Some(desired) {
                field.text = fmt_num(desired);
                field.filled = field.text.clone();
                field.shown = Some(desired);
                field.error = None;
            }
            let edit = egui::TextEdit::singleline(&mut field.text)
                .id(edit_id)
                .desired_width(FIELD_W - 8.0);
            let resp = ui.add(edit).accessible_name(field_name(id));
            let mut commit = None;
            // Leaving a field that was not edited sends nothing (its text may be rounded).
            if resp.lost_focus() && field.text != field.filled {
                commit = Some(field.text.trim().to_string());
            }
            fixed_width(ui, UNIT_W, |ui| ui.label(RichText::new(spec.unit).small()));
            if fixed_width(ui, DEF_W, |ui| ui.small_button("def"))
                .on_hover_text(format!("Reset {} to its default", id.symbol()))
                .clicked()
            {
                let default = Gains::<2>::default().get(id).unwrap_or(desired);
                let changes = vec![(id, default)];
                self.set_error(id, None);
                session.request_gains(changes);
            }
            applied_dot(ui, pending);
            if let Some(text) = commit {
                self.commit(session, id, &text, desired);
            }
        });
        if let Some(err) = self.error(id) {
            ui.colored_label(ERROR_RED, displayable(err));
        }
        backend_rejection(ui, session, id);
        for w in warnings.iter().filter(|w| w.id.gain == id.gain) {
            ui.colored_label(
                PENDING_AMBER,
                format!("warning: {}", displayable(&w.message)),
            );
        }
    }

    fn set_error(&mut self, id: GainId, error: Option<String>) {
        if let Some(f) = self.field_mut(id) {
            f.error = error;
        }
    }

    fn commit(&mut self, session: &mut Session, id: GainId, text: &str, desired: f64) {
        let value: f64 = match text.parse() {
            Ok(v) => v,
            Err(_) => {
                self.set_error(
                    id,
                    Some(format!(
                        "'{text}' is not a number; {id} takes {}",
                        id.def().range_text()
                    )),
                );
                return;
            }
        };
        if value == desired {
            self.set_error(id, None);
            return;
        }
        let ids = self.linked(id);
        match Self::check(session, &ids, value) {
            Ok(()) => {
                self.set_error(id, None);
                session.request_gains(ids.into_iter().map(|g| (g, value)).collect());
            }
            Err(e) => {
                self.set_error(id, Some(format!("not sent: {e}")));
                if let Some(f) = self.field_mut(id) {
                    // Keep the rejected text visible beside the message.
                    f.shown = Some(desired);
                }
            }
        }
    }
}

/// A gain value with its unit, e.g. "0.02 s" (a switch reads on/off).
pub fn with_unit(id: GainId, v: f64) -> String {
    id.value_text(v)
}
