//! "Apply together": gain edits (slider drags, typed values, `def`, switches, Reset all)
//! are staged instead of sent; each staged gain shows an amber dot and its staged value,
//! and "Apply N changes" sends them all as one `SetGains` (one gain-history entry naming
//! every gain), through the stability guard. "Discard", the E-STOP and turning the switch
//! off drop them: nothing staged is ever sent without Apply.

use super::{GainsPanel, PENDING_AMBER, displayable};
use crate::control::{GainId, Gains};
use crate::gui::session::{Session, fmt_num};
use crate::gui::style::ARROW;
use eframe::egui;
use egui::RichText;

/// The label of the switch (also its accessible name).
pub const APPLY_TOGETHER_LABEL: &str = "apply together";
/// The label of the button that drops the staged changes.
pub const DISCARD_LABEL: &str = "Discard";

/// The label of the button that sends the staged changes: "Apply 3 changes".
pub fn apply_label(n: usize) -> String {
    format!("Apply {n} change{}", if n == 1 { "" } else { "s" })
}

/// The accessible name (and hover text) of a staged gain's amber dot.
pub fn staged_dot_label(id: GainId) -> String {
    format!("{} staged, not sent: Apply sends it", id.symbol())
}

/// The staged changes, in the order they were first made.
#[derive(Debug, Clone, Default)]
pub struct Staging {
    /// The switch: edits are staged while it is on.
    pub on: bool,
    changes: Vec<(GainId, f64)>,
}

impl Staging {
    /// Stages `changes` over the gains in force: a gain staged back to its value in force
    /// is no longer a change.
    pub fn stage(&mut self, in_force: &Gains<2>, changes: Vec<(GainId, f64)>) {
        for (id, v) in changes {
            self.changes.retain(|(g, _)| *g != id);
            if in_force.get(id) != Some(v) {
                self.changes.push((id, v));
            }
        }
    }

    /// The staged value of a gain, if it has one.
    pub fn value(&self, id: GainId) -> Option<f64> {
        self.changes.iter().find(|(g, _)| *g == id).map(|(_, v)| *v)
    }

    pub fn changes(&self) -> &[(GainId, f64)] {
        &self.changes
    }

    pub fn is_empty(&self) -> bool {
        self.changes.is_empty()
    }

    /// Drops every staged change (nothing is sent).
    pub fn discard(&mut self) {
        self.changes.clear();
    }

    /// The staged changes, leaving none staged.
    pub fn take(&mut self) -> Vec<(GainId, f64)> {
        std::mem::take(&mut self.changes)
    }

    /// The gains in force with the staged changes over them: what Apply would make.
    pub fn over(&self, in_force: &Gains<2>) -> Gains<2> {
        let mut gains = *in_force;
        for &(id, v) in &self.changes {
            let _ = gains.set(id, v);
        }
        gains
    }
}

impl GainsPanel {
    /// Sends a change from a field, a `def` button or a switch, or stages it while
    /// "apply together" is on.
    pub(super) fn send_or_stage(&mut self, session: &mut Session, changes: Vec<(GainId, f64)>) {
        if self.staging.on {
            self.staging.stage(&session.desired, changes);
        } else {
            self.propose(session, changes);
        }
    }

    /// The gains the panel shows: those asked for, with the staged changes over them.
    pub(super) fn shown_gains(&self, session: &Session) -> Gains<2> {
        self.staging.over(&session.desired)
    }

    /// The "apply together" switch; turning it off drops what is staged.
    pub(super) fn staging_switch(&mut self, ui: &mut egui::Ui) {
        let resp = ui
            .checkbox(&mut self.staging.on, APPLY_TOGETHER_LABEL)
            .on_hover_text(
                "Stage slider and typed changes here and send them as one change with Apply. \
                 Turning this off, Discard or the E-STOP drops what is staged; nothing staged \
                 is sent without Apply.",
            );
        if resp.changed() && !self.staging.on {
            self.staging.discard();
        }
    }

    /// While changes are staged: what they are, with Apply and Discard.
    pub(super) fn staging_bar(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        // Shown, one line high, all the time the switch is on: staging the first change
        // must not move the rows under the pointer.
        if !self.staging.on && self.staging.is_empty() {
            return;
        }
        let n = self.staging.changes().len();
        let summary = self
            .staging
            .changes()
            .iter()
            .map(|&(id, v)| {
                let old = session.desired.get(id).unwrap_or(f64::NAN);
                format!("{} {} {ARROW} {}", id.symbol(), fmt_num(old), fmt_num(v))
            })
            .collect::<Vec<_>>()
            .join(", ");
        let summary = if n == 0 {
            "nothing staged".to_string()
        } else {
            format!("staged, not sent: {}", displayable(&summary))
        };
        egui::Frame::group(ui.style())
            .stroke(egui::Stroke::new(1.5, PENDING_AMBER))
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    let apply = ui
                        .add_enabled(n > 0, egui::Button::new(apply_label(n)))
                        .on_hover_text("Send every staged change as one change");
                    if apply.clicked() {
                        let changes = self.staging.take();
                        self.propose(session, changes);
                    }
                    let discard = ui
                        .add_enabled(n > 0, egui::Button::new(DISCARD_LABEL))
                        .on_hover_text("Drop the staged changes; nothing is sent");
                    if discard.clicked() {
                        self.staging.discard();
                    }
                    ui.add(
                        egui::Label::new(RichText::new(&summary).color(PENDING_AMBER).small())
                            .truncate(),
                    )
                    .on_hover_text(&summary);
                });
            });
    }
}
