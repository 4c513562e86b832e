//! The 1 kHz cycle: drain what arrived since the last cycle, send the master heartbeat when
//! due and SYNC, collect each drive's TPDO1 within the deadline, then turn counts into
//! joint angles and velocities, with the safety checks: TPDO watchdog, EMCY, drive
//! heartbeat, drive state, frozen encoder. Frames from unconfigured nodes are ignored and
//! counted.
//!
//! **Velocity.** q̇ is a first-order low-pass filtered backward difference:
//! `q̇_k = α q̇_{k−1} + (1 − α) (q_k − q_{k−m}) / (m·T)`, with `α = exp(−2π f_c T)`,
//! T the SYNC period, f_c `velocity_cutoff_hz` (100 Hz by default) and m the cycles since
//! the last fresh TPDO (1 normally). The first sample gives q̇ = 0.
//!
//! Time here is counted in cycles (SYNCs sent), never read from a clock, so the
//! heartbeat timeout of a drive is `heartbeat_timeout_ms / period` cycles.

use super::bus::{BusError, CanBus};
use super::frame::{CanFrame, CobKind, Emcy, NmtState, classify, encode_sync};
use super::pdo::{Cia402State, TpdoFeedback};
use super::settings::{BusSettings, JointSettings};
use crate::control::Measurement;
use crate::model::VecN;
use std::time::{Duration, Instant};

/// Frames taken from the queue once the TPDO deadline has passed, at most (what a
/// descheduled master finds waiting for it; more would be a flood).
const MAX_QUEUED_PAST_DEADLINE: usize = 64;

/// What the cycle counted (cumulative since the plant was made).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CanCounters {
    /// SYNCs sent.
    pub cycles: u64,
    /// TPDOs that did not arrive within the deadline.
    pub tpdo_missed: u64,
    /// TPDOs that arrived after their deadline (discarded).
    pub tpdo_late: u64,
    /// Frames from nodes that are not configured, or another master's NMT/SYNC: ignored.
    pub foreign_frames: u64,
    /// Frames from configured nodes that could not be decoded: ignored.
    pub garbled_frames: u64,
    /// Other frames from configured nodes (SDO answers to quick stops, PDOs not used).
    pub other_frames: u64,
    /// EMCY frames received (including error resets).
    pub emcy_frames: u64,
    /// Drive heartbeats received.
    pub heartbeats: u64,
    /// Commands that had to be clamped to a drive's current limit.
    pub clamped_commands: u64,
    /// Sends that failed while halting (the halt itself cannot fail).
    pub halt_send_errors: u64,
}

/// A fault found by the cycle: the message names the node.
#[derive(Debug, Clone, PartialEq)]
pub enum CycleFault {
    Bus(BusError),
    Drive(String),
    /// Not a fault yet: a drive has not sent its first TPDO (the watchdog still counts).
    NoDataYet(String),
}

impl std::fmt::Display for CycleFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CycleFault::Bus(e) => write!(f, "{e}"),
            CycleFault::Drive(m) | CycleFault::NoDataYet(m) => f.write_str(m),
        }
    }
}

impl From<BusError> for CycleFault {
    fn from(e: BusError) -> Self {
        CycleFault::Bus(e)
    }
}

/// The latest feedback of one joint.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointFeedback {
    pub position_counts: Option<i32>,
    pub q_rad: f64,
    pub qdot_rad_s: f64,
    pub statusword: u16,
    pub effort_actual: i16,
    /// Consecutive cycles without a TPDO.
    pub missed_cycles: u32,
    /// The cycle of the last heartbeat (or of the start of monitoring).
    pub heartbeat_cycle: u64,
    /// Consecutive cycles with an unchanged count while enabled.
    pub frozen_cycles: u32,
    /// Σ|command| over those cycles (drive units).
    pub frozen_command_sum: f64,
    /// The last command sent, in the drive's unit.
    pub last_command: i16,
    /// The NMT state of the last heartbeat.
    pub nmt: Option<NmtState>,
    /// The last EMCY's error code and error register.
    pub last_emcy: Option<(u16, u8)>,
    /// Cycles without a TPDO, in all.
    pub tpdo_missed_total: u64,
    /// TPDOs after their deadline, in all.
    pub tpdo_late_total: u64,
    /// Heartbeats received.
    pub heartbeats: u64,
}

