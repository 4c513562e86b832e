//! The gains panel: a slider and a typed field per gain, linked vector gains, reset to
//! Table 2, inline validation, the paper's warnings and the discrete-stability check's,
//! and pending/confirmed marks.
//!
//! Sends only `SetGains` / `SetAllGains` / `SetBaselineKr1` through the [`Session`]; what
//! it shows as confirmed comes from the backend's `GainsApplied` events. Before a change
//! is sent, the stability check runs on the gains it would make: its warning shows under
//! the gain at once, and on a real arm a change that brings a new warning waits for the
//! user to confirm it ("Send anyway" / "Cancel").

use super::gain_slider::gain_slider;
use super::session::{Session, fmt_num};
use crate::control::stability::StabilityContext;
use crate::control::{Gain, GainId, GainWarning, Gains, Shape};
use crate::scenario::{DemandSpec, Limits, Scenario};
use eframe::egui;
use egui::{Color32, RichText};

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

/// The most characters a gain field holds: enough for any `f64` typed in full
/// ("-1.2345678901234567e-300" is 24), so that no paste can grow the window's memory.
pub const FIELD_CHAR_LIMIT: usize = 32;

/// What a typed field shows after an edit that was neither sent nor discarded.
pub const UNSENT_EDIT: &str = "typed, not sent: Enter sends it, Escape discards it";

#[derive(Debug, Clone, Default)]
struct FieldState {
    text: String,
    /// The value the text was last filled from, and the text it was filled with.
    shown: Option<f64>,
    filled: String,
    error: Option<String>,
    /// Enter or Tab was pressed while the field had focus: the focus it loses next sends
    /// the text. Any other way of leaving (a click elsewhere) keeps the edit unsent.
    send_on_leave: bool,
    /// The field's widget id, once drawn (to find it, e.g. to focus it from a script).
    edit_id: Option<egui::Id>,
}

impl FieldState {
    /// The text differs from the value it was filled with: an edit that is not sent.
    fn unsent(&self) -> bool {
        self.text != self.filled
    }

    /// Drops an edit in progress: the field shows the value in force again.
    fn discard(&mut self) {
        self.text = self.filled.clone();
        self.send_on_leave = false;
        self.error = None;
    }
}

/// A change held back on a real arm until the user confirms the stability warning.
#[derive(Debug, Clone, PartialEq)]
pub struct PendingConfirm {
    pub changes: Vec<(GainId, f64)>,
    /// The warnings the change would bring.
    pub warnings: Vec<String>,
}

/// The label of the confirmation's send button (also its accessible name).
pub const CONFIRM_SEND: &str = "Send anyway";
/// The label of the confirmation's cancel button.
pub const CONFIRM_CANCEL: &str = "Cancel";

/// What the stability context depends on, to recompute it only when the scenario changes.
type ContextKey = (crate::model::ArmModel<2>, Limits<2>, DemandSpec, f64);

fn context_key(s: &Scenario<2>) -> ContextKey {
    (s.arm, s.limits, s.demand_spec.clone(), s.duration_s)
}

/// One row per gain, grouped as in the paper.
pub struct GainsPanel {
    fields: Vec<(GainId, FieldState)>,
    /// Move all elements of Γ together.
    pub link_gamma: bool,
    /// Move all elements of Λ together.
    pub link_lambda: bool,
    /// The value a slider drag is at (it may run ahead of what was sent while a
    /// confirmation is pending).
    drag: Option<(GainId, f64)>,
    /// When the running drag last sent a value (egui's input time, s).
    last_drag_send_s: Option<f64>,
    /// A change waiting for confirmation (real arm only).
    pub confirm: Option<PendingConfirm>,
    context: Option<(ContextKey, StabilityContext<2>)>,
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
        }
    }
}

impl GainsPanel {
    /// The stability context of the session's scenario, with λmax(W) of the latest
    /// sample while a run is live.
    fn stability_context(&mut self, session: &Session) -> StabilityContext<2> {
        let key = context_key(&session.scenario);
        let ctx = match &self.context {
            Some((k, ctx)) if *k == key => *ctx,
            _ => {
                let ctx = session.scenario.stability_context();
                self.context = Some((key, ctx));
                ctx
            }
        };
        let live = (session.state == crate::backend::RunState::Running)
            .then_some(session.latest)
            .flatten()
            .map(|s| s.cond_w * s.lambda_min_w)
            .filter(|l| l.is_finite() && *l > 0.0);
        StabilityContext {
            lambda_max_w: live,
            ..ctx
        }
    }

