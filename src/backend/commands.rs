//! Command handling between periods: run control, gains, algorithm, scenario, e-stop.

use super::messages::{Command, Event, GainChange, Pacing, RunState};
use super::worker::{Consumer, Worker};
use crate::control::{GainError, GainId, Gains};
use crate::engine::FaultCause;
use crate::plant::{Lifecycle, Plant, PlantError};
use crate::scenario::DemandSpec;

impl<P: Plant<N>, const N: usize> Worker<P, N> {
    pub(super) fn handle(&mut self, cmd: Command<N>) {
        match cmd {
            Command::Start => self.start(),
            Command::Pause => self.pause(),
            Command::Resume => self.resume(),
            Command::Stop => self.stop(),
            Command::Reset => {
                self.flush_block();
                self.reset_states();
            }
            Command::SetGains(changes) => self.set_gains(&changes),
            Command::SetAllGains(gains) => self.set_gains(&gains.entries()),
            Command::SetAlgorithm(algorithm) => {
                self.engine.controller_mut().set_algorithm(algorithm);
                self.scenario.algorithm = algorithm;
                let k = self.k();
                self.emit(Event::AlgorithmChanged { k, algorithm });
            }
            Command::SetDemand(spec) => self.set_demand(*spec),
            Command::SetScenario(scenario) => self.set_scenario(*scenario),
            Command::SetTwinModel(model) => match &mut self.twin {
                Some(twin) => {
                    twin.set_twin_model(model.beside_bus());
                    let (k, epoch) = (self.k(), self.epoch);
                    self.emit(Event::TwinModelChanged { k, epoch });
                }
                None => self.refuse(
                    "set twin model",
                    "no sim twin runs beside this plant (only the CAN arm has one)".into(),
                ),
            },
            Command::SetDisturbance(enabled) => {
                match self.engine.plant_mut().set_disturbance(enabled) {
                    Ok(()) => {
                        self.scenario.disturbance.enabled = enabled;
                        let k = self.k();
                        self.emit(Event::DisturbanceChanged { k, enabled });
                    }
                    Err(e) => self.refuse("set disturbance", e.to_string()),
                }
            }
            Command::SetEndAction(action) => self.end_action = action,
            Command::EStop => {
                self.engine.plant_mut().estop();
                self.fault(FaultCause::EStop);
            }
            Command::ClearFault => {
                if self.state == RunState::Faulted {
                    self.engine.plant_mut().clear_estop();
                    self.set_state(RunState::Stopped);
                    self.emit(Event::FaultCleared);
                } else {
                    self.refuse("clear fault", "there is no fault to clear".into());
                }
            }
            Command::Step(n) => {
                if self.pacing != Pacing::Stepped {
                    return self.refuse("step", "the loop is not in stepped pacing".into());
                }
                for _ in 0..n {
                    if self.state != RunState::Running {
                        break;
                    }
                    self.one_period();
                }
                self.flush_block();
            }
            Command::Subscribe(options, tx) => self.consumers.push(Consumer {
                options,
                tx,
                dropped_samples: 0,
                reported_at_k: None,
            }),
            Command::SubscribeEvents(tx) => self.event_subscribers.push(tx),
            Command::Ping(id) => {
                self.flush_block();
                self.emit(Event::Pong(id));
            }
            Command::Shutdown => self.shutdown = true,
        }
    }

    fn refuse(&mut self, command: &str, reason: String) {
        self.emit(Event::Refused {
            command: command.into(),
            reason,
        });
    }

    fn activate_plant(&mut self) -> Result<(), PlantError> {
        let plant = self.engine.plant_mut();
        if plant.lifecycle() == Lifecycle::Unconfigured {
            plant.configure()?;
        }
        plant.activate()
    }

    fn start(&mut self) {
        match self.state {
            RunState::Running => self.refuse("start", "already running".into()),
            RunState::Faulted => self.refuse("start", "clear the fault first".into()),
            RunState::Paused => self.resume(),
            RunState::Idle | RunState::Stopped => {
                if self.state == RunState::Stopped {
                    // A fresh run, as in a simulator: back to the initial state.
                    self.reset_states();
                }
                match self.activate_plant() {
                    Ok(()) => self.set_state(RunState::Running),
                    Err(e) => self.fault(FaultCause::Plant(e.to_string())),
                }
            }
        }
    }