/// The cycle's state for N drives.
#[derive(Debug, Clone)]
pub struct Cycle<const N: usize> {
    joints: [JointSettings; N],
    bus: BusSettings,
    feedback: [JointFeedback; N],
    pub counters: CanCounters,
    alpha: f64,
    fresh: [Option<TpdoFeedback>; N],
}

fn emcy_text(code: u16) -> &'static str {
    match code >> 8 {
        0x10 => "generic error",
        0x21..=0x23 => "current",
        0x31..=0x33 => "voltage",
        0x42..=0x43 => "temperature",
        0x50 => "device hardware",
        0x61..=0x63 => "device software",
        0x73 => "sensor",
        0x81 if code == 0x8130 => "heartbeat / life guard error (the drive lost the master)",
        0x81 => "communication",
        0x86 => "following / position error",
        0xFF => "device specific",
        _ => "see the drive's manual",
    }
}

impl<const N: usize> Cycle<N> {
    pub fn new(joints: [JointSettings; N], bus: BusSettings) -> Self {
        let alpha =
            crate::plant::velocity_filter_alpha(bus.velocity_cutoff_hz, bus.sync_period_secs);
        Self {
            joints,
            bus,
            feedback: [JointFeedback::default(); N],
            counters: CanCounters::default(),
            alpha,
            fresh: [None; N],
        }
    }

    pub fn feedback(&self) -> &[JointFeedback; N] {
        &self.feedback
    }

    /// Restarts the watchdogs (after bring-up or enabling): no misses, heartbeats as if
    /// just seen.
    pub fn restart_watchdogs(&mut self) {
        let now = self.counters.cycles;
        for fb in &mut self.feedback {
            fb.missed_cycles = 0;
            fb.heartbeat_cycle = now;
            fb.frozen_cycles = 0;
            fb.frozen_command_sum = 0.0;
        }
    }

    pub fn set_last_command(&mut self, joint: usize, command: i16) {
        if let Some(fb) = self.feedback.get_mut(joint) {
            fb.last_command = command;
        }
    }

    fn joint_of(&self, node: super::frame::NodeId) -> Option<usize> {
        self.joints.iter().position(|j| j.node == node)
    }

    /// Looks at one received frame. `collecting`: within this cycle's TPDO window.
    fn dispatch(&mut self, f: &CanFrame, collecting: bool) -> Result<(), CycleFault> {
        let kind = classify(f.id);
        let node = match kind {
            CobKind::Emcy(n)
            | CobKind::Tpdo(_, n)
            | CobKind::Rpdo(_, n)
            | CobKind::SdoTx(n)
            | CobKind::SdoRx(n)
            | CobKind::Heartbeat(n) => n,
            CobKind::Nmt | CobKind::Sync | CobKind::Unknown(_) => {
                self.counters.foreign_frames += 1;
                return Ok(());
            }
        };
        let Some(i) = self.joint_of(node) else {
            if node != self.bus.master_node {
                self.counters.foreign_frames += 1;
            }
            return Ok(());
        };
        match kind {
            CobKind::Tpdo(1, _) => match TpdoFeedback::decode(f) {
                Ok((_, tpdo)) if collecting && self.fresh[i].is_none() => {
                    self.fresh[i] = Some(tpdo)
                }
                Ok(_) => {
                    self.counters.tpdo_late += 1;
                    self.feedback[i].tpdo_late_total += 1;
                }
                Err(_) => self.counters.garbled_frames += 1,
            },
            CobKind::Emcy(_) => {
                self.counters.emcy_frames += 1;
                let decoded = Emcy::decode(f);
                if let Ok((_, e)) = &decoded {
                    self.feedback[i].last_emcy = Some((e.error_code, e.error_register));
                }
                match decoded {
                    Ok((_, e)) if e.is_error_reset() => {}
                    Ok((_, e)) => {
                        return Err(CycleFault::Drive(format!(
                            "node {node}: EMCY error code 0x{:04X} ({}), error register 0x{:02X}; quick stop sent to all drives",
                            e.error_code,
                            emcy_text(e.error_code),
                            e.error_register
                        )));
                    }
                    Err(e) => {
                        return Err(CycleFault::Drive(format!(
                            "node {node}: malformed EMCY frame ({e}), taken as an emergency; quick stop sent to all drives"
                        )));
                    }
                }
            }
            CobKind::Heartbeat(_) => {
                let decoded = NmtState::decode_heartbeat(f);
                if let Ok((_, state)) = decoded {
                    self.feedback[i].nmt = Some(state);
                    self.feedback[i].heartbeats += 1;
                }
                match decoded {
                    Ok((_, NmtState::Operational)) => {
                        self.counters.heartbeats += 1;
                        self.feedback[i].heartbeat_cycle = self.counters.cycles;
                    }
                    Ok((_, NmtState::BootUp)) => {
                        return Err(CycleFault::Drive(format!(
                            "node {node}: the drive rebooted (boot-up message) during operation; quick stop sent to all drives, configure again"
                        )));
                    }
                    Ok((_, state)) => {
                        return Err(CycleFault::Drive(format!(
                            "node {node}: the drive's heartbeat reports NMT state {state:?}, not Operational; quick stop sent to all drives"
                        )));
                    }
                    Err(_) => self.counters.garbled_frames += 1,
                }
            }
            _ => self.counters.other_frames += 1,
        }
        Ok(())
    }

