//! The CAN panel's live drive state: per node the statusword and its CiA 402 state, the
//! NMT state of its last heartbeat, its last EMCY with the error register, its TPDO and
//! heartbeat counts and its last command; and the bus counters. Everything comes from the
//! backend's `Drives` events ([`Session::drives`]); nothing here reads the bus.

use super::gains_panel::{ERROR_RED, OK_GREEN, PENDING_AMBER};
use super::session::Session;
use crate::plant::can::pdo::Cia402State;
use crate::plant::can::{DriveReport, DriveStatus};
use eframe::egui;
use egui::{Color32, RichText};

/// The colour of a CiA 402 state: green enabled, red fault, amber otherwise.
pub fn state_colour(state: Option<Cia402State>) -> Color32 {
    match state {
        Some(Cia402State::OperationEnabled) => OK_GREEN,
        Some(Cia402State::Fault | Cia402State::FaultReactionActive) => ERROR_RED,
        _ => PENDING_AMBER,
    }
}

/// The live state of `node`, if the backend reported it.
pub fn status_of(report: Option<&DriveReport<2>>, node: u8) -> Option<&DriveStatus> {
    report?.drives.iter().find(|d| d.node == node)
}

/// The per-node grid and the bus counters, or a line saying nothing was reported yet.
pub fn drives_ui(ui: &mut egui::Ui, session: &Session) {
    let Some(report) = &session.drives else {
        ui.label(
            RichText::new(
                "Live drive state: none reported yet (it comes once the drives are brought up).",
            )
            .small()
            .weak(),
        );
        return;
    };
    ui.label(
        RichText::new("Live drive state (from the backend)")
            .small()
            .strong(),
    );
    egui::Grid::new("can-drive-state")
        .striped(true)
        .num_columns(6)
        .show(ui, |ui| {
            for head in [
                "node",
                "statusword / state",
                "NMT",
                "EMCY",
                "TPDO missed / late",
                "heartbeats · cmd / effort",
            ] {
                ui.label(RichText::new(head).small());
            }
            ui.end_row();
            for d in &report.drives {
                ui.label(RichText::new(d.node.to_string()).small());
                ui.colored_label(
                    state_colour(d.state()),
                    RichText::new(d.state_text()).small(),
                );
                ui.label(RichText::new(d.nmt.map_or("-".into(), |n| format!("{n:?}"))).small());
                let emcy_colour = match d.last_emcy {
                    Some((code, _)) if code != 0 => ERROR_RED,
                    _ => ui.visuals().text_color(),
                };
                ui.colored_label(emcy_colour, RichText::new(d.emcy_text()).small());
                let missed_colour = if d.tpdo_missed_in_a_row > 0 {
                    ERROR_RED
                } else if d.tpdo_missed_total + d.tpdo_late_total > 0 {
                    PENDING_AMBER
                } else {
                    ui.visuals().text_color()
                };
                ui.colored_label(
                    missed_colour,
                    RichText::new(format!(
                        "{} now, {} in all / {} late",
                        d.tpdo_missed_in_a_row, d.tpdo_missed_total, d.tpdo_late_total
                    ))
                    .small(),
                );
                ui.label(
                    RichText::new(format!(
                        "{} · {} / {}",
                        d.heartbeats, d.last_command, d.effort_actual
                    ))
                    .small(),
                );
                ui.end_row();
            }
        });
    let c = &report.counters;
    ui.label(
        RichText::new(format!(
            "bus: {} SYNC cycles, {} TPDOs missed, {} late, {} EMCY frames, {} heartbeats, {} foreign / {} garbled / {} other frames, {} commands clamped to the current limit{}",
            c.cycles,
            c.tpdo_missed,
            c.tpdo_late,
            c.emcy_frames,
            c.heartbeats,
            c.foreign_frames,
            c.garbled_frames,
            c.other_frames,
            c.clamped_commands,
            if report.faulted { "; the plant holds a latched fault" } else { "" }
        ))
        .small()
        .weak(),
    );
}