    /// The discrete-stability warnings these gains would get on the session's scenario.
    pub fn stability_warnings(&mut self, session: &Session, gains: &Gains<2>) -> Vec<GainWarning> {
        let ctx = self.stability_context(session);
        crate::control::stability::check(
            gains,
            session.scenario.algorithm,
            session.scenario.rate_hz,
            &ctx,
        )
    }

    /// Sends `changes`, after the stability check: on a real arm, a change that brings a
    /// warning the gains in force do not have waits for confirmation instead.
    pub fn propose(&mut self, session: &mut Session, changes: Vec<(GainId, f64)>) {
        if changes.is_empty() {
            return;
        }
        if session.real_arm {
            let mut candidate = session.desired;
            for &(id, v) in &changes {
                if candidate.set(id, v).is_err() {
                    // Out of range: the backend refuses it and says why.
                    return session.request_gains(changes);
                }
            }
            let now: Vec<String> = self
                .stability_warnings(session, &session.desired)
                .into_iter()
                .map(|w| w.message)
                .collect();
            let new: Vec<String> = self
                .stability_warnings(session, &candidate)
                .into_iter()
                .map(|w| w.message)
                .filter(|m| !now.contains(m))
                .collect();
            if !new.is_empty() {
                self.confirm = Some(PendingConfirm {
                    changes,
                    warnings: new,
                });
                return;
            }
        }
        self.confirm = None;
        session.request_gains(changes);
    }

    /// The confirmation bar of a held-back change.
    fn confirm_ui(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        let Some(pending) = self.confirm.clone() else {
            return;
        };
        egui::Frame::group(ui.style())
            .stroke(egui::Stroke::new(1.5, PENDING_AMBER))
            .show(ui, |ui| {
                ui.colored_label(
                    PENDING_AMBER,
                    RichText::new("Not sent yet: the real arm is connected").strong(),
                );
                for w in &pending.warnings {
                    ui.colored_label(PENDING_AMBER, displayable(w));
                }
                ui.horizontal(|ui| {
                    if ui.button(CONFIRM_SEND).clicked() {
                        self.confirm = None;
                        session.request_gains(pending.changes.clone());
                    }
                    if ui.button(CONFIRM_CANCEL).clicked() {
                        self.confirm = None;
                    }
                });
            });
    }

    /// Drops every typed edit that was not sent (the E-STOP does this: nothing typed is
    /// sent by the key that stops the arm).
    pub fn discard_edits(&mut self) {
        for (_, field) in &mut self.fields {
            field.discard();
        }
    }

    /// The text of a gain's field when it holds an edit that was not sent.
    pub fn unsent_edit(&self, id: GainId) -> Option<&str> {
        self.field(id)
            .filter(|f| f.unsent())
            .map(|f| f.text.as_str())
    }

    /// The typed-field error shown for a gain, if any.
    pub fn error(&self, id: GainId) -> Option<&str> {
        self.field(id).and_then(|f| f.error.as_deref())
    }

    /// The text a gain's typed field holds now (edited or not).
    pub fn field_text(&self, id: GainId) -> Option<&str> {
        self.field(id).map(|f| f.text.as_str())
    }

