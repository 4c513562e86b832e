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
pub struct GainHistoryPanel {
    /// When the newest entry the list last showed arrived (s): a newer one scrolls the
    /// list back to its top.
    newest_wall_s: Option<f64>,
}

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
        // The wheel scrolls the panel around the list, never the list inside it (its
        // bar and a drag still do); a new entry brings the list back to the newest.
        let mut list = egui::ScrollArea::vertical()
            .id_salt("gain-history")
            .max_height(150.0)
            .scroll_source(egui::scroll_area::ScrollSource {
                mouse_wheel: false,
                ..egui::scroll_area::ScrollSource::ALL
            });
        let newest = session.gain_log.back().map(|e| e.wall_s);
        if newest != self.newest_wall_s {
            self.newest_wall_s = newest;
            list = list.vertical_scroll_offset(0.0);
        }
        list.show(ui, |ui| {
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
