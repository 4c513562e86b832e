//! How the recorder turns backend events into text log entries and gain steps, each at
//! the sample it refers to.

use super::session::format_gain;
use super::worker::{DeferredWhat, Worker, wall_now_s};
use crate::backend::{Event, RunState};
use crate::control::GainId;
use rerun::TextLogLevel;

impl<const N: usize> Worker<N> {
    /// Handles one event; `true` when it ends the run (stop, fault, end, shutdown).
    pub(super) fn handle_event(&mut self, event: Event<N>) -> bool {
        use DeferredWhat::{Algorithm, Gains, Scenario, Text};
        match event {
            Event::GainsApplied {
                k,
                epoch,
                changes,
                warnings,
            } => {
                if !changes.is_empty() {
                    let text: Vec<String> = changes
                        .iter()
                        .map(|c| {
                            format!(
                                "{} {} → {}",
                                c.id.symbol(),
                                format_gain(c.old),
                                format_gain(c.new)
                            )
                        })
                        .collect();
                    self.at_sample(
                        Some(epoch),
                        k,
                        Text(
                            format!("gains at sample {k}: {}", text.join(", ")),
                            TextLogLevel::INFO,
                        ),
                    );
                    let values: Vec<(GainId, f64)> =
                        changes.iter().map(|c| (c.id, c.new)).collect();
                    self.gain_changes.push((Some(epoch), k, values.clone()));
                    self.at_sample(Some(epoch), k, Gains(values));
                }
                for w in warnings {
                    self.at_sample(Some(epoch), k, Text(w, TextLogLevel::WARN));
                }
                false
            }
            // The drives' live state is for the GUI's CAN panel; its changes that matter
            // (a fault naming a node) arrive as a Fault event.
            Event::Drives(_) => false,
            Event::GainsRejected { id, reason } => {
                let text = format!("gain {id} rejected: {reason}");
                let (t, wall) = (self.time.now_s(), wall_now_s());
                self.push_text(t, wall, text, TextLogLevel::WARN);
                false
            }
            Event::AlgorithmChanged { k, algorithm } => {
                let text = format!("algorithm → {algorithm}");
                self.at_sample(None, k, Text(text, TextLogLevel::INFO));
                let index = crate::control::Algorithm::ALL
                    .iter()
                    .position(|a| *a == algorithm)
                    .unwrap_or(0);
                self.at_sample(None, k, Algorithm(index));
                false
            }
            Event::DemandChanged { k, demand } => {
                let text = format!(
                    "demand changed: {}",
                    serde_json::to_string(&demand).unwrap_or_else(|e| e.to_string())
                );
                self.at_sample(None, k, Text(text, TextLogLevel::INFO));
                false
            }
            Event::DisturbanceChanged { k, enabled } => {
                let text = format!("disturbance {}", if enabled { "on" } else { "off" });
                self.at_sample(None, k, Text(text, TextLogLevel::INFO));
                false
            }
            Event::ScenarioChanged { name, rate_hz } => {
                self.time.set_nominal_dt(1.0 / rate_hz);
                let text = format!("scenario → {name} at {rate_hz} Hz");
                let (t, wall) = (self.time.now_s(), wall_now_s());
                self.push_text(t, wall, text, TextLogLevel::INFO);
                false
            }
            Event::Ready { plant, rate_hz } => {
                self.time.set_nominal_dt(1.0 / rate_hz);
                let text = format!("backend ready: {plant} at {rate_hz} Hz");
                let (t, wall) = (self.time.now_s(), wall_now_s());
                self.push_text(t, wall, text, TextLogLevel::INFO);
                false
            }
            Event::Reset { epoch, scenario } => {
                self.event_epoch = Some(epoch);
                let text = format!("reset: estimates and states back to initial (epoch {epoch})");
                self.at_sample(Some(epoch), 0, Text(text, TextLogLevel::INFO));
                let toml = crate::config::scenario_to_toml(&scenario);
                self.at_sample(Some(epoch), 0, Scenario(toml));
                // The new epoch's gains are the scenario's (a new scenario brings its own):
                // restated at its first sample, before any change made at that sample.
                let values = scenario.gains.entries();
                self.gain_changes.push((Some(epoch), 0, values.clone()));
                self.at_sample(Some(epoch), 0, Gains(values));
                false
            }
            Event::Fault { k, cause } => {
                let text = format!("FAULT at sample {k}: {cause}");
                self.at_sample(None, k, Text(text, TextLogLevel::ERROR));
                true
            }
            Event::FaultCleared => {
                let (t, wall) = (self.time.now_s(), wall_now_s());
                self.push_text(t, wall, "fault cleared".into(), TextLogLevel::INFO);
                false
            }
            Event::StateChanged { from, to, k } => {
                let text = format!("state {from:?} → {to:?}");
                self.at_sample(None, k, Text(text, TextLogLevel::DEBUG));
                to == RunState::Stopped
            }
            Event::RunComplete { k, epoch } => {
                let text = format!("run complete at sample {k}");
                self.at_sample(Some(epoch), k, Text(text, TextLogLevel::INFO));
                false
            }
            Event::TelemetryDropped {
                consumer,
                dropped_samples_total,
            } => {
                let text =
                    format!("{consumer} fell behind: {dropped_samples_total} samples dropped");
                let (t, wall) = (self.time.now_s(), wall_now_s());
                self.push_text(t, wall, text, TextLogLevel::WARN);
                false
            }
            Event::Refused { command, reason } => {
                let text = format!("refused {command}: {reason}");
                let (t, wall) = (self.time.now_s(), wall_now_s());
                self.push_text(t, wall, text, TextLogLevel::WARN);
                false
            }
            Event::TwinModelChanged { k, epoch } => {
                let text = format!("the sim twin took another model at sample {k}");
                self.at_sample(Some(epoch), k, Text(text, TextLogLevel::INFO));
                false
            }
            Event::Pong(_) => false,
            Event::ShutdownAck => true,
            Event::Crashed { message } => {
                let text = format!("the backend crashed: {message}");
                let (t, wall) = (self.time.now_s(), wall_now_s());
                self.push_text(t, wall, text, TextLogLevel::CRITICAL);
                true
            }
        }
    }
}
