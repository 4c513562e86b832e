//! The sim twin in the GUI: in the metrics panel its RMS error per joint against the
//! tracking error, and the joints the model does not predict, named with what to check;
//! on the joint plot its dashed traces. Shown only when a twin runs beside the plant (the
//! CAN arm, real or virtual).

use super::gains_panel::{ERROR_RED, OK_GREEN, PENDING_AMBER};
use super::plots::defs::{Style, Trace};
use super::session::Session;
use super::twin_allowance::AllowanceView;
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

/// The twin's lines for this epoch's metrics (nothing when no twin ran), judged against
/// the disturbance's `allowance` when it is on.
pub fn metrics_ui(ui: &mut egui::Ui, m: &Metrics, allowance: AllowanceView<'_>) {
    if m.twin_rms_rad.is_none() {
        return;
    }
    ui.label(RichText::new("Sim twin: model against the arm").strong());
    for line in check::summary_lines::<2>(m) {
        ui.label(RichText::new(line).small());
    }
    let allowed = match allowance {
        AllowanceView::NotNeeded => None,
        AllowanceView::Ready(a) => {
            ui.label(RichText::new(a.describe()).small().weak());
            Some(a)
        }
        AllowanceView::Calibrating => {
            ui.label(
                RichText::new(
                    "the disturbance is on: calibrating what it alone accounts for                      (16 simulated runs); no joint is named until then",
                )
                .small()
                .color(PENDING_AMBER),
            );
            return;
        }
        AllowanceView::Failed(e) => {
            ui.colored_label(
                ERROR_RED,
                format!("the disturbance's allowance could not be calibrated: {e}"),
            );
            return;
        }
    };
    let findings = check::findings::<2>(m, allowed);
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
