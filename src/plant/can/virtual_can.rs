//! The virtual CAN arm, in process: the real [`CanPlant`] (codec, bring-up, CiA 402, the
//! SYNC cycle and every safety check) over the in-memory bus, against in-process virtual
//! EPOS drives on the simulated arm ([`VirtualBench`], the same drive model and arm as
//! `adaptune virtual-drive`). It needs no vcan and no thread: the drives answer inside
//! each send, so a headless run goes as fast as the periods themselves.
//!
//! Each drive may carry a deliberate [`DriveMismatch`] (a torque scale, a flipped
//! direction) to rehearse the configuration mistakes the sim twin must catch; the
//! description says so, so such a run is never mistaken for a clean one.
//!
//! The virtual arm has the scenario's `[arm_effects]` (friction, reflected inertia, torque
//! scale, current-loop lag, delay) as the simulated arm does; the drives' torque unit and
//! encoder counts are their `[can]` settings', and a synchronous RPDO is one period of
//! delay (see [`VirtualBench`]).
//!
//! What differs from the real arm: the drives keep time in SYNCs, so a late period only
//! lets the virtual arm's time slip (no overrun-storm fault); the virtual arm takes the
//! scenario's disturbance; like the real arm it cannot be reset to its initial state.

use super::memory_bus::MemoryBus;
use super::plant::CanPlant;
use super::settings::CanSettings;
use super::status::DriveReport;
use super::virtual_bench::VirtualBench;
use super::virtual_drive::{DriveFaults, DriveMismatch, VirtualDrive};
use crate::control::Measurement;
use crate::model::{ArmState, BERT2_JOINT_NAMES, VecN};
use crate::plant::{Lifecycle, Plant, PlantError, SimArm};
use crate::scenario::Scenario;
use std::sync::{Arc, Mutex, PoisonError};

/// Frames each in-memory endpoint queue holds (a cycle brings 2 TPDOs and a heartbeat or
/// two per drive).
const QUEUE_FRAMES: usize = 256;

/// "joint 2 (elbow)": joints numbered from 1, with the BERT II name for a 2-joint arm.
pub fn joint_label<const N: usize>(index: usize) -> String {
    match (N, BERT2_JOINT_NAMES.get(index)) {
        (2, Some(name)) => format!("joint {} ({name})", index + 1),
        _ => format!("joint {}", index + 1),
    }
}

/// The mismatches in words ("joint 2 (elbow): torque × 1.3"), or `None` for matched
/// drives.
pub fn mismatch_text<const N: usize>(mismatch: &[DriveMismatch; N]) -> Option<String> {
    let parts: Vec<String> = mismatch
        .iter()
        .enumerate()
        .filter(|(_, m)| !m.is_matched())
        .map(|(i, m)| {
            let mut what = Vec::new();
            if m.torque_scale != 1.0 {
                what.push(format!(
                    "delivers {} × its torque command",
                    crate::numfmt::num(m.torque_scale)
                ));
            }
            if m.direction_flipped {
                what.push("direction flipped".to_string());
            }
            format!("{}: {}", joint_label::<N>(i), what.join(", "))
        })
        .collect();
    (!parts.is_empty()).then(|| parts.join("; "))
}

/// The virtual CAN arm: a [`CanPlant`] on an in-memory bus with a [`VirtualBench`].
pub struct VirtualCanArm<const N: usize> {
    plant: CanPlant<N>,
    bench: Arc<Mutex<VirtualBench<N>>>,
    bus: MemoryBus,
    mismatch: [DriveMismatch; N],
}

impl<const N: usize> VirtualCanArm<N> {
    /// The scenario's arm (masses, initial state, disturbance and seed) moved by one
    /// virtual drive per joint as `settings` configure them, each with its mismatch. A
    /// joint whose direction is flipped starts where the master reads the scenario's
    /// initial pose, so the rehearsal starts without a jump.
    pub fn new(
        scenario: &Scenario<N>,
        settings: CanSettings<N>,
        mismatch: [DriveMismatch; N],
    ) -> Self {
        let period = settings.bus.sync_period_secs;
        let drives = (0..N)
            .map(|j| {
                let drive = VirtualDrive::new(
                    settings.joints[j],
                    period,
                    DriveFaults::default(),
                    scenario.seed,
                )
                .with_mismatch(mismatch[j]);
                (j, drive)
            })
            .collect();
        let sign = VecN::<N>::from_fn(|j, _| mismatch[j].sign());
        let initial = ArmState {
            q_rad: scenario.initial_q_rad().component_mul(&sign),
            qdot_rad_s: scenario.initial.qdot_rad_s.component_mul(&sign),
        };
        let arm = SimArm::new(scenario.arm, initial, scenario.disturbance, scenario.seed)
            .with_joints(scenario.effects.joints);
        let mut bench =
            VirtualBench::new(arm, drives, period).with_drive_effects(scenario.effects.drive);
        // Powered on before the master is on the bus: their boot-up messages go unheard,
        // as on a bench switched on first; bring-up resets them.
        bench.power_on(&mut Vec::new());
        let bench = Arc::new(Mutex::new(bench));
        let bus = MemoryBus::new(QUEUE_FRAMES);
        bus.attach(Arc::clone(&bench));
        let plant = CanPlant::new(Box::new(bus.endpoint("master")), settings);
        Self {
            plant,
            bench,
            bus,
            mismatch,
        }
    }

