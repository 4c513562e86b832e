//! The live state of the drives, as the master last saw it: per node the statusword and
//! its CiA 402 state, the NMT state of its last heartbeat, its last EMCY (error code and
//! error register), its TPDO and heartbeat counts; and the bus counters. Plain `Copy`
//! data, so the backend can pass it on without allocating.
//!
//! The error register is the one the drive's last EMCY carried (object 0x1001 travels in
//! every EMCY); it is not polled by SDO, which would add traffic to every cycle.

use super::cycle::{CanCounters, JointFeedback};
use super::frame::NmtState;
use super::pdo::Cia402State;
use super::settings::JointSettings;

/// One drive's live state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveStatus {
    /// The drive's node id.
    pub node: u8,
    /// The statusword (0x6041) of the last TPDO1; `None` before the first.
    pub statusword: Option<u16>,
    /// The NMT state of the drive's last heartbeat; `None` before the first.
    pub nmt: Option<NmtState>,
    /// The last EMCY: error code and error register; `None` if none arrived.
    pub last_emcy: Option<(u16, u8)>,
    /// Consecutive cycles without the drive's TPDO, now.
    pub tpdo_missed_in_a_row: u32,
    /// Cycles without the drive's TPDO, in all.
    pub tpdo_missed_total: u64,
    /// TPDOs that came after their deadline (discarded), in all.
    pub tpdo_late_total: u64,
    /// Heartbeats received from the drive.
    pub heartbeats: u64,
    /// The last command sent, in the drive's unit (mA or per mille).
    pub last_command: i16,
    /// The effort the drive reported (mA or per mille).
    pub effort_actual: i16,
}

impl DriveStatus {
    pub fn from_feedback(joint: &JointSettings, fb: &JointFeedback) -> Self {
        Self {
            node: joint.node.get(),
            statusword: fb.position_counts.map(|_| fb.statusword),
            nmt: fb.nmt,
            last_emcy: fb.last_emcy,
            tpdo_missed_in_a_row: fb.missed_cycles,
            tpdo_missed_total: fb.tpdo_missed_total,
            tpdo_late_total: fb.tpdo_late_total,
            heartbeats: fb.heartbeats,
            last_command: fb.last_command,
            effort_actual: fb.effort_actual,
        }
    }

    /// The CiA 402 state of the statusword.
    pub fn state(&self) -> Option<Cia402State> {
        self.statusword.map(Cia402State::from_statusword)
    }

    /// Whether what a user watches changed (statusword, NMT state, EMCY); the counters
    /// change every cycle and are not compared.
    pub fn state_differs(&self, other: &Self) -> bool {
        (self.node, self.statusword, self.nmt, self.last_emcy)
            != (other.node, other.statusword, other.nmt, other.last_emcy)
    }

    /// "OperationEnabled (0x0237)", or "no TPDO yet".
    pub fn state_text(&self) -> String {
        match (self.state(), self.statusword) {
            (Some(state), Some(sw)) => format!("{state:?} (0x{sw:04X})"),
            _ => "no TPDO yet".into(),
        }
    }

    /// "EMCY 0x4210, error register 0x01", or "no EMCY".
    pub fn emcy_text(&self) -> String {
        match self.last_emcy {
            Some((0, reg)) => format!("EMCY error reset, error register 0x{reg:02X}"),
            Some((code, reg)) => format!("EMCY 0x{code:04X}, error register 0x{reg:02X}"),
            None => "no EMCY".into(),
        }
    }
}

/// Every drive's state and the bus counters, at one moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveReport<const N: usize> {
    pub drives: [DriveStatus; N],
    pub counters: CanCounters,
    /// Whether the plant holds a latched fault.
    pub faulted: bool,
}

impl<const N: usize> DriveReport<N> {
    /// Whether a drive's state or the fault latch differs from `other`'s.
    pub fn state_differs(&self, other: &Self) -> bool {
        self.faulted != other.faulted
            || self
                .drives
                .iter()
                .zip(&other.drives)
                .any(|(a, b)| a.state_differs(b))
    }
}
