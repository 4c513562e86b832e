//! The sim twin in the GUI: in the metrics panel its RMS error per joint against the
//! tracking error, and the joints the model does not predict, named with what to check;
//! on the joint plot its dashed traces. Shown only when a twin runs beside the plant (the
//! CAN arm, real or virtual).

use super::gains_panel::{ERROR_RED, OK_GREEN};
use super::plots::defs::{Style, Trace};
use super::session::Session;
use crate::metrics::Metrics;
use crate::twin::check;
use eframe::egui;
use egui::RichText;
use egui_plot::LineStyle;

/// Whether the session's samples carry the twin's prediction.
pub fn twin_runs(session: &Session) -> bool {
    session
        .latest
        .is_some_and(|s| s.flags & crate::sample::flags::TWIN != 0)
}

/// Whether a plot draws `trace` now: the twin's traces only while a twin runs.
pub fn drawn(trace: &Trace, session: &Session) -> bool {
    trace.style != Style::Twin || twin_runs(session)
}

/// The twin's traces dashed, every other line solid.
pub fn line_style(style: Style) -> LineStyle {
    match style {
        Style::Twin => LineStyle::Dashed { length: 6.0 },
        _ => LineStyle::Solid,
    }
}

/// The twin's lines for this epoch's metrics (nothing when no twin ran).
pub fn metrics_ui(ui: &mut egui::Ui, m: &Metrics) {
    if m.twin_rms_rad.is_none() {
        return;
    }
    ui.label(RichText::new("Sim twin: model against the arm").strong());
    for line in check::summary_lines::<2>(m) {
        ui.label(RichText::new(line).small());
    }
    let findings = check::findings::<2>(m, None);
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