    /// One cycle. `enabled`: the drives should be in operation enabled.
    pub fn run(
        &mut self,
        bus: &mut dyn CanBus,
        enabled: bool,
    ) -> Result<Measurement<N>, CycleFault> {
        while let Some(f) = bus.recv_timeout(Duration::ZERO)? {
            self.dispatch(&f, false)?;
        }
        if self
            .counters
            .cycles
            .is_multiple_of(self.bus.master_heartbeat_cycles())
        {
            bus.send(&NmtState::Operational.encode_heartbeat(self.bus.master_node))?;
        }
        self.fresh = [None; N];
        bus.send(&encode_sync(None))?;
        // Until every drive has sent its first TPDO (just after bring-up), wait up to the
        // SDO timeout rather than the cycle deadline: the first one may come late.
        let first = self.feedback.iter().any(|fb| fb.position_counts.is_none());
        let wait_secs = if first {
            self.bus.tpdo_deadline_secs.max(self.bus.sdo_timeout_secs)
        } else {
            self.bus.tpdo_deadline_secs
        };
        let deadline = Instant::now() + Duration::from_secs_f64(wait_secs);
        // Past the deadline, frames already queued still count: they came in time and only
        // the master looked late (descheduled). At most a queue's worth, so a flood cannot
        // hold the cycle.
        let mut taken_late = 0;
        while self.fresh.iter().any(Option::is_none) {
            let remaining = deadline.saturating_duration_since(Instant::now());
            if remaining.is_zero() {
                taken_late += 1;
                if taken_late > MAX_QUEUED_PAST_DEADLINE {
                    break;
                }
            }
            match bus.recv_timeout(remaining)? {
                Some(f) => self.dispatch(&f, true)?,
                None => break,
            }
        }
        self.counters.cycles += 1;
        self.update(enabled)
    }