    fn pause(&mut self) {
        if self.state != RunState::Running {
            return self.refuse("pause", format!("not running ({:?})", self.state));
        }
        self.flush_block();
        self.make_safe();
        self.set_state(RunState::Paused);
    }

    fn resume(&mut self) {
        if self.state != RunState::Paused {
            return self.refuse("resume", format!("not paused ({:?})", self.state));
        }
        match self.activate_plant() {
            Ok(()) => self.set_state(RunState::Running),
            Err(e) => self.fault(FaultCause::Plant(e.to_string())),
        }
    }

    fn stop(&mut self) {
        match self.state {
            RunState::Running | RunState::Paused => {
                self.flush_block();
                self.make_safe();
                self.set_state(RunState::Stopped);
            }
            other => self.refuse("stop", format!("not running ({other:?})")),
        }
    }

    /// Estimates, filters and the plant back to their initial values; a new epoch.
    pub(super) fn reset_states(&mut self) {
        let plant_note = self.engine.restart().err();
        if let Some(twin) = &mut self.twin {
            twin.restart();
        }
        self.epoch += 1;
        let epoch = self.epoch;
        let scenario = Box::new(self.scenario.clone());
        self.emit(Event::Reset { epoch, scenario });
        if let Some(e) = plant_note {
            self.refuse("reset the plant", e.to_string());
        }
    }

    /// Applies any subset of gain entries as one change, or rejects it whole. The event
    /// names every entry that changed (none changed: no event).
    fn set_gains(&mut self, changes: &[(GainId, f64)]) {
        let mut gains: Gains<N> = *self.engine.controller().gains();
        let mut applied = Vec::with_capacity(changes.len());
        for &(id, value) in changes {
            let old = gains.get(id).unwrap_or(f64::NAN);
            if let Err(e) = gains.set(id, value) {
                return self.reject(e);
            }
            // What was stored ("-0" is stored as 0).
            let new = gains.get(id).unwrap_or(value);
            if old != new {
                applied.push(GainChange { id, old, new });
            }
        }
        match self.engine.controller_mut().set_gains(gains) {
            Ok(warnings) => {
                self.scenario.gains = gains;
                if applied.is_empty() {
                    return;
                }
                let (k, epoch) = (self.k(), self.epoch);
                self.emit(Event::GainsApplied {
                    k,
                    epoch,
                    changes: applied,
                    warnings: warnings.iter().map(|w| w.to_string()).collect(),
                });
            }
            Err(e) => self.reject(e),
        }
    }

    fn reject(&mut self, e: GainError) {
        self.emit(Event::GainsRejected {
            id: e.id(),
            reason: e.to_string(),
        });
    }

    /// A new demand from the next period on, or a refusal naming the bad field.
    fn set_demand(&mut self, spec: DemandSpec) {
        match spec.build::<N>() {
            Ok(demand) => {
                self.engine.set_demand(demand.clone());
                self.scenario.demand = demand;
                self.scenario.demand_spec = spec.clone();
                let k = self.k();
                self.emit(Event::DemandChanged {
                    k,
                    demand: Box::new(spec),
                });
            }
            Err(e) => self.refuse("set demand", e.to_string()),
        }
    }

    /// A whole new scenario: its controller, demand, plant settings and limits; resets.
    fn set_scenario(&mut self, scenario: crate::scenario::Scenario<N>) {
        let controller = match scenario.controller() {
            Ok((c, _)) => c,
            Err(e) => return self.reject(e),
        };
        // The plant takes the new arm and rate, and `Limited` the new limits.
        if let Err(e) = self.engine.plant_mut().apply_scenario(&scenario) {
            return self.refuse("set scenario", e.to_string());
        }
        self.flush_block();
        self.engine.replace(controller, scenario.demand.clone());
        self.engine
            .watch_estimates(std::array::from_fn(|i| scenario.arm.masses_kg[i]));
        if let Some(twin) = &mut self.twin {
            twin.set_scenario(&scenario);
        }
        let (name, rate_hz) = (scenario.name.clone(), scenario.rate_hz);
        self.scenario = scenario;
        self.epoch += 1;
        let epoch = self.epoch;
        self.emit(Event::ScenarioChanged { name, rate_hz });
        let scenario = Box::new(self.scenario.clone());
        self.emit(Event::Reset { epoch, scenario });
    }
}
