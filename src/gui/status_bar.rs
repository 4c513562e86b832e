//! The status bar: plant state, the fault cause in words, the last error and the latest
//! backend events; plus the event log shown beside the plots.
//!
//! Reads the [`Session`] only.

use super::gains_panel::{ERROR_RED, displayable};
use super::run_panel::state_colour;
use super::session::Session;
use eframe::egui;
use egui::RichText;

/// The bottom bar and the event log.
#[derive(Default)]
pub struct StatusBar;

impl StatusBar {
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        ui.horizontal(|ui| {
            ui.label(
                RichText::new(format!("plant: {:?}", session.state))
                    .color(state_colour(session.state))
                    .strong(),
            );
            if let Some(cause) = &session.fault {
                ui.colored_label(ERROR_RED, format!("fault: {cause}"));
            }
            ui.separator();
            ui.label(session.now().to_string());
            ui.separator();
            if let Some(e) = &session.last_error {
                ui.colored_label(ERROR_RED, displayable(e));
                ui.separator();
            }
            // The newest events, cut at the window's edge (never widening the window).
            let events = session
                .event_log
                .iter()
                .rev()
                .take(3)
                .map(|(at, text)| format!("{at}: {}", displayable(text)))
                .collect::<Vec<_>>()
                .join("  ·  ");
            ui.add(egui::Label::new(RichText::new(events).small()).truncate());
        });
    }

    /// The last backend events, newest first.
    pub fn event_log_ui(&mut self, ui: &mut egui::Ui, session: &Session) {
        egui::ScrollArea::vertical()
            .id_salt("event-log")
            .max_height(120.0)
            .show(ui, |ui| {
                for (at, text) in session.event_log.iter().rev() {
                    ui.label(RichText::new(format!("{at}: {}", displayable(text))).small());
                }
            });
    }
}
