//! Run controls: the toolbar (Start, Pause, Stop, Reset, the E-STOP and Clear fault) and
//! the algorithm and end-of-run settings.
//!
//! Sends run commands through the [`Session`]; the state it shows is what the backend
//! reported. The E-STOP works from every state (also on the Escape key, see `mod.rs`).

use super::gains_panel::{ERROR_RED, OK_GREEN, PENDING_AMBER};
use super::session::Session;
use crate::backend::{Command, EndAction, RunState};
use crate::control::Algorithm;
use eframe::egui;
use egui::{Color32, RichText};

/// Width of the run buttons, and of the state label, in the toolbar (points).
pub const BUTTON_W: f32 = 64.0;
pub const STATE_W: f32 = 62.0;

/// The label of the e-stop button (tests find it by this name).
pub const ESTOP_LABEL: &str = "E-STOP";

/// The colour of a run state in the toolbar and status bar.
pub fn state_colour(state: RunState) -> Color32 {
    match state {
        RunState::Running => OK_GREEN,
        RunState::Paused | RunState::Stopped | RunState::Idle => PENDING_AMBER,
        RunState::Faulted => ERROR_RED,
    }
}

/// Run controls and run settings.
#[derive(Default)]
pub struct RunPanel;

impl RunPanel {
    /// The toolbar row: run controls and the e-stop.
    pub fn toolbar(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        ui.horizontal(|ui| {
            ui.heading("adaptune");
            ui.separator();
            let state = session.state;
            let faulted = state == RunState::Faulted;
            let start_text = if state == RunState::Paused {
                "Resume"
            } else {
                "Start"
            };
            // Fixed widths: whatever the state, the E-STOP stays where it is.
            let button = |text: &str| egui::Button::new(text).min_size(egui::vec2(BUTTON_W, 0.0));
            if ui
                .add_enabled(!faulted && state != RunState::Running, button(start_text))
                .on_hover_text("Start a run (a stopped run starts afresh); resumes when paused")
                .clicked()
            {
                session.command(Command::Start, "start");
            }
            if ui
                .add_enabled(state == RunState::Running, button("Pause"))
                .on_hover_text("Suspend stepping, keeping every state")
                .clicked()
            {
                session.command(Command::Pause, "pause");
            }
            if ui
                .add_enabled(
                    matches!(state, RunState::Running | RunState::Paused),
                    button("Stop"),
                )
                .on_hover_text("Stop the run; the next Start begins afresh")
                .clicked()
            {
                session.command(Command::Stop, "stop");
            }
            if ui
                .add(button("Reset"))
                .on_hover_text("Estimates, filters and the arm back to their initial values")
                .clicked()
            {
                session.command(Command::Reset, "reset");
            }
            ui.separator();
            super::gains_panel::fixed_width(ui, STATE_W, |ui| {
                ui.label(
                    RichText::new(format!("{state:?}"))
                        .color(state_colour(state))
                        .strong(),
                )
            });
            ui.separator();
            let estop = egui::Button::new(
                RichText::new(ESTOP_LABEL)
                    .color(Color32::WHITE)
                    .strong()
                    .size(20.0),
            )
            .fill(Color32::from_rgb(200, 20, 20))
            .min_size(egui::vec2(130.0, 34.0));
            if ui
                .add(estop)
                .on_hover_text("Zero torque and a fault, from any state (also the Escape key)")
                .clicked()
            {
                session.estop();
            }
            if ui
                .add_enabled(
                    faulted,
                    egui::Button::new("Clear fault").min_size(egui::vec2(BUTTON_W + 20.0, 0.0)),
                )
                .on_hover_text("Release the e-stop latch and leave the faulted state")
                .clicked()
            {
                session.command(Command::ClearFault, "clear fault");
            }
            if let Some(cause) = &session.fault {
                let text = RichText::new(format!("FAULT: {}", super::window::fault_short(cause)))
                    .color(ERROR_RED);
                ui.add(egui::Label::new(text).truncate())
                    .on_hover_text(format!("FAULT: {cause}"));
            }
        });
    }

    /// On the simulated arm, when the machine cannot keep up: "slower than real time:
    /// 93%". The simulation then slips behind the wall clock instead of faulting (a missed
    /// deadline carries no risk there); the CAN arm faults on an overrun storm instead.
    pub fn pace(ui: &mut egui::Ui, session: &Session, can_arm: bool) {
        let (actual, target) = (session.loop_stats.rate_hz, session.scenario.rate_hz);
        if let Some(text) = slower_than_real_time(can_arm, session.state, actual, target) {
            ui.label(RichText::new(text).color(super::gains_panel::PENDING_AMBER))
                .on_hover_text(
                    "This machine is not keeping up with the controller rate. The simulated \
                     arm's time slips behind the wall clock; no deadline is missed in \
                     simulated time, so the run does not fault. (The CAN arm faults on an \
                     overrun storm.)",
                );
        }
    }

    /// Algorithm and end-of-run settings (the plant selector is in `plant_panel`).
    pub fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session) {
        ui.horizontal(|ui| {
            ui.label(RichText::new("Algorithm").strong());
            for algorithm in Algorithm::ALL {
                let text = match algorithm {
                    Algorithm::Novel => "novel",
                    Algorithm::Gradient => "gradient",
                    Algorithm::Ls => "LS",
                };
                if ui
                    .selectable_label(session.algorithm_desired == algorithm, text)
                    .clicked()
                    && session.algorithm_desired != algorithm
                {
                    session.request_algorithm(algorithm);
                }
            }
            if session.algorithm_desired != session.scenario.algorithm {
                super::gains_panel::status_dot(ui, PENDING_AMBER, "sent; waiting for the backend");
            }
        });
        ui.horizontal(|ui| {
            ui.label(RichText::new("At the end").strong());
            let options = [
                (EndAction::Continue, "continue"),
                (EndAction::Loop, "loop"),
                (EndAction::Stop, "stop"),
            ];
            for (action, text) in options {
                if ui
                    .selectable_label(session.end_action == action, text)
                    .on_hover_text(format!(
                        "What happens after {} s: keep running, reset and run again, or stop",
                        session.scenario.duration_s
                    ))
                    .clicked()
                {
                    session.request_end_action(action);
                }
            }
        });
    }
}

/// The toolbar's words for a simulation running behind the wall clock, when it is more
/// than 2 % behind: "slower than real time: 93%".
pub fn slower_than_real_time(
    can_arm: bool,
    state: RunState,
    actual_hz: f64,
    target_hz: f64,
) -> Option<String> {
    let share = actual_hz / target_hz;
    (!can_arm && state == RunState::Running && actual_hz > 0.0 && share < 0.98)
        .then(|| format!("slower than real time: {:.0}%", 100.0 * share))
}
