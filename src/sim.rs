//! The simulated arm and the paper's stepping scheme (SPEC §7): the controller runs at
//! rate f_c with forward-Euler states; the arm advances by one RK4 step per period with
//! τ and Td held. Pure: no threads or clocks; the backend's sim plant reuses [`SimArm`].

use crate::control::{Controller, GainError, GainWarning, Measurement, NonFinite};
use crate::model::{ArmModel, ArmState, VecN, rk4_step};
use crate::sample::Sample;
use crate::scenario::{BandLimitedNoise, Demand, DisturbanceSpec, Scenario};

/// Why a simulated step could not be taken.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Controller(#[from] NonFinite),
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

/// A whole closed-loop simulation of a scenario, stepped one control period at a time.
#[derive(Debug, Clone)]
pub struct Simulation<const N: usize> {
    pub arm: SimArm<N>,
    pub controller: Controller<N>,
    pub demand: Demand<N>,
    k: u64,
}

impl<const N: usize> Simulation<N> {
    /// Builds the simulation of a scenario; returns the paper's warnings on its gains.
    pub fn new(s: &Scenario<N>) -> Result<(Self, Vec<GainWarning>), GainError> {
        let (controller, warnings) = s.controller()?;
        let sim = Self {
            arm: SimArm::from_scenario(s),
            controller,
            demand: s.demand.clone(),
            k: 0,
        };
        Ok((sim, warnings))
    }

    /// The index of the next sample.
    pub fn k(&self) -> u64 {
        self.k
    }

    /// One control period (SPEC §7 steps 1–6).
    pub fn step(&mut self) -> Result<Sample<N>, SimError> {
        let dt = self.controller.dt_secs();
        let t_s = self.k as f64 * dt;
        let meas = self.arm.measure();
        let demand = self.demand.at(t_s);
        let out = self.controller.step(&meas, &demand)?;
        let td_nm = self.arm.advance(&out.tau_nm, t_s, dt)?;
        let sample = Sample {
            td_nm,
            ..Sample::from_step(self.k, t_s, &meas, &demand, &out)
        };
        self.k += 1;
        Ok(sample)
    }
}
