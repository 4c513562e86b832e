//! How each backend event changes the GUI's picture of the run: the confirmed gains and
//! their history entry (a drag's steps folded into one), the run state and faults, the
//! scenario, demand and law, and the event log's line for it.

use super::{FAULT_LOG_LEN, FaultMark, GAIN_LOG_LEN, GainLogEntry, RunClock, Session};
use crate::backend::{Event, RunState};
use crate::gui::style::ARROW;

impl Session {
    /// Applies one backend event to the GUI's picture.
    pub fn on_event(&mut self, event: Event<2>) {
        let dt_s = self.scenario.dt_secs();
        let at = match &event {
            Event::StateChanged { k, .. }
            | Event::Fault { k, .. }
            | Event::AlgorithmChanged { k, .. }
            | Event::DemandChanged { k, .. }
            | Event::DisturbanceChanged { k, .. } => self.at_k(*k),
            Event::GainsApplied { k, epoch, .. }
            | Event::RunComplete { k, epoch }
            | Event::TwinModelChanged { k, epoch } => RunClock {
                epoch: *epoch,
                t_s: *k as f64 * dt_s,
            },
            Event::Reset { epoch, .. } => RunClock {
                epoch: *epoch,
                t_s: 0.0,
            },
            _ => self.now(),
        };
        let text = match &event {
            Event::Pong(_) => return,
            Event::Drives(report) => {
                let changes = crate::gui::drive_log::changes(self.drives.as_ref(), report);
                self.drives = Some(*report);
                if changes.is_empty() {
                    return;
                }
                changes.join("; ")
            }
            Event::Ready { plant, rate_hz } => {
                self.plant_description = plant.clone();
                format!("ready: {plant} at {rate_hz} Hz")
            }
            Event::StateChanged { from, to, .. } => {
                self.state = *to;
                if *to != RunState::Faulted {
                    self.fault = None;
                }
                format!("{from:?} {ARROW} {to:?}")
            }
            Event::GainsApplied {
                k,
                epoch,
                changes,
                warnings,
            } => {
                for c in changes {
                    let _ = self.confirmed.set(c.id, c.new);
                }
                self.scenario.gains = self.confirmed;
                self.last_rejection = None;
                let source = self.take_source(changes);
                if source.is_none() && self.merge_into_last(*epoch, changes) {
                    // A drag's later steps: the log says where it ended up.
                    if let Some(last) = self.gain_log.back() {
                        let text = format!("applied: {}", last.summary());
                        if let Some(e) = self
                            .event_log
                            .iter_mut()
                            .rev()
                            .find(|(_, t)| t.starts_with("applied: "))
                        {
                            e.1 = text;
                        }
                    }
                    return;
                }
                let now = self.wall_s();
                let dragged =
                    source.is_none() && self.merge_until_s.is_some_and(|until| now <= until);
                let entry = GainLogEntry {
                    dragged,
                    wall_s: self.wall_s(),
                    epoch: *epoch,
                    k: *k,
                    t_epoch_s: *k as f64 * self.scenario.dt_secs(),
                    changes: changes.clone(),
                    warnings: warnings.clone(),
                    gains_after: self.confirmed,
                    source,
                };
                let text = format!("applied: {}", entry.summary());
                self.gain_log.push_back(entry);
                while self.gain_log.len() > GAIN_LOG_LEN {
                    self.gain_log.pop_front();
                }
                text
            }
            Event::GainsRejected { id, reason } => {
                let id = Some(*id);
                self.pending_source = None;
                self.desired = self.confirmed;
                if self.pending_scenario.take().is_some() {
                    self.last_error = Some(format!("scenario refused: {reason}"));
                    self.arm_scenario_changed();
                }
                self.last_rejection = Some((id, reason.clone()));
                format!("rejected: {reason}")
            }
            Event::AlgorithmChanged { algorithm, .. } => {
                self.scenario.algorithm = *algorithm;
                self.algorithm_desired = *algorithm;
                format!("algorithm {algorithm}")
            }
            Event::DemandChanged { demand, .. } => {
                if let Ok(d) = demand.build::<2>() {
                    self.scenario.demand = d;
                    self.scenario.demand_spec = (**demand).clone();
                }
                "demand changed".to_string()
            }
            Event::DisturbanceChanged { enabled, .. } => {
                self.scenario.disturbance.enabled = *enabled;
                format!("disturbance {}", if *enabled { "on" } else { "off" })
            }
            Event::ScenarioChanged { name, rate_hz } => {
                // The new scenario's masses and rate apply to the metrics from here.
                self.metrics_epoch = None;
                if let Some(s) = self.pending_scenario.take() {
                    self.confirmed = s.gains;
                    self.desired = s.gains;
                    self.algorithm_desired = s.algorithm;
                    self.scenario = s;
                }
                self.arm_scenario_changed();
                format!("scenario '{name}' at {rate_hz} Hz")
            }
            Event::TwinModelChanged { k, epoch } => {
                if let Some(c) = self.arm_override.as_mut().and_then(|o| o.twin.as_mut()) {
                    c.confirmed(*epoch, *k);
                }
                "the sim twin took the new arm".into()
            }
            Event::Reset { epoch, .. } => format!("reset: epoch {epoch}"),
            Event::Fault { k, cause } => {
                self.fault_log.push_back(FaultMark {
                    epoch: self.epoch,
                    t_epoch_s: *k as f64 * self.scenario.dt_secs(),
                    cause: cause.clone(),
                });
                while self.fault_log.len() > FAULT_LOG_LEN {
                    self.fault_log.pop_front();
                }
                self.fault = Some(cause.clone());
                self.state = RunState::Faulted;
                format!("FAULT: {cause}")
            }
            Event::FaultCleared => {
                self.fault = None;
                "fault cleared".into()
            }
            Event::RunComplete { .. } => "run complete".to_string(),
            Event::TelemetryDropped {
                consumer,
                dropped_samples_total,
            } => {
                self.telemetry_drop_reports += 1;
                format!("telemetry dropped ({consumer}): {dropped_samples_total} samples so far")
            }
            Event::Refused { command, reason } => {
                if command == "set scenario" {
                    self.pending_scenario = None;
                    self.arm_scenario_changed();
                }
                if command == "set twin model" {
                    self.arm_override = None;
                }
                self.last_error = Some(format!("{command} refused: {reason}"));
                format!("{command} refused: {reason}")
            }
            Event::ShutdownAck => "backend stopped".into(),
            Event::Crashed { message } => {
                self.last_error = Some(format!("backend crashed: {message}"));
                format!("backend crashed: {message}")
            }
        };
        self.log_event_at(at, text);
    }
}
