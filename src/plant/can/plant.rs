//! [`CanPlant`]: the CANopen arm behind the [`Plant`] trait. configure = bring-up of every
//! drive, activate = enable operation, deactivate = disable, read = one SYNC cycle,
//! write = one RPDO per drive, halt = quick stop on every drive.
//!
//! Safety (see [`super::cycle`] for the checks): any fault the cycle finds (TPDO watchdog,
//! EMCY, lost heartbeat, a drive leaving operation enabled, a frozen encoder, bus-off or
//! error-passive) quick-stops every drive in the same cycle, latches a named
//! `PlantError::Hardware` fault and drops to Inactive; only `activate` clears it. Commands
//! are clamped to each drive's current limit, so no command beyond the limits is sent.

use super::bus::CanBus;
use super::cycle::{CanCounters, Cycle, CycleFault, JointFeedback};
use super::master::{self, MasterError};
use super::pdo::{RpdoCommand, controlword};
use super::settings::CanSettings;
use super::status::{DriveReport, DriveStatus};
use crate::control::Measurement;
use crate::model::VecN;
use crate::plant::{Lifecycle, Plant, PlantError};
use crate::scenario::Scenario;

/// The real (or virtual) arm over CANopen, one EPOS drive per joint.
pub struct CanPlant<const N: usize> {
    bus: Box<dyn CanBus>,
    settings: CanSettings<N>,
    lifecycle: Lifecycle,
    cycle: Cycle<N>,
    fault: Option<String>,
    /// A halt (quick stop) of enabled drives that the next `deactivate` follows with a
    /// disable, unless a fault was latched (its drives may not answer).
    disable_after_halt: bool,
}

fn hw(e: impl std::fmt::Display) -> PlantError {
    PlantError::Hardware(e.to_string())
}

impl<const N: usize> CanPlant<N> {
    pub fn new(bus: Box<dyn CanBus>, settings: CanSettings<N>) -> Self {
        let cycle = Cycle::new(settings.joints, settings.bus.clone());
        Self {
            bus,
            settings,
            lifecycle: Lifecycle::Unconfigured,
            cycle,
            fault: None,
            disable_after_halt: false,
        }
    }

    pub fn settings(&self) -> &CanSettings<N> {
        &self.settings
    }

    /// What the cycle counted: cycles, missed/late TPDOs, foreign and garbled frames, ...
    pub fn counters(&self) -> CanCounters {
        self.cycle.counters
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<&str> {
        self.fault.as_deref()
    }

    /// The latest feedback of every joint (counts, statusword, effort, watchdogs).
    pub fn feedback(&self) -> &[JointFeedback; N] {
        self.cycle.feedback()
    }

    /// Every drive's live state and the counters (a copy; no allocation).
    pub fn report(&self) -> DriveReport<N> {
        let feedback = self.cycle.feedback();
        DriveReport {
            drives: std::array::from_fn(|i| {
                DriveStatus::from_feedback(&self.settings.joints[i], &feedback[i])
            }),
            counters: self.cycle.counters,
            faulted: self.fault.is_some(),
        }
    }

    fn latch(&mut self, message: String) -> PlantError {
        self.halt();
        self.fault = Some(message.clone());
        PlantError::Hardware(message)
    }

    fn master_error(&mut self, e: MasterError) -> PlantError {
        hw(e)
    }
}

impl<const N: usize> Plant<N> for CanPlant<N> {
    /// A real arm takes no simulated arm, disturbance or initial state; the controller
    /// rate must match the bus's SYNC period.
    fn apply_scenario(&mut self, scenario: &Scenario<N>) -> Result<(), PlantError> {
        self.settings
            .bus
            .check_controller_rate(scenario.rate_hz)
            .map_err(PlantError::Hardware)
    }

    /// Keeps SYNC and the master heartbeat going while the loop is not running.
    fn idle(&mut self) -> Result<(), PlantError> {
        if self.lifecycle == Lifecycle::Unconfigured {
            return Ok(());
        }
        match self.read() {
            Ok(_) => Ok(()),
            // Feedback still arriving after bring-up is not a fault.
            Err(PlantError::Hardware(_)) if self.fault.is_none() => Ok(()),
            Err(e) => Err(e),
        }
    }

    fn describe(&self) -> String {
        let drives: Vec<String> = self
            .settings
            .joints
            .iter()
            .map(|j| format!("node {} {:?}", j.node, j.profile).to_lowercase())
            .collect();
        format!(
            "CANopen arm on {} ({}; SYNC {} ms)",
            self.bus.describe(),
            drives.join(", "),
            self.settings.bus.sync_period_secs * 1e3
        )
    }

    fn lifecycle(&self) -> Lifecycle {
        self.lifecycle
    }

    /// Bring-up: NMT reset communication and boot-up of every drive, then each drive's
    /// device type, mode, PDO mapping and heartbeats by SDO; NMT start only once every
    /// drive is configured. Nothing is enabled.
    fn configure(&mut self) -> Result<(), PlantError> {
        if self.lifecycle != Lifecycle::Unconfigured {
            return Ok(());
        }
        let nodes: Vec<_> = self.settings.joints.iter().map(|j| j.node).collect();
        let bus = &mut *self.bus;
        let result = master::reset_and_await_boot(bus, &nodes, &self.settings.bus).and_then(|()| {
            for joint in &self.settings.joints {
                master::configure_drive(bus, joint, &self.settings.bus)?;
            }
            for &node in &nodes {
                master::nmt(bus, node, super::frame::NmtCommand::Start)?;
            }
            Ok(())
        });
        if let Err(e) = result {
            return Err(self.master_error(e));
        }
        self.cycle.restart_watchdogs();
        self.lifecycle = Lifecycle::Inactive;
        Ok(())
    }

