//! The plant-side effects of a real joint and drive, as a scenario sets them: the joints'
//! friction and reflected inertia ([`JointModel`]), the drive's torque scale, unit, lag
//! and delay ([`DriveEffects`]) and the sensor's encoder counts, velocity filter and noise
//! ([`SensorEffects`]). Each is off by default, and then the simulated arm is the paper's.
//!
//! Pure data. Only the simulated plant applies them; the controller's model stays the
//! nominal arm and never sees them.

use crate::model::JointModel;

/// The longest transport delay, in whole control periods.
pub const MAX_DELAY_PERIODS: usize = 2;

/// What the drive does to the torque it is sent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveEffects<const N: usize> {
    /// The real torque over the commanded one, per joint (a torque-constant or gear-ratio
    /// error); 1 is exact.
    pub torque_scale: [f64; N],
    /// The drive's torque unit at the joint (N·m): the command is rounded to a multiple of
    /// it. 0 is a continuous command.
    pub torque_quantum_nm: [f64; N],
    /// The current loop's first-order time constant (s); 0 is an instant loop.
    pub current_lag_s: [f64; N],
    /// A command computed at sample k acts from sample k + d (0 ..= [`MAX_DELAY_PERIODS`]).
    pub delay_periods: usize,
}

impl<const N: usize> DriveEffects<N> {
    /// An ideal drive.
    pub const IDEAL: Self = Self {
        torque_scale: [1.0; N],
        torque_quantum_nm: [0.0; N],
        current_lag_s: [0.0; N],
        delay_periods: 0,
    };

    pub fn is_ideal(&self) -> bool {
        *self == Self::IDEAL
    }
}

/// What the sensor does to the measured joint state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorEffects<const N: usize> {
    /// Encoder counts per joint revolution: the measured q is a whole number of counts.
    /// 0 is an exact reading.
    pub counts_per_rev: [u32; N],
    /// When set, q̇ is the CAN plant's low-pass filtered backward difference of the
    /// measured q with this cutoff (Hz); when `None`, q̇ is read exactly (plus noise).
    pub velocity_cutoff_hz: Option<f64>,
    /// The standard deviation of white Gaussian noise on each measured q (rad).
    pub noise_q_rad: [f64; N],
    /// The same on each exactly read q̇ (rad/s); unused with a filtered velocity.
    pub noise_qdot_rad_s: [f64; N],
    /// The noise generator's seed.
    pub noise_seed: u64,
}

impl<const N: usize> SensorEffects<N> {
    /// An exact sensor.
    pub const IDEAL: Self = Self {
        counts_per_rev: [0; N],
        velocity_cutoff_hz: None,
        noise_q_rad: [0.0; N],
        noise_qdot_rad_s: [0.0; N],
        noise_seed: 0,
    };

    pub fn is_ideal(&self) -> bool {
        // The seed alone changes nothing.
        Self {
            noise_seed: 0,
            ..*self
        } == Self::IDEAL
    }
}

/// Every plant-side effect of a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmEffects<const N: usize> {
    pub joints: JointModel<N>,
    pub drive: DriveEffects<N>,
    pub sensor: SensorEffects<N>,
}

impl<const N: usize> Default for ArmEffects<N> {
    fn default() -> Self {
        Self::IDEAL
    }
}

impl<const N: usize> ArmEffects<N> {
    /// The paper's arm: no effects at all.
    pub const IDEAL: Self = Self {
        joints: JointModel::IDEAL,
        drive: DriveEffects::IDEAL,
        sensor: SensorEffects::IDEAL,
    };

    pub fn is_ideal(&self) -> bool {
        self.joints.is_ideal() && self.drive.is_ideal() && self.sensor.is_ideal()
    }
}
