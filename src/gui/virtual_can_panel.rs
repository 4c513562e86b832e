//! The virtual CAN arm's and the sim twin's controls in the plant panel: per joint the
//! virtual drive's torque scale and direction flip (deliberate mismatches to rehearse the
//! configuration mistakes the twin must catch), the twin's horizon and masses, and the
//! overrun-storm fault's limit of any CAN arm.

use super::gains_panel::ERROR_RED;
use crate::model::BERT2_JOINT_NAMES;
use crate::plant::can::{CanFile, DriveMismatch};
use crate::twin::{MAX_HORIZON_S, TwinMasses};
use eframe::egui;
use egui::RichText;

/// The label of joint `i`'s torque-scale field (tests find it by this name).
pub fn torque_scale_label(i: usize) -> String {
    format!(
        "torque scale of the {} drive",
        BERT2_JOINT_NAMES.get(i).copied().unwrap_or("joint")
    )
}

/// The label of joint `i`'s direction-flip checkbox.
pub fn flip_label(i: usize) -> String {
    format!(
        "flip the {} drive's direction",
        BERT2_JOINT_NAMES.get(i).copied().unwrap_or("joint")
    )
}

/// Per joint: "drive delivers × F" and "direction flipped"; editable before Connect.
pub fn mismatch_ui(ui: &mut egui::Ui, mismatch: &mut [DriveMismatch; 2], editable: bool) {
    ui.label(
        RichText::new("Virtual drives: deliberate mismatches (1 and unflipped = matched)").small(),
    );
    ui.add_enabled_ui(editable, |ui| {
        egui::Grid::new("virtual-mismatch").num_columns(3).show(ui, |ui| {
            for (i, m) in mismatch.iter_mut().enumerate() {
                let name = BERT2_JOINT_NAMES.get(i).copied().unwrap_or("joint");
                ui.label(format!("joint {} ({name})", i + 1));
                ui.horizontal(|ui| {
                    ui.label("torque ×");
                    ui.add(
                        egui::DragValue::new(&mut m.torque_scale)
                            .range(0.1..=10.0)
                            .speed(0.01)
                            .max_decimals(3),
                    )
                    .on_hover_text("The drive delivers this many times its command, like a mis-set torque constant")
                    .accessible_name(torque_scale_label(i));
                });
                ui.checkbox(&mut m.direction_flipped, "direction flipped")
                    .on_hover_text("The drive's encoder and torque inverted, like a motor and encoder wired backwards")
                    .accessible_name(flip_label(i));
                ui.end_row();
            }
        });
    });
    if mismatch.iter().any(|m| !m.is_matched()) {
        ui.colored_label(
            ERROR_RED,
            RichText::new(
                "mismatched drives: the run is a rehearsal of a mistake, not a clean run",
            )
            .small(),
        );
    }
}

/// The twin's horizon and masses (the `[can]` section's `twin_horizon_s`, `twin_masses`).
pub fn twin_ui(ui: &mut egui::Ui, can: &mut CanFile, editable: bool) {
    ui.add_enabled_ui(editable, |ui| {
        ui.horizontal(|ui| {
            ui.label("sim twin: reset every");
            let mut horizon_s = can
                .twin_horizon_s
                .unwrap_or(crate::twin::DEFAULT_HORIZON_S);
            let changed = ui.add(
                egui::DragValue::new(&mut horizon_s)
                    .range(0.01..=MAX_HORIZON_S)
                    .speed(0.05)
                    .suffix(" s"),
            )
            .on_hover_text("Every this long the twin restarts from the measured state and then runs open loop on the applied torques")
            .accessible_name("sim twin horizon")
            .changed();
            if changed {
                can.twin_horizon_s = Some(horizon_s);
            }
            egui::ComboBox::from_id_salt("twin-masses")
                .selected_text(format!("{} masses", can.twin_masses.name()))
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut can.twin_masses, TwinMasses::Nominal, "nominal masses");
                    ui.selectable_value(&mut can.twin_masses, TwinMasses::Estimates, "live estimates");
                });
        });
    });
}

/// The accessible name of the overrun-storm limit's field (tests find it by this).
pub const STORM_LABEL: &str = "overrun storm limit";
/// The accessible name of its "def" button.
pub const STORM_DEFAULT_LABEL: &str = "overrun storm limit: default";

/// The overrun-storm fault's limit on a CAN arm: missed deadlines in one second before
/// the run faults (0: never), by default 10% of the rate.
pub fn storm_ui(ui: &mut egui::Ui, limit: &mut Option<u64>, rate_hz: f64, editable: bool) {
    let default = (rate_hz / 10.0).ceil().max(1.0) as u64;
    ui.add_enabled_ui(editable, |ui| {
        ui.horizontal(|ui| {
            ui.label("fault after");
            let mut value = limit.unwrap_or(default);
            let field = ui
                .add(
                    egui::DragValue::new(&mut value)
                        .range(0..=100_000)
                        .suffix(" missed deadlines in 1 s"),
                )
                .on_hover_text(
                    "The overrun-storm fault: the arm is stopped when more control periods \
                     than this miss their deadline within one second (0: never, for an \
                     emulated machine). A simulated arm never faults for this.",
                )
                .accessible_name(STORM_LABEL);
            if field.changed() {
                *limit = Some(value);
            }
            let text = if value == 0 { "(off)" } else { "" };
            ui.label(RichText::new(text).small().weak());
            if limit.is_some()
                && ui
                    .small_button("def")
                    .on_hover_text(format!("Back to the default: {default} (10% of the rate)"))
                    .accessible_name(STORM_DEFAULT_LABEL)
                    .clicked()
            {
                *limit = None;
            }
        });
    });
}
