//! The simulated arm: [`SimArm`], the true arm with its disturbance, its joints' friction
//! and reflected inertia, and the paper's stepping (one RK4 step per control period with τ
//! and Td held, SPEC §7 step 6), and [`SimPlant`], that arm behind the [`Plant`] trait with
//! a simulated drive ([`SimDrive`]) on its write path and sensor ([`SimSensor`]) on its
//! read path. The virtual CAN drives move the same `SimArm`.

use super::{Lifecycle, Plant, PlantError, SimDrive, SimSensor};
use crate::control::Measurement;
use crate::model::{ArmModel, ArmState, JointModel, VecN, rk4_step_joints};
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
    /// The joints' friction and reflected inertia, which only the true arm has.
    joints: JointModel<N>,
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
            joints: JointModel::IDEAL,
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
        Self::new(s.arm, initial, s.disturbance, s.seed).with_joints(s.effects.joints)
    }

    /// This arm with `joints` (friction and reflected inertia) instead of ideal ones.
    pub fn with_joints(mut self, joints: JointModel<N>) -> Self {
        self.joints = joints;
        self
    }

    pub fn joints(&self) -> &JointModel<N> {
        &self.joints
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
        let next = rk4_step_joints(&self.arm, &self.joints, &self.state, tau_nm, &td, dt_secs)
            .ok_or(SimError::ArmDiverged)?;
        let finite = |v: &VecN<N>| v.iter().all(|x| x.is_finite());
        if !finite(&next.q_rad) || !finite(&next.qdot_rad_s) {
            return Err(SimError::ArmDiverged);
        }
        self.state = next;
        Ok(td)
    }
}

/// The simulated arm as a plant. Each `write` passes the command through the drive and
/// integrates one control period; `read` gives the sensor's reading of the state since.
#[derive(Debug, Clone)]
pub struct SimPlant<const N: usize> {
    arm: SimArm<N>,
    drive: SimDrive<N>,
    sensor: SimSensor<N>,
    /// The sensor's reading of the current state.
    measured: Measurement<N>,
    /// The torque the joints got over the last period, after the drive (N·m).
    joint_torque_nm: VecN<N>,
    rate_hz: f64,
    /// Periods integrated since the start or the last reset.
    k: u64,
    lifecycle: Lifecycle,
    last_td_nm: VecN<N>,
}

impl<const N: usize> SimPlant<N> {
    /// The simulated arm of a scenario, at its initial state and rate.
    pub fn from_scenario(scenario: &Scenario<N>) -> Self {
        let dt_secs = scenario.dt_secs();
        Self::with_effects(
            SimArm::from_scenario(scenario),
            scenario.rate_hz,
            SimDrive::new(scenario.effects.drive, dt_secs),
            SimSensor::new(scenario.effects.sensor, dt_secs),
        )
    }

    /// `arm` stepped at `rate_hz` (one period per write), with an ideal drive and sensor.
    pub fn new(arm: SimArm<N>, rate_hz: f64) -> Self {
        let dt_secs = 1.0 / rate_hz;
        let drive = SimDrive::new(crate::scenario::DriveEffects::IDEAL, dt_secs);
        let sensor = SimSensor::new(crate::scenario::SensorEffects::IDEAL, dt_secs);
        Self::with_effects(arm, rate_hz, drive, sensor)
    }

    fn with_effects(
        arm: SimArm<N>,
        rate_hz: f64,
        drive: SimDrive<N>,
        sensor: SimSensor<N>,
    ) -> Self {
        let mut plant = Self {
            measured: arm.measure(),
            arm,
            drive,
            sensor,
            joint_torque_nm: VecN::<N>::zeros(),
            rate_hz,
            k: 0,
            lifecycle: Lifecycle::Unconfigured,
            last_td_nm: VecN::<N>::zeros(),
        };
        plant.measured = plant.sensor.measure(plant.arm.state());
        plant
    }

    pub fn arm(&self) -> &SimArm<N> {
        &self.arm
    }

    /// The torque the joints got over the last period, after the drive's delay, unit, lag
    /// and scale (N·m); what the controller commanded is the safety decorator's report.
    pub fn joint_torque_nm(&self) -> VecN<N> {
        self.joint_torque_nm
    }

    /// Whether any joint, drive or sensor effect is on (the arm is not the paper's).
    pub fn has_effects(&self) -> bool {
        !(self.arm.joints().is_ideal()
            && self.drive.effects().is_ideal()
            && self.sensor.effects().is_ideal())
    }

    /// Back to sample 0: drive and sensor at rest, the reading of the arm's state.
    fn restart_effects(&mut self) {
        self.drive.reset();
        self.sensor.reset();
        self.joint_torque_nm = VecN::<N>::zeros();
        self.measured = self.sensor.measure(self.arm.state());
    }
}

impl<const N: usize> Plant<N> for SimPlant<N> {
    fn describe(&self) -> String {
        format!(
            "simulated arm ({N} joints, RK4 at {} Hz, disturbance {}{})",
            self.rate_hz,
            if self.arm.disturbance().enabled {
                "on"
            } else {
                "off"
            },
            if self.has_effects() {
                ", joint/drive/sensor effects on"
            } else {
                ""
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
        Ok(self.measured)
    }

    fn write(&mut self, tau_nm: &VecN<N>) -> Result<(), PlantError> {
        if self.lifecycle != Lifecycle::Active {
            return Err(PlantError::NotActive(self.lifecycle));
        }
        // The same sample clock as the engine's: t_k = k / f_c, exact at every sample.
        let t_s = self.k as f64 / self.rate_hz;
        let joint_torque_nm = self.drive.torque_nm(tau_nm);
        self.last_td_nm = self
            .arm
            .advance(&joint_torque_nm, t_s, 1.0 / self.rate_hz)
            .map_err(|SimError::ArmDiverged| PlantError::NonFinite("arm state"))?;
        self.joint_torque_nm = joint_torque_nm;
        self.measured = self.sensor.measure(self.arm.state());
        self.k += 1;
        Ok(())
    }

    fn halt(&mut self) {
        // A simulated arm holds no energy source of its own: it is frozen while halted
        // because the backend stops stepping it. Its drive quick-stops: the commands in
        // flight are dropped and the current loop is at zero.
        self.last_td_nm = VecN::<N>::zeros();
        self.drive.reset();
        self.joint_torque_nm = VecN::<N>::zeros();
    }

    fn reset(&mut self) -> Result<(), PlantError> {
        self.arm.reset();
        self.k = 0;
        self.last_td_nm = VecN::<N>::zeros();
        self.restart_effects();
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
        self.drive = SimDrive::new(scenario.effects.drive, scenario.dt_secs());
        self.sensor = SimSensor::new(scenario.effects.sensor, scenario.dt_secs());
        self.k = 0;
        self.last_td_nm = VecN::<N>::zeros();
        self.restart_effects();
        Ok(())
    }
}
