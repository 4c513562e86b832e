//! The gains panel: a slider and a typed field per gain, linked vector gains, reset to
//! Table 2, inline validation, the paper's warnings and the discrete-stability check's,
//! and staged/pending/confirmed marks. The typed field is in `field.rs`, the slider and
//! the CAN arm's drag stop in `slider.rs`, the stability guard in `guard.rs` and
//! "apply together" in `staging.rs`.
//!
//! Sends only `SetGains` / `SetAllGains` / `SetBaselineKr1` through the [`Session`]; what
//! it shows as confirmed comes from the backend's `GainsApplied` events. Before a change
//! is sent, the stability check runs on the gains it would make: its warning shows under
//! the gain at once, and on a real or CAN arm a change that brings a new warning waits
//! for the user to confirm it ("Send anyway" / "Cancel").

mod field;
mod guard;
mod slider;
mod staging;

pub use guard::{CONFIRM_CANCEL, CONFIRM_SEND, PendingConfirm};
pub use slider::{ALLOW_LABEL, DragStop, KEEP_AT_LINE_LABEL, allow_question};
pub use staging::{APPLY_TOGETHER_LABEL, DISCARD_LABEL, Staging, apply_label, staged_dot_label};

use super::session::Session;
use crate::control::stability::StabilityContext;
use crate::control::{Gain, GainId, Gains, Shape};
use eframe::egui;
use egui::{Color32, RichText};
use field::FieldState;
use guard::ContextKey;

/// Colours shared by the panels.
pub const OK_GREEN: Color32 = Color32::from_rgb(90, 190, 110);
pub const PENDING_AMBER: Color32 = Color32::from_rgb(230, 170, 40);
pub const ERROR_RED: Color32 = Color32::from_rgb(235, 80, 70);

/// The shortest slider rail (px): shorter, a pixel is too big a step for a hand.
pub const MIN_RAIL_PX: f32 = 120.0;

/// The least time between two values a slider drag sends (s): about 20 a second, so a
/// fast drag does not flood the backend (or a CAN arm) with every pixel's value.
pub const DRAG_SEND_INTERVAL_S: f64 = 0.05;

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

/// A small coloured dot (confirmed green, pending amber) with an explanation on hover,
/// which is also its accessible name.
pub fn status_dot(ui: &mut egui::Ui, colour: Color32, hover: &str) {
    let (rect, resp) = ui.allocate_exact_size(egui::vec2(10.0, 10.0), egui::Sense::hover());
    ui.painter().circle_filled(rect.center(), 4.0, colour);
    resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Label, true, hover));
    resp.on_hover_text(hover);
}

/// The accessible name (and hover text) of a gain's dot while its change waits for the
/// backend's confirmation.
pub fn pending_dot_label(id: GainId) -> String {
    format!("{} sent; waiting for the backend to apply it", id.symbol())
}

/// The accessible name (and hover text) of a gain's dot once the backend applied it.
pub fn applied_dot_label(id: GainId) -> String {
    format!("{} applied by the backend", id.symbol())
}

/// A gain's dot: amber while staged (not sent), amber while sent and not yet confirmed,
/// green once the backend applied it. Drawn after the row's slider and field, so a change
/// they sent in this frame shows pending at once, until its confirmation arrives.
fn gain_dot(ui: &mut egui::Ui, session: &Session, staged: bool, id: GainId) {
    if staged {
        status_dot(ui, PENDING_AMBER, &staged_dot_label(id));
    } else if session.is_pending(id) {
        status_dot(ui, PENDING_AMBER, &pending_dot_label(id));
    } else {
        status_dot(ui, OK_GREEN, &applied_dot_label(id));
    }
}

/// The panel's summary, "pending" or "confirmed", painted into `resp`'s space after the
/// rows, so that it counts what they sent in this frame.
fn summary(ui: &egui::Ui, resp: egui::Response, session: &Session) {
    let pending = GainId::all::<2>().iter().any(|id| session.is_pending(*id));
    let (colour, text, hover) = if pending {
        (PENDING_AMBER, "pending", "a change awaits the backend")
    } else {
        (OK_GREEN, "confirmed", "every gain applied by the backend")
    };
    let rect = resp.rect;
    let painter = ui.painter();
    painter.circle_filled(egui::pos2(rect.left() + 5.0, rect.center().y), 4.0, colour);
    painter.text(
        egui::pos2(rect.left() + 14.0, rect.center().y),
        egui::Align2::LEFT_CENTER,
        text,
        egui::TextStyle::Body.resolve(ui.style()),
        colour,
    );
    resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Label, true, text));
    resp.on_hover_text(hover);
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

/// The most characters a gain field holds: enough for any `f64` typed in full
/// ("-1.2345678901234567e-300" is 24), so that no paste can grow the window's memory.
pub const FIELD_CHAR_LIMIT: usize = 32;

/// What a typed field shows after an edit that was neither sent nor discarded.
pub const UNSENT_EDIT: &str = "typed, not sent: Enter sends it, Escape discards it";

/// One row per gain, grouped as in the paper.
pub struct GainsPanel {
    fields: Vec<(GainId, FieldState)>,
    /// Move all elements of Γ together.
    pub link_gamma: bool,
    /// Move all elements of Λ together.
    pub link_lambda: bool,
    /// The slider drag in progress.
    drag: Option<slider::Drag>,
    /// When the running drag last sent a value (egui's input time, s).
    last_drag_send_s: Option<f64>,
    /// A change waiting for confirmation (real or CAN arm only).
    pub confirm: Option<PendingConfirm>,
    context: Option<(ContextKey, StabilityContext<2>)>,
    /// "Apply together": the switch and the staged changes.
    pub staging: Staging,
    /// Whether the plant is the CAN arm (real or virtual); the window sets it each frame.
    pub on_can_arm: bool,
    /// A drag stopped at a stability warning line, waiting for "Allow" (CAN arm only).
    pub stop: Option<DragStop>,
    /// How far past its line each gain was allowed by a confirmation (CAN arm only).
    allowed: Vec<(GainId, f64)>,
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
            drag: None,
            last_drag_send_s: None,
            confirm: None,
            context: None,
            staging: Staging::default(),
            on_can_arm: false,
            stop: None,
            allowed: Vec::new(),
        }
    }
}

