//! Direct runs: a scenario on the simulated arm, stepped in the caller's thread as fast as
//! it goes, with no backend thread or channels. Sweeps and tests use this; it gives the
//! same samples, bit for bit, as the backend in as-fast-as-possible pacing.

use super::{Engine, FaultCause};
use crate::control::{GainError, GainWarning};
use crate::plant::{Limited, Plant, PlantError, SimPlant};
use crate::sample::Sample;
use crate::scenario::Scenario;
use std::ops::ControlFlow;

/// Why a direct run could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DirectError {
    #[error(transparent)]
    Gains(#[from] GainError),
    /// Not a `source`: the message already holds the plant's, so it is printed once.
    #[error("the simulated arm: {0}")]
    Plant(PlantError),
}

impl From<PlantError> for DirectError {
    fn from(e: PlantError) -> Self {
        DirectError::Plant(e)
    }
}

/// How a direct run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Every sample of the scenario's duration ran.
    Complete,
    /// The sink asked to stop.
    Stopped,
    /// Sample `k` faulted; the samples before it were delivered.
    Fault { k: u64, cause: FaultCause },
}

/// What a direct run did.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectRun {
    /// Samples delivered to the sink.
    pub samples: u64,
    pub outcome: Outcome,
    /// The paper's advice that the scenario's gains go against.
    pub warnings: Vec<GainWarning>,
}

/// The scenario's controller on its simulated arm, configured and active, at sample 0.
pub fn sim_engine<const N: usize>(
    scenario: &Scenario<N>,
) -> Result<(Engine<SimPlant<N>, N>, Vec<GainWarning>), DirectError> {
    let (controller, warnings) = scenario.controller()?;
    let mut plant = Limited::new(SimPlant::from_scenario(scenario), scenario.limits);
    plant.configure()?;
    plant.activate()?;
    let mut engine = Engine::new(plant, controller, scenario.demand.clone());
    engine.watch_estimates(std::array::from_fn(|i| scenario.arm.masses_kg[i]));
    Ok((engine, warnings))
}

/// Runs the scenario to its end (or a fault, or until `sink` breaks), handing every sample
/// to `sink`.
pub fn run_direct<const N: usize>(
    scenario: &Scenario<N>,
    mut sink: impl FnMut(&Sample<N>) -> ControlFlow<()>,
) -> Result<DirectRun, DirectError> {
    let (mut engine, warnings) = sim_engine(scenario)?;
    let total = scenario.sample_count();
    let mut outcome = Outcome::Complete;
    while engine.k() < total {
        let k = engine.k();
        match engine.period() {
            Ok(sample) => {
                if sink(&sample).is_break() {
                    outcome = Outcome::Stopped;
                    break;
                }
            }
            Err(cause) => {
                let plant = engine.plant_mut();
                plant.halt();
                // The simulated arm's deactivation cannot fail (it only sets its state);
                // should it ever, the fault still is the news, with both in its cause.
                let cause = match plant.deactivate() {
                    Ok(()) => cause,
                    Err(e) => {
                        FaultCause::Plant(format!("{cause}; deactivating the arm failed: {e}"))
                    }
                };
                outcome = Outcome::Fault { k, cause };
                break;
            }
        }
    }
    Ok(DirectRun {
        samples: engine.k(),
        outcome,
        warnings,
    })
}
