//! The simulated arm: [`SimArm`], the true arm with its disturbance and the paper's
//! stepping (one RK4 step per control period with τ and Td held, SPEC §7 step 6), and
//! [`SimPlant`], that arm behind the [`Plant`] trait. The virtual CAN drives move the same
//! `SimArm`.

use super::{Lifecycle, Plant, PlantError};
use crate::control::Measurement;
use crate::model::{ArmModel, ArmState, VecN, rk4_step};
use crate::scenario::{BandLimitedNoise, DisturbanceSpec, Scenario};

/// Why a simulated step could not be taken.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("the simulated arm's state became non-finite or its mass matrix singular")]
    ArmDiverged,
}

/// The true arm with its disturbance and integrated state.
#[derive(Debug, Clone)]
pub struct SimArm<const N: usize> {
    pub arm: ArmModel<N>,
    noise: BandLimitedNoise<N>,
    state: ArmState<N>,
    initial: ArmState<N>,
}

impl<const N: usize> SimArm<N> {
    pub fn new(
        arm: ArmModel<N>,
        initial: ArmState<N>,
        disturbance: DisturbanceSpec,
        seed: u64,
    ) -> Self {
        Self {
            arm,
            noise: BandLimitedNoise::new(disturbance, seed),
            state: initial,
            initial,
        }
    }

    /// The arm of a scenario at its initial state.
    pub fn from_scenario(s: &Scenario<N>) -> Self {
        let initial = ArmState {
            q_rad: s.initial_q_rad(),
            qdot_rad_s: s.initial.qdot_rad_s,
        };
        Self::new(s.arm, initial, s.disturbance, s.seed)
    }

    pub fn state(&self) -> &ArmState<N> {
        &self.state
    }

    /// Puts the arm in `state` (the sim twin's reset to a measured state).
    pub fn set_state(&mut self, state: ArmState<N>) {
        self.state = state;
    }

    /// Back to the initial state; the noise replays from its start.
    pub fn reset(&mut self) {
        self.state = self.initial;
        self.noise.at(0.0);
    }

    pub fn set_disturbance_enabled(&mut self, enabled: bool) {
        self.noise.set_enabled(enabled);
    }

    pub fn disturbance(&self) -> &DisturbanceSpec {
        self.noise.spec()
    }

    /// The exact joint state, as an ideal sensor reads it.
    pub fn measure(&self) -> Measurement<N> {
        Measurement {
            q_rad: self.state.q_rad,
            qdot_rad_s: self.state.qdot_rad_s,
        }
    }

    /// Integrates [t_s, t_s + dt] with τ and Td(t_s) held; returns the Td applied.
    pub fn advance(
        &mut self,
        tau_nm: &VecN<N>,
        t_s: f64,
        dt_secs: f64,
    ) -> Result<VecN<N>, SimError> {
        let td = self.noise.at(t_s);
        let next =
            rk4_step(&self.arm, &self.state, tau_nm, &td, dt_secs).ok_or(SimError::ArmDiverged)?;
        let finite = |v: &VecN<N>| v.iter().all(|x| x.is_finite());
        if !finite(&next.q_rad) || !finite(&next.qdot_rad_s) {
            return Err(SimError::ArmDiverged);
        }
        self.state = next;
        Ok(td)
    }
}

/// The simulated arm as a plant. Each `write` integrates one control period.
#[derive(Debug, Clone)]
pub struct SimPlant<const N: usize> {
    arm: SimArm<N>,
    rate_hz: f64,
    /// Periods integrated since the start or the last reset.
    k: u64,
    lifecycle: Lifecycle,
    last_td_nm: VecN<N>,
}

impl<const N: usize> SimPlant<N> {
    /// The simulated arm of a scenario, at its initial state and rate.
    pub fn from_scenario(scenario: &Scenario<N>) -> Self {
        Self::new(SimArm::from_scenario(scenario), scenario.rate_hz)
    }

    /// `arm` stepped at `rate_hz` (one period per write).
    pub fn new(arm: SimArm<N>, rate_hz: f64) -> Self {
        Self {
            arm,
            rate_hz,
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
            self.rate_hz,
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
        // The same sample clock as the engine's: t_k = k / f_c, exact at every sample.
        let t_s = self.k as f64 / self.rate_hz;
        self.last_td_nm = self
            .arm
            .advance(tau_nm, t_s, 1.0 / self.rate_hz)
            .map_err(|SimError::ArmDiverged| PlantError::NonFinite("arm state"))?;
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

    /// Simulated time just slips behind the wall clock.
    fn deadlines_matter(&self) -> bool {
        false
    }

    fn apply_scenario(&mut self, scenario: &Scenario<N>) -> Result<(), PlantError> {
        self.arm = SimArm::from_scenario(scenario);
        self.rate_hz = scenario.rate_hz;
        self.k = 0;
        self.last_td_nm = VecN::<N>::zeros();
        Ok(())
    }
}