impl GainsPanel {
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

    /// The E-STOP: every typed edit, staged change, held change and drag stop is
    /// dropped, so nothing of them is ever sent by the key that stops the arm.
    pub fn on_estop(&mut self) {
        self.discard_edits();
        self.staging.discard();
        self.confirm = None;
        self.stop = None;
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        if !self.on_can_arm {
            self.stop = None;
            self.allowed.clear();
        }
        self.confirm_ui(ui, session);
        let summary_space = ui
            .horizontal_wrapped(|ui| {
                if ui
                    .button("Reset all to Table 2")
                    .on_hover_text("Send the paper's Table 2 gains (and the project's defaults)")
                    .clicked()
                {
                    if self.staging.on {
                        let changes = GainId::all::<2>()
                            .into_iter()
                            .filter_map(|id| Gains::<2>::default().get(id).map(|v| (id, v)))
                            .collect();
                        self.staging.stage(&session.desired, changes);
                    } else {
                        session.request_all_gains(Gains::default());
                    }
                }
                let space = ui
                    .allocate_exact_size(egui::vec2(90.0, 16.0), egui::Sense::hover())
                    .1;
                self.staging_switch(ui);
                space
            })
            .inner;
        self.staging_bar(ui, session);
        let shown = self.shown_gains(session);
        let mut warnings = shown.warnings();
        warnings.extend(self.stability_warnings(session, &shown));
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
                        self.switch_row(ui, session, id);
                    } else {
                        self.row(ui, session, id, &warnings);
                    }
                }
            }
        }
        summary(ui, summary_space, session);
    }

    /// A switch of the table as a checkbox, sent (or staged) like any other gain.
    fn switch_row(&mut self, ui: &mut egui::Ui, session: &mut Session, id: GainId) {
        let staged = self.staging.value(id);
        let shown = staged.or(session.desired.get(id)).unwrap_or(0.0);
        let mut on = shown != 0.0;
        ui.horizontal(|ui| {
            let resp = ui
                .checkbox(&mut on, id.symbol())
                .on_hover_text(id.def().doc_line());
            if resp.changed() {
                let change = vec![(id, if on { 1.0 } else { 0.0 })];
                if self.staging.on {
                    self.staging.stage(&session.desired, change);
                } else {
                    session.request_gains(change);
                }
            }
            gain_dot(ui, session, self.staging.value(id).is_some(), id);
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
        let staged = self.staging.value(id);
        let shown = staged.or(session.desired.get(id)).unwrap_or(0.0);
        let edit_id = ui.make_persistent_id(("gain-field", id.key()));
        let label = if spec.unit.is_empty() {
            id.symbol()
        } else {
            format!("{} ({})", id.symbol(), spec.unit)
        };
        let hover = format!(
            "{}: {} {} (drag: a decade per 100 px on a log scale; hold Shift for fine control)",
            label,
            spec.doc_line(),
            spec.range_text()
        );
        // Tight gaps, so a row fits the panel at 1280 px; where the fixed columns would
        // leave the rail under MIN_RAIL_PX, the slider takes a line of its own.
        let gap = 4.0;
        let fixed = SYMBOL_W + FIELD_W + UNIT_W + DEF_W + 5.0 * gap + 14.0;
        let cells = |ui: &mut egui::Ui, this: &mut Self, session: &mut Session| {
            this.field_cells(ui, session, id, shown, staged.is_some(), edit_id);
            let staged_now = this.staging.value(id).is_some();
            gain_dot(ui, session, staged_now, id);
        };
        if ui.available_width() - fixed >= MIN_RAIL_PX {
            ui.horizontal(|ui| {
                ui.spacing_mut().item_spacing.x = gap;
                let rail = (ui.available_width() - fixed).clamp(MIN_RAIL_PX, 180.0);
                self.slider_cell(ui, session, id, shown, rail, &hover);
                cells(ui, self, session);
            });
        } else {
            ui.horizontal(|ui| {
                ui.spacing_mut().item_spacing.x = gap;
                let rail = (ui.available_width() - SYMBOL_W - 14.0).clamp(MIN_RAIL_PX, 320.0);
                self.slider_cell(ui, session, id, shown, rail, &hover);
            });
            ui.horizontal(|ui| {
                ui.spacing_mut().item_spacing.x = gap;
                ui.add_space(SYMBOL_W);
                cells(ui, self, session);
            });
        }
        if let Some(err) = self.error(id) {
            ui.colored_label(ERROR_RED, displayable(err));
        } else if self.unsent_edit(id).is_some() && !ui.memory(|m| m.has_focus(edit_id)) {
            ui.colored_label(PENDING_AMBER, UNSENT_EDIT);
        }
        backend_rejection(ui, session, id);
        if self.stop.as_ref().is_some_and(|s| s.id == id) {
            self.drag_stop_ui(ui, session);
        }
        for w in warnings.iter().filter(|w| w.id == id) {
            ui.colored_label(
                PENDING_AMBER,
                format!("warning: {}", displayable(&w.message)),
            );
        }
    }
}

/// A gain value with its unit, e.g. "0.02 s" (a switch reads on/off).
pub fn with_unit(id: GainId, v: f64) -> String {
    id.value_text(v)
}