    /// The CAN plant itself (its counters, feedback, settings).
    pub fn can(&self) -> &CanPlant<N> {
        &self.plant
    }

    /// The virtual bench: the true arm state and the drives (lock briefly).
    pub fn bench(&self) -> &Arc<Mutex<VirtualBench<N>>> {
        &self.bench
    }

    /// The true joint state of the virtual arm, in the arm's own direction.
    pub fn true_state(&self) -> ArmState<N> {
        *self
            .bench
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .arm()
            .state()
    }

    /// Frames put on the in-memory bus so far.
    pub fn frames_sent(&self) -> u64 {
        self.bus.frames_sent()
    }

    pub fn mismatch(&self) -> &[DriveMismatch; N] {
        &self.mismatch
    }

    /// ", joint/drive effects on" when the virtual arm has friction, inertia or drive
    /// effects beyond the bus's own.
    fn effects_text(&self) -> &'static str {
        let bench = self.bench.lock().unwrap_or_else(PoisonError::into_inner);
        if bench.arm().joints().is_ideal() && bench.drive_effects().is_ideal() {
            ""
        } else {
            ", joint/drive effects on"
        }
    }
}

impl<const N: usize> Plant<N> for VirtualCanArm<N> {
    fn describe(&self) -> String {
        let drives: Vec<String> = self
            .plant
            .settings()
            .joints
            .iter()
            .map(|j| format!("node {} {:?}", j.node, j.profile).to_lowercase())
            .collect();
        let base = format!(
            "virtual CAN arm (CanPlant on the in-memory bus with in-process virtual EPOS drives: {}; SYNC {} ms{})",
            drives.join(", "),
            self.plant.settings().bus.sync_period_secs * 1e3,
            self.effects_text()
        );
        match mismatch_text(&self.mismatch) {
            Some(m) => format!("{base}; REHEARSAL MISMATCH, not a clean run: {m}"),
            None => base,
        }
    }
    fn lifecycle(&self) -> Lifecycle {
        self.plant.lifecycle()
    }
    fn configure(&mut self) -> Result<(), PlantError> {
        self.plant.configure()
    }
    fn activate(&mut self) -> Result<(), PlantError> {
        self.plant.activate()
    }
    fn deactivate(&mut self) -> Result<(), PlantError> {
        self.plant.deactivate()
    }
    fn read(&mut self) -> Result<Measurement<N>, PlantError> {
        self.plant.read()
    }
    fn write(&mut self, tau_nm: &VecN<N>) -> Result<(), PlantError> {
        self.plant.write(tau_nm)
    }
    fn halt(&mut self) {
        self.plant.halt()
    }
    fn reset(&mut self) -> Result<(), PlantError> {
        self.plant.reset()
    }
    /// The virtual arm takes the scenario's disturbance on and off.
    fn set_disturbance(&mut self, enabled: bool) -> Result<(), PlantError> {
        self.bench
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .arm_mut()
            .set_disturbance_enabled(enabled);
        Ok(())
    }
    /// Only the rate, as on the real arm: the virtual arm stays the arm it is.
    fn apply_scenario(&mut self, scenario: &Scenario<N>) -> Result<(), PlantError> {
        self.plant.apply_scenario(scenario)
    }
    fn idle(&mut self) -> Result<(), PlantError> {
        self.plant.idle()
    }
    /// The drives count time in SYNCs: a late period only lets the virtual arm's time slip.
    fn deadlines_matter(&self) -> bool {
        false
    }
    fn drive_report(&self) -> Option<DriveReport<N>> {
        self.plant.drive_report()
    }
}
