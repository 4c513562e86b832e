//! The arm in force when it is not the preset's ("Use this arm"): one line naming where it
//! came from with "use nominal" to go back, and beside a CAN plant the sim twin's RMS
//! error per joint before and after the change, side by side. Shown in the scenario
//! panel and the Identify window.

use super::gains_panel::PENDING_AMBER;
use super::session::{ArmTarget, Session, TwinCompare};
use crate::numfmt::num;
use eframe::egui;
use egui::RichText;

/// The button that puts the preset's arm back (tests find it by this name).
pub const USE_NOMINAL_LABEL: &str = "use nominal";

/// The override's line (nothing without one).
pub fn ui(ui: &mut egui::Ui, session: &mut Session) {
    let Some(o) = &session.arm_override else {
        return;
    };
    let what = match o.target {
        ArmTarget::Sim => "arm",
        ArmTarget::Twin => "twin arm",
    };
    let text = format!("{what}: {}", o.label);
    let before = o.before.preset.clone();
    let compare = o.twin.clone();
    let mut back = false;
    ui.horizontal_wrapped(|ui| {
        ui.label(RichText::new(text).color(PENDING_AMBER));
        back = ui
            .small_button(USE_NOMINAL_LABEL)
            .on_hover_text(format!("Back to the arm of the preset ({before})"))
            .clicked();
    });
    if let Some(c) = &compare {
        twin_compare(ui, c);
    }
    if back && let Err(e) = session.use_nominal_arm() {
        session.report_error(format!("use nominal: {e}"));
    }
}

/// "°" figures of an RMS in radians, or a dash.
fn deg(v: Option<f64>) -> String {
    v.map_or("—".into(), |r| format!("{}°", num(r.to_degrees())))
}

/// The twin's RMS error per joint, the nominal arm's against the identified one's.
fn twin_compare(ui: &mut egui::Ui, c: &TwinCompare) {
    let after = c.after_rms_rad();
    egui::Grid::new("twin-before-after")
        .num_columns(3)
        .spacing([12.0, 2.0])
        .show(ui, |ui| {
            ui.label(RichText::new("sim twin RMS error").small());
            ui.label(RichText::new("before").small().strong());
            ui.label(RichText::new("after").small().strong());
            ui.end_row();
            for j in 0..2 {
                ui.label(RichText::new(format!("joint {}", j + 1)).small());
                ui.label(RichText::new(deg(c.before_rms_rad.map(|b| b[j]))).small());
                ui.label(RichText::new(deg(after.map(|a| a[j]))).small());
                ui.end_row();
            }
        });
    let note = match (c.before_rms_rad, c.after_samples()) {
        (None, _) => "before: the twin had no samples in this epoch yet".to_string(),
        (_, 0) => "after: waiting for the run's samples with the new model".to_string(),
        (_, n) => format!("after: over {n} samples since the change"),
    };
    ui.label(RichText::new(note).small().weak());
}
