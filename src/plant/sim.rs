//! [`SimPlant`]: the simulated arm (RK4, τ and Td held) behind the [`Plant`] trait.

use super::{Lifecycle, Plant, PlantError};
use crate::control::Measurement;
use crate::model::VecN;
use crate::scenario::Scenario;
use crate::sim::{SimArm, SimError};

/// The simulated arm as a plant. Each `write` integrates one period of `dt_secs`.
#[derive(Debug, Clone)]
pub struct SimPlant<const N: usize> {
    arm: SimArm<N>,
    dt_secs: f64,
    /// Periods integrated since the start or the last reset.
    k: u64,
    lifecycle: Lifecycle,
    last_td_nm: VecN<N>,
}

impl<const N: usize> SimPlant<N> {
    /// The simulated arm of a scenario, at its initial state and rate.
    pub fn from_scenario(scenario: &Scenario<N>) -> Self {
        Self::new(SimArm::from_scenario(scenario), scenario.dt_secs())
    }

    pub fn new(arm: SimArm<N>, dt_secs: f64) -> Self {
        Self {
            arm,
            dt_secs,
            k: 0,
            lifecycle: Lifecycle::Unconfigured,
            last_td_nm: VecN::<N>::zeros(),
        }
    }

    pub fn arm(&self) -> &SimArm<N> {
        &self.arm
    }
}

impl<const N: usize> Plant<N> for SimPlant<N> {
    fn describe(&self) -> String {
        format!(
            "simulated arm ({N} joints, RK4 at {} Hz, disturbance {})",
            1.0 / self.dt_secs,
            if self.arm.disturbance().enabled {
                "on"
            } else {
                "off"
            }
        )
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
            Lifecycle::Unconfigured => Err(PlantError::NotActive(Lifecycle::Unconfigured)),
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

    fn read(&mut self) -> Result<Measurement<N>, PlantError> {
        Ok(self.arm.measure())
    }

    fn write(&mut self, tau_nm: &VecN<N>) -> Result<(), PlantError> {
        if self.lifecycle != Lifecycle::Active {
            return Err(PlantError::NotActive(self.lifecycle));
        }
        let t_s = self.k as f64 * self.dt_secs;
        self.last_td_nm = self
            .arm
            .advance(tau_nm, t_s, self.dt_secs)
            .map_err(|e| match e {
                SimError::ArmDiverged => PlantError::NonFinite("arm state"),
                SimError::Controller(_) => PlantError::NonFinite("controller output"),
            })?;
        self.k += 1;
        Ok(())
    }

    fn halt(&mut self) {
        // A simulated arm holds no energy source of its own: it is frozen while halted
        // because the backend stops stepping it.
        self.last_td_nm = VecN::<N>::zeros();
    }

    fn reset(&mut self) -> Result<(), PlantError> {
        self.arm.reset();
        self.k = 0;
        self.last_td_nm = VecN::<N>::zeros();
        Ok(())
    }

    fn disturbance_nm(&self) -> VecN<N> {
        self.last_td_nm
    }

    fn set_disturbance(&mut self, enabled: bool) -> Result<(), PlantError> {
        self.arm.set_disturbance_enabled(enabled);
        Ok(())
    }

    fn apply_scenario(&mut self, scenario: &Scenario<N>) -> Result<(), PlantError> {
        self.arm = SimArm::from_scenario(scenario);
        self.dt_secs = scenario.dt_secs();
        self.k = 0;
        self.last_td_nm = VecN::<N>::zeros();
        Ok(())
    }
}
