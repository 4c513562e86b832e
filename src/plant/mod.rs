//! The seam between controller and hardware: the [`Plant`] trait and its lifecycle.
//!
//! A plant reads the joint state at the start of a period and takes the torque for it.
//! The simulated arm ([`SimPlant`]) and the CANopen arm implement it; [`Limited`] wraps any
//! plant with the torque clamp, joint-range and velocity limits, and the e-stop. The
//! simulated arm's joint, drive and sensor effects ([`SimDrive`], [`SimSensor`]) live
//! inside it, behind `read`/`write`, where a real arm's are. The
//! controller never knows which plant it drives. The limits themselves are the
//! scenario's ([`crate::scenario::Limits`]).

pub mod can;
mod drive;
mod limits;
mod sensor;
mod sim;

pub use drive::SimDrive;
pub use limits::{Applied, Limited};
pub use sensor::{SimSensor, filtered_velocity, velocity_filter_alpha};
pub use sim::{SimArm, SimError, SimPlant};

use crate::control::Measurement;
use crate::model::VecN;
use crate::scenario::Scenario;

/// Where a plant is in its lifecycle (after ros2_control's hardware interfaces).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lifecycle {
    /// Created; not yet configured.
    Unconfigured,
    /// Configured (communication up, drives found) but not taking torque.
    Inactive,
    /// Taking torque.
    Active,
}

/// Why a plant could not read or write.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    #[error("the plant is {0:?}; torque is only taken when it is active")]
    NotActive(Lifecycle),
    /// `joint` counts from 0 here; the message numbers joints from 1, like the CSV.
    #[error("joint {} {quantity} = {} {unit} is beyond its limit {} {unit}", .joint + 1, crate::numfmt::num(*.value), crate::numfmt::num(*.limit))]
    LimitHit {
        joint: usize,
        quantity: &'static str,
        value: f64,
        limit: f64,
        unit: &'static str,
    },
    #[error("the e-stop is active; clear the fault to take torque again")]
    EStopActive,
    #[error("the plant returned a non-finite {0}")]
    NonFinite(&'static str),
    #[error("{0}")]
    Hardware(String),
    #[error("{0} is not possible on this plant")]
    Unsupported(&'static str),
}

/// A plant the backend can drive, one control period at a time.
pub trait Plant<const N: usize>: Send {
    /// A short description for status bars and session metadata.
    fn describe(&self) -> String;
    fn lifecycle(&self) -> Lifecycle;
    /// Unconfigured → Inactive.
    fn configure(&mut self) -> Result<(), PlantError>;
    /// Inactive → Active.
    fn activate(&mut self) -> Result<(), PlantError>;
    /// Active → Inactive; commands zero torque.
    fn deactivate(&mut self) -> Result<(), PlantError>;
    /// The joint state at the start of the coming period.
    fn read(&mut self) -> Result<Measurement<N>, PlantError>;
    /// Applies τ over the coming period; refused unless active.
    fn write(&mut self, tau_nm: &VecN<N>) -> Result<(), PlantError>;
    /// Commands zero torque at once (the CAN plant maps this to a quick stop). Infallible:
    /// it is called on faults.
    fn halt(&mut self);
    /// Back to the initial state, where the plant can (the simulated arm can; a real one
    /// cannot).
    fn reset(&mut self) -> Result<(), PlantError>;
    /// The torque the plant really applied over the period just written, given what was
    /// written: that torque for every live plant; a recording played back reports the
    /// recorded torque, so the estimator adapts with what the arm got then.
    fn applied_torque_nm(&self, written_nm: &VecN<N>) -> VecN<N> {
        *written_nm
    }
    /// The disturbance the plant applied over the last period, where it knows it.
    fn disturbance_nm(&self) -> VecN<N> {
        VecN::<N>::zeros()
    }
    /// Turns a simulated disturbance on or off; unsupported on a real arm.
    fn set_disturbance(&mut self, _enabled: bool) -> Result<(), PlantError> {
        Err(PlantError::Unsupported("a simulated disturbance"))
    }
    /// Takes a new scenario's arm, disturbance, seed, initial state and rate, where the
    /// plant can (a real arm only takes the rate).
    fn apply_scenario(&mut self, scenario: &Scenario<N>) -> Result<(), PlantError>;
    /// Called about once a period while the loop is not running, so that a real bus keeps
    /// its SYNC and heartbeats (and its drives do not fault on a silent master).
    fn idle(&mut self) -> Result<(), PlantError> {
        Ok(())
    }
    /// Whether a missed real-time deadline matters physically. A real arm's drives hold
    /// each command on their own clock, so a late period is a late torque and a storm of
    /// them is a fault. A simulated arm only lets its time slip behind the wall clock.
    fn deadlines_matter(&self) -> bool {
        true
    }
    /// The live state of the arm's drives (statusword, CiA 402 state, last EMCY, counters),
    /// for a plant that has drives; a copy, so the backend can pass it on without
    /// allocating.
    fn drive_report(&self) -> Option<can::DriveReport<N>> {
        None
    }
}

impl<const N: usize> Plant<N> for Box<dyn Plant<N>> {
    fn describe(&self) -> String {
        (**self).describe()
    }
    fn lifecycle(&self) -> Lifecycle {
        (**self).lifecycle()
    }
    fn configure(&mut self) -> Result<(), PlantError> {
        (**self).configure()
    }
    fn activate(&mut self) -> Result<(), PlantError> {
        (**self).activate()
    }
    fn deactivate(&mut self) -> Result<(), PlantError> {
        (**self).deactivate()
    }
    fn read(&mut self) -> Result<Measurement<N>, PlantError> {
        (**self).read()
    }
    fn write(&mut self, tau_nm: &VecN<N>) -> Result<(), PlantError> {
        (**self).write(tau_nm)
    }
    fn halt(&mut self) {
        (**self).halt()
    }
    fn reset(&mut self) -> Result<(), PlantError> {
        (**self).reset()
    }
    fn applied_torque_nm(&self, written_nm: &VecN<N>) -> VecN<N> {
        (**self).applied_torque_nm(written_nm)
    }
    fn disturbance_nm(&self) -> VecN<N> {
        (**self).disturbance_nm()
    }
    fn set_disturbance(&mut self, enabled: bool) -> Result<(), PlantError> {
        (**self).set_disturbance(enabled)
    }
    fn apply_scenario(&mut self, scenario: &Scenario<N>) -> Result<(), PlantError> {
        (**self).apply_scenario(scenario)
    }
    fn idle(&mut self) -> Result<(), PlantError> {
        (**self).idle()
    }
    fn deadlines_matter(&self) -> bool {
        (**self).deadlines_matter()
    }
    fn drive_report(&self) -> Option<can::DriveReport<N>> {
        (**self).drive_report()
    }
}
