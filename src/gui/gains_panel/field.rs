//! A gain's typed field: its text and edit state, what leaving it sends (Enter or Tab
//! only; Escape discards; a click elsewhere keeps the edit unsent), and the check of a
//! typed value before it is proposed.

use super::fixed_width;
use super::{DEF_W, FIELD_CHAR_LIMIT, FIELD_W, GainsPanel, PENDING_AMBER, UNIT_W, field_name};
use crate::control::{GainId, Gains};
use crate::gui::session::{Session, fmt_num};
use eframe::egui;
use egui::RichText;

#[derive(Debug, Clone, Default)]
pub(super) struct FieldState {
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

impl GainsPanel {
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

    /// A gain's typed field, its unit and its `def` button.
    pub(super) fn field_cells(
        &mut self,
        ui: &mut egui::Ui,
        session: &mut Session,
        id: GainId,
        desired: f64,
        staged: bool,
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
        let colour = (field.unsent() || staged).then_some(PENDING_AMBER);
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
            self.send_or_stage(session, vec![(id, default)]);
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
        match Self::check(session, &self.shown_gains(session), &ids, value) {
            Ok(()) => {
                self.set_error(id, None);
                self.send_or_stage(session, ids.into_iter().map(|g| (g, value)).collect());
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

    /// Checks a typed value against the gain's range and the rate, as the backend will.
    fn check(
        session: &Session,
        shown: &Gains<2>,
        ids: &[GainId],
        value: f64,
    ) -> Result<(), String> {
        let mut candidate: Gains<2> = *shown;
        for id in ids {
            candidate.set(*id, value).map_err(|e| e.to_string())?;
        }
        candidate
            .validate(session.scenario.rate_hz)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }
}
