//! The sim twin in the metrics panel: its RMS error per joint against the tracking error,
//! and the joints the model does not predict, named with what to check. Shown only when a
//! twin runs beside the plant (the CAN arm).

use super::gains_panel::{ERROR_RED, OK_GREEN};
use crate::metrics::Metrics;
use crate::twin::check;
use eframe::egui;
use egui::RichText;

/// The twin's lines for this epoch's metrics (nothing when no twin ran).
pub fn metrics_ui(ui: &mut egui::Ui, m: &Metrics) {
    if m.twin_rms_rad.is_none() {
        return;
    }
    ui.label(RichText::new("Sim twin: model against the arm").strong());
    for line in check::summary_lines::<2>(m) {
        ui.label(RichText::new(line).small());
    }
    let findings = check::findings::<2>(m);
    if findings.is_empty() {
        ui.colored_label(
            OK_GREEN,
            RichText::new("the model predicts both joints").small(),
        );
    }
    for f in &findings {
        ui.colored_label(ERROR_RED, &f.message);
    }
    if let Some(note) = check::coupling_note(&findings) {
        ui.label(RichText::new(note).small().weak());
    }
}