    fn update(&mut self, enabled: bool) -> Result<Measurement<N>, CycleFault> {
        let dt = self.bus.sync_period_secs;
        let hb_timeout = self.bus.heartbeat_timeout_cycles();
        for i in 0..N {
            let joint = self.joints[i];
            let node = joint.node;
            let fb = &mut self.feedback[i];
            match self.fresh[i] {
                Some(tpdo) => {
                    let q = joint.q_rad(tpdo.position_counts);
                    let m = f64::from(fb.missed_cycles + 1);
                    fb.qdot_rad_s = match fb.position_counts {
                        Some(_) => crate::plant::filtered_velocity(
                            self.alpha,
                            fb.qdot_rad_s,
                            q - fb.q_rad,
                            m * dt,
                        ),
                        None => 0.0,
                    };
                    if fb.position_counts == Some(tpdo.position_counts) && enabled {
                        fb.frozen_cycles += 1;
                        fb.frozen_command_sum += f64::from(fb.last_command).abs();
                    } else {
                        fb.frozen_cycles = 0;
                        fb.frozen_command_sum = 0.0;
                    }
                    fb.position_counts = Some(tpdo.position_counts);
                    fb.q_rad = q;
                    fb.statusword = tpdo.statusword;
                    fb.effort_actual = tpdo.effort_actual;
                    fb.missed_cycles = 0;
                    let state = Cia402State::from_statusword(tpdo.statusword);
                    if enabled && state != Cia402State::OperationEnabled {
                        return Err(CycleFault::Drive(format!(
                            "node {node}: the drive left operation enabled (state {state:?}, statusword 0x{:04X}); quick stop sent to all drives",
                            tpdo.statusword
                        )));
                    }
                }
                None => {
                    fb.missed_cycles += 1;
                    fb.tpdo_missed_total += 1;
                    self.counters.tpdo_missed += 1;
                    if fb.missed_cycles >= self.bus.watchdog_cycles {
                        return Err(CycleFault::Drive(format!(
                            "node {node}: no TPDO for {} cycles (deadline {:.2} ms after SYNC); quick stop sent to all drives",
                            fb.missed_cycles,
                            self.bus.tpdo_deadline_secs * 1e3
                        )));
                    }
                }
            }
            let n_frozen = self.bus.frozen_encoder_cycles;
            if n_frozen > 0 && fb.frozen_cycles >= n_frozen {
                let mean = fb.frozen_command_sum / f64::from(fb.frozen_cycles);
                let fraction = mean / f64::from(joint.max_command().max(1));
                if fraction >= self.bus.frozen_encoder_command_fraction {
                    return Err(CycleFault::Drive(format!(
                        "node {node}: encoder frozen: position unchanged for {} cycles while commanding on average {:.0} % of the current limit; quick stop sent to all drives",
                        fb.frozen_cycles,
                        fraction * 100.0
                    )));
                }
            }
            let silent = self.counters.cycles.saturating_sub(fb.heartbeat_cycle);
            if silent > hb_timeout {
                return Err(CycleFault::Drive(format!(
                    "node {node}: heartbeat lost: none for {:.0} ms (timeout {} ms); quick stop sent to all drives",
                    silent as f64 * dt * 1e3,
                    self.bus.heartbeat_timeout_ms
                )));
            }
            if fb.position_counts.is_none() {
                return Err(CycleFault::NoDataYet(format!(
                    "node {node}: no TPDO received yet ({} cycles so far)",
                    fb.missed_cycles
                )));
            }
        }
        Ok(Measurement {
            q_rad: VecN::<N>::from_fn(|i, _| self.feedback[i].q_rad),
            qdot_rad_s: VecN::<N>::from_fn(|i, _| self.feedback[i].qdot_rad_s),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::can::frame::NodeId;
    use crate::plant::can::memory_bus::{MemoryBus, Responder};
    use crate::plant::can::settings::example_bert2;

    /// Answers each SYNC with TPDO1s whose counts grow by `counts_per_sync`.
    struct Ramp {
        nodes: [NodeId; 2],
        counts: i32,
        counts_per_sync: i32,
    }

    impl Responder for Ramp {
        fn on_frame(&mut self, frame: &CanFrame, out: &mut Vec<CanFrame>) {
            if frame.id == 0x080 {
                self.counts += self.counts_per_sync;
                for n in self.nodes {
                    let t = TpdoFeedback {
                        statusword: 0x0237,
                        position_counts: self.counts,
                        effort_actual: 0,
                    };
                    out.push(t.encode(n));
                }
                for n in self.nodes {
                    out.push(NmtState::Operational.encode_heartbeat(n));
                }
            }
        }
    }

    #[test]
    fn velocity_is_the_filtered_difference_and_converges_to_the_slope() {
        let s = example_bert2("mem").validate::<2>().unwrap();
        let nodes = [s.joints[0].node, s.joints[1].node];
        let bus = MemoryBus::new(16);
        bus.attach(Ramp {
            nodes,
            counts: 1000,
            counts_per_sync: 3,
        });
        let mut ep = bus.endpoint("master");
        let mut cycle = Cycle::new(s.joints, s.bus.clone());
        let first = cycle.run(&mut ep, true).unwrap();
        assert_eq!(first.qdot_rad_s[0], 0.0, "the first sample gives q̇ = 0");
        let slope = 3.0 * s.joints[0].rad_per_count() / s.bus.sync_period_secs;
        let alpha = (-std::f64::consts::TAU * 100.0 * 1e-3f64).exp();
        let second = cycle.run(&mut ep, true).unwrap();
        assert!((second.qdot_rad_s[0] - (1.0 - alpha) * slope).abs() < 1e-12);
        let mut last = second;
        for _ in 0..50 {
            last = cycle.run(&mut ep, true).unwrap();
        }
        assert!((last.qdot_rad_s[0] - slope).abs() < 1e-9 * slope.max(1.0));
        assert_eq!(last.q_rad[1], s.joints[1].q_rad(1000 + 3 * 52));
        assert_eq!(cycle.counters.tpdo_missed, 0);
    }
}