    /// Fault reset where needed and enable operation on every drive (zero command first);
    /// clears a latched fault. If one drive fails, the others are disabled again.
    fn activate(&mut self) -> Result<(), PlantError> {
        match self.lifecycle {
            Lifecycle::Unconfigured => return Err(PlantError::NotActive(Lifecycle::Unconfigured)),
            Lifecycle::Active => return Ok(()),
            Lifecycle::Inactive => {}
        }
        for (i, joint) in self.settings.joints.iter().enumerate() {
            if let Err(e) = master::enable(&mut *self.bus, joint, &self.settings.bus) {
                // Disable the drives already enabled; a failure there is part of the news.
                let mut also = String::new();
                for other in &self.settings.joints[..i] {
                    if let Err(d) = master::disable(&mut *self.bus, other, &self.settings.bus) {
                        also.push_str(&format!(
                            "; disabling node {} again failed too: {d}",
                            other.node
                        ));
                    }
                }
                return Err(match (self.master_error(e), also.is_empty()) {
                    (err, true) => err,
                    (err, false) => PlantError::Hardware(format!("{err}{also}")),
                });
            }
        }
        for i in 0..N {
            self.cycle.set_last_command(i, 0);
        }
        self.cycle.restart_watchdogs();
        self.fault = None;
        self.lifecycle = Lifecycle::Active;
        Ok(())
    }

    /// Zero command and disable on every drive: disable operation from operation
    /// enabled, disable voltage after a quick stop (a stop or Ctrl-C: `halt` then this).
    fn deactivate(&mut self) -> Result<(), PlantError> {
        let after_halt = std::mem::take(&mut self.disable_after_halt) && self.fault.is_none();
        if self.lifecycle != Lifecycle::Active && !after_halt {
            return Ok(());
        }
        self.lifecycle = Lifecycle::Inactive;
        let mut first_error = None;
        for joint in &self.settings.joints {
            if let Err(e) = master::disable(&mut *self.bus, joint, &self.settings.bus) {
                first_error.get_or_insert(e);
            }
        }
        match first_error {
            None => Ok(()),
            Some(e) => {
                let message = format!("{e}; quick stop sent to all drives");
                Err(self.latch(message))
            }
        }
    }

    /// One SYNC cycle; a fault quick-stops every drive and is latched.
    fn read(&mut self) -> Result<Measurement<N>, PlantError> {
        if self.lifecycle == Lifecycle::Unconfigured {
            return Err(PlantError::NotActive(Lifecycle::Unconfigured));
        }
        let enabled = self.lifecycle == Lifecycle::Active;
        match self.cycle.run(&mut *self.bus, enabled) {
            Ok(m) => Ok(m),
            Err(CycleFault::NoDataYet(m)) => Err(PlantError::Hardware(m)),
            Err(CycleFault::Bus(e)) => {
                Err(self.latch(format!("{e}; quick stop sent to all drives")))
            }
            Err(CycleFault::Drive(m)) => Err(self.latch(m)),
        }
    }

    /// One RPDO per drive: enable operation and the command for τ, clamped to the
    /// drive's current limit.
    fn write(&mut self, tau_nm: &VecN<N>) -> Result<(), PlantError> {
        if let Some(f) = &self.fault {
            let message = format!("the CAN arm is faulted ({f}); activate it again to clear");
            self.halt();
            return Err(PlantError::Hardware(message));
        }
        if self.lifecycle != Lifecycle::Active {
            return Err(PlantError::NotActive(self.lifecycle));
        }
        if !tau_nm.iter().all(|t| t.is_finite()) {
            self.halt();
            return Err(PlantError::NonFinite("torque command"));
        }
        for i in 0..N {
            let joint = self.settings.joints[i];
            let (command, clamped) = joint.command(tau_nm[i]);
            if clamped {
                self.cycle.counters.clamped_commands += 1;
            }
            self.cycle.set_last_command(i, command);
            let rpdo = RpdoCommand {
                controlword: controlword::ENABLE_OPERATION,
                command,
            };
            if let Err(e) = self.bus.send(&rpdo.encode(joint.node)) {
                return Err(self.latch(format!("{e}; quick stop sent to all drives")));
            }
        }
        Ok(())
    }

    /// Quick stop on every drive at once (RPDO and SDO); never waits, never fails.
    fn halt(&mut self) {
        for (i, joint) in self.settings.joints.iter().enumerate() {
            if master::quick_stop_now(&mut *self.bus, joint.node).is_err() {
                self.cycle.counters.halt_send_errors += 1;
            }
            self.cycle.set_last_command(i, 0);
        }
        if self.lifecycle == Lifecycle::Active {
            self.lifecycle = Lifecycle::Inactive;
            self.disable_after_halt = true;
        }
    }

    fn reset(&mut self) -> Result<(), PlantError> {
        Err(PlantError::Unsupported(
            "resetting a real arm to its initial state",
        ))
    }

    fn drive_report(&self) -> Option<DriveReport<N>> {
        (self.lifecycle != Lifecycle::Unconfigured || self.cycle.counters.cycles > 0)
            .then(|| self.report())
    }
}