    /// The widget id of a gain's typed field, once the panel has drawn it.
    pub fn field_edit_id(&self, id: GainId) -> Option<egui::Id> {
        self.field(id).and_then(|f| f.edit_id)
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
        self.confirm_ui(ui, session);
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
        let mut warnings = session.desired.warnings();
        let desired = session.desired;
        warnings.extend(self.stability_warnings(session, &desired));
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
            this.field_cells(ui, session, id, desired, edit_id);
            applied_dot(ui, pending);
        };
        if ui.available_width() - fixed >= MIN_RAIL_PX {
            ui.horizontal(|ui| {
                ui.spacing_mut().item_spacing.x = gap;
                let rail = (ui.available_width() - fixed).clamp(MIN_RAIL_PX, 180.0);
                self.slider_cell(ui, session, id, desired, rail, &hover);
                cells(ui, self, session);
            });
        } else {
            ui.horizontal(|ui| {
                ui.spacing_mut().item_spacing.x = gap;
                let rail = (ui.available_width() - SYMBOL_W - 14.0).clamp(MIN_RAIL_PX, 320.0);
                self.slider_cell(ui, session, id, desired, rail, &hover);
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
        for w in warnings.iter().filter(|w| w.id == id) {
            ui.colored_label(
                PENDING_AMBER,
                format!("warning: {}", displayable(&w.message)),
            );
        }
    }

    /// A gain's slider, `rail` px long, and what a drag on it sends: live, at most one
    /// value per [`DRAG_SEND_INTERVAL_S`], the last one when it ends, and one
    /// gain-history entry for the whole drag.
    fn slider_cell(
        &mut self,
        ui: &mut egui::Ui,
        session: &mut Session,
        id: GainId,
        desired: f64,
        rail: f32,
        hover: &str,
    ) {
        let shown = match self.drag {
            Some((g, v)) if g == id => v,
            _ => desired,
        };
        let input = fixed_width(ui, rail + SYMBOL_W, |ui| {
            ui.spacing_mut().slider_width = rail;
            gain_slider(ui, id, shown, hover)
        });
        if input.drag_started {
            self.drag = Some((id, desired));
            session.gain_drag_active();
        }
        let now_s = ui.input(|i| i.time);
        if let Some(v) = input.value {
            if input.dragging {
                self.drag = Some((id, v));
            }
            let due = !input.dragging
                || self
                    .last_drag_send_s
                    .is_none_or(|t| now_s - t >= DRAG_SEND_INTERVAL_S);
            if v != desired && due {
                if input.dragging {
                    self.last_drag_send_s = Some(now_s);
                }
                let changes = self.linked(id).into_iter().map(|g| (g, v)).collect();
                self.propose(session, changes);
            }
        }
        if input.drag_stopped {
            if let Some((g, v)) = self.drag.take()
                && g == id
                && v != session.desired.get(id).unwrap_or(v)
            {
                let changes = self.linked(id).into_iter().map(|g| (g, v)).collect();
                self.propose(session, changes);
            }
            self.last_drag_send_s = None;
            session.gain_drag_ended();
        }
    }

    /// A gain's typed field, its unit and its `def` button.
    fn field_cells(
        &mut self,
        ui: &mut egui::Ui,
        session: &mut Session,
        id: GainId,
        desired: f64,
        edit_id: egui::Id,
    ) {
        let Some(field) = self.field_mut(id) else {
            return;
        };
        field.edit_id = Some(edit_id);
        let focused_id = ui.memory(|m| m.focused());
        if focused_id != Some(edit_id) && field.shown != Some(desired) {
            field.text = fmt_num(desired);
            field.filled = field.text.clone();
            field.shown = Some(desired);
            field.error = None;
        }
        let colour = field.unsent().then_some(PENDING_AMBER);
        let edit = egui::TextEdit::singleline(&mut field.text)
            .id(edit_id)
            .char_limit(FIELD_CHAR_LIMIT)
            .text_color_opt(colour)
            .desired_width(FIELD_W - 8.0);
        let resp = ui.add(edit).accessible_name(field_name(id));
        let commit = Self::leave_field(ui, &resp, field);
        fixed_width(ui, UNIT_W, |ui| {
            ui.label(RichText::new(id.def().unit).small())
        });
        if fixed_width(ui, DEF_W, |ui| ui.small_button("def"))
            .on_hover_text(format!("Reset {} to its default", id.symbol()))
            .clicked()
        {
            let default = Gains::<2>::default().get(id).unwrap_or(desired);
            self.set_error(id, None);
            self.propose(session, vec![(id, default)]);
        }
        if let Some(text) = commit {
            self.commit(session, id, &text, desired);
        }
    }

    /// What leaving a typed field does: the text it returns is to be sent. Only Enter or
    /// Tab sends; Escape (the E-STOP) discards the edit; a click elsewhere keeps it unsent
    /// (shown amber) until Enter or Escape. A field left unedited sends nothing (its text
    /// may be rounded).
    fn leave_field(ui: &egui::Ui, resp: &egui::Response, field: &mut FieldState) -> Option<String> {
        let (enter, tab, escape) = ui.input(|i| {
            (
                i.key_pressed(egui::Key::Enter),
                i.key_pressed(egui::Key::Tab),
                i.key_pressed(egui::Key::Escape),
            )
        });
        if escape {
            // egui drops the focus on Escape in the same frame; the E-STOP has already
            // discarded the text (see `discard_edits`), and this keeps it so.
            field.discard();
            return None;
        }
        let sending_key = enter || tab;
        if resp.has_focus() && sending_key {
            // The focus may move on only in a later frame: remember why it goes.
            field.send_on_leave = true;
        }
        if !resp.lost_focus() {
            return None;
        }
        let send = std::mem::take(&mut field.send_on_leave) || sending_key;
        (send && field.unsent()).then(|| field.text.trim().to_string())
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
            // The value in force, typed another way: nothing to send, nothing pending.
            if let Some(f) = self.field_mut(id) {
                f.discard();
            }
            return;
        }
        let ids = self.linked(id);
        match Self::check(session, &ids, value) {
            Ok(()) => {
                self.set_error(id, None);
                self.propose(session, ids.into_iter().map(|g| (g, value)).collect());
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
