//! The gain history: every change the backend applied, with its time, old and new values,
//! and a one-click revert to the set in force after it (`SetAllGains`).
//!
//! Reads the [`Session`]'s gain log; sends only through `Session::request_all_gains`.

use super::gains_panel::displayable;
use super::session::Session;
use crate::control::Gains;
use eframe::egui;
use egui::RichText;

/// The label of the revert button of gain-log entry `i` (tests click it by this name).
pub fn revert_label(i: usize) -> String {
    format!("revert to #{i}")
}

/// The list of applied changes, newest first.
#[derive(Default)]
pub struct GainHistoryPanel;

impl GainHistoryPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        ui.label(
            RichText::new(format!("Gain history ({} changes)", session.gain_log.len())).strong(),
        );
        if ui
            .small_button("revert to Table 2")
            .on_hover_text("Send the paper's Table 2 set")
            .clicked()
        {
            session.request_all_gains(Gains::default());
        }
        let mut revert = None;
        egui::ScrollArea::vertical()
            .id_salt("gain-history")
            .max_height(150.0)
            .show(ui, |ui| {
                for (i, entry) in session.gain_log.iter().enumerate().rev() {
                    ui.horizontal_wrapped(|ui| {
                        ui.label(
                            RichText::new(format!("#{i} {}:", entry.at()))
                                .small()
                                .weak(),
                        );
                        ui.label(RichText::new(displayable(&entry.summary())).small());
                        if ui
                            .small_button(revert_label(i))
                            .on_hover_text("Send the whole set that was in force after this change")
                            .clicked()
                        {
                            revert = Some(entry.gains_after);
                        }
                    });
                }
            });
        if let Some(gains) = revert {
            session.request_all_gains(gains);
        }
    }
}
