//! [`RecordedPlant`]: a recorded session's samples played back as a plant, so a replay
//! steps the one [`crate::engine::Engine`] period: each read is the next recorded
//! measurement, and the torque applied is the recorded one (the arm's motion is the
//! recording's, whatever the replayed law commands).

use crate::control::Measurement;
use crate::model::VecN;
use crate::plant::{Lifecycle, Plant, PlantError};
use crate::sample::Sample;
use crate::scenario::Scenario;

/// One epoch's samples as a plant, read in order.
#[derive(Debug, Clone)]
pub struct RecordedPlant<'a, const N: usize> {
    samples: &'a [Sample<N>],
    /// The index of the next sample to read.
    next: usize,
    lifecycle: Lifecycle,
}

impl<'a, const N: usize> RecordedPlant<'a, N> {
    pub fn new(samples: &'a [Sample<N>]) -> Self {
        Self {
            samples,
            next: 0,
            lifecycle: Lifecycle::Unconfigured,
        }
    }

    /// The sample the last read returned.
    fn current(&self) -> Option<&Sample<N>> {
        self.next.checked_sub(1).and_then(|i| self.samples.get(i))
    }
}

impl<const N: usize> Plant<N> for RecordedPlant<'_, N> {
    fn describe(&self) -> String {
        "a recorded session, played back".into()
    }
    fn lifecycle(&self) -> Lifecycle {
        self.lifecycle
    }
    fn configure(&mut self) -> Result<(), PlantError> {
        if self.lifecycle == Lifecycle::Unconfigured {
            self.lifecycle = Lifecycle::Inactive;
        }
        Ok(())
    }
    fn activate(&mut self) -> Result<(), PlantError> {
        match self.lifecycle {
            Lifecycle::Unconfigured => Err(PlantError::NotActive(self.lifecycle)),
            _ => {
                self.lifecycle = Lifecycle::Active;
                Ok(())
            }
        }
    }
    fn deactivate(&mut self) -> Result<(), PlantError> {
        if self.lifecycle == Lifecycle::Active {
            self.lifecycle = Lifecycle::Inactive;
        }
        Ok(())
    }

    /// The next recorded measurement.
    fn read(&mut self) -> Result<Measurement<N>, PlantError> {
        let sample = self
            .samples
            .get(self.next)
            .ok_or(PlantError::Unsupported("reading past the recording's end"))?;
        self.next += 1;
        Ok(sample.measurement())
    }

    /// Takes the replayed torque and discards it: the recorded one was applied.
    fn write(&mut self, _tau_nm: &VecN<N>) -> Result<(), PlantError> {
        match self.lifecycle {
            Lifecycle::Active => Ok(()),
            other => Err(PlantError::NotActive(other)),
        }
    }

    /// The recorded torque of the sample just read.
    fn applied_torque_nm(&self, written_nm: &VecN<N>) -> VecN<N> {
        self.current().map_or(*written_nm, |s| s.tau_nm)
    }

    fn halt(&mut self) {}

    fn reset(&mut self) -> Result<(), PlantError> {
        self.next = 0;
        Ok(())
    }

    fn disturbance_nm(&self) -> VecN<N> {
        self.current().map_or(VecN::<N>::zeros(), |s| s.td_nm)
    }

    fn apply_scenario(&mut self, _scenario: &Scenario<N>) -> Result<(), PlantError> {
        Err(PlantError::Unsupported("a new scenario on a recording"))
    }
}
