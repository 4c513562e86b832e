//! Pure encode/decode of the project's fixed PDO mapping (RPDO1, TPDO1) and the CiA 402
//! controlword constants and statusword state decoding.

use super::frame::{
    COB_RPDO_BASE, COB_TPDO_BASE, CanFrame, FrameError, NodeId, build, exact, node_of,
};

/// RPDO1 (master -> drive, 0x200 + node), 4 bytes: controlword u16 LE, command i16 LE.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RpdoCommand {
    /// CiA 402 controlword, object 0x6040.
    pub controlword: u16,
    /// EPOS2: current setpoint in mA (object 0x2030). EPOS4: target torque in per
    /// mille of rated torque (object 0x6071).
    pub command: i16,
}

impl RpdoCommand {
    pub const PAYLOAD_BYTES: usize = 4;

    pub fn encode(&self, node: NodeId) -> CanFrame {
        let [c0, c1] = self.controlword.to_le_bytes();
        let [v0, v1] = self.command.to_le_bytes();
        build(COB_RPDO_BASE[0] + u16::from(node.get()), &[c0, c1, v0, v1])
    }

    pub fn decode(frame: &CanFrame) -> Result<(NodeId, Self), FrameError> {
        let node = node_of(frame, COB_RPDO_BASE[0], "RPDO1")?;
        let [c0, c1, v0, v1] = exact(frame, "RPDO1")?;
        let controlword = u16::from_le_bytes([c0, c1]);
        Ok((
            node,
            Self {
                controlword,
                command: i16::from_le_bytes([v0, v1]),
            },
        ))
    }
}

/// TPDO1 (drive -> master, 0x180 + node), 8 bytes: statusword u16 LE, position
/// actual i32 LE, effort actual i16 LE.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TpdoFeedback {
    /// CiA 402 statusword, object 0x6041.
    pub statusword: u16,
    /// Position actual value, object 0x6064, in encoder counts.
    pub position_counts: i32,
    /// EPOS2: current actual in mA. EPOS4: torque actual (object 0x6077) in per
    /// mille of rated torque.
    pub effort_actual: i16,
}

impl TpdoFeedback {
    pub const PAYLOAD_BYTES: usize = 8;

    pub fn encode(&self, node: NodeId) -> CanFrame {
        let [s0, s1] = self.statusword.to_le_bytes();
        let [p0, p1, p2, p3] = self.position_counts.to_le_bytes();
        let [e0, e1] = self.effort_actual.to_le_bytes();
        let id = COB_TPDO_BASE[0] + u16::from(node.get());
        build(id, &[s0, s1, p0, p1, p2, p3, e0, e1])
    }

    pub fn decode(frame: &CanFrame) -> Result<(NodeId, Self), FrameError> {
        let node = node_of(frame, COB_TPDO_BASE[0], "TPDO1")?;
        let [s0, s1, p0, p1, p2, p3, e0, e1] = exact(frame, "TPDO1")?;
        let feedback = Self {
            statusword: u16::from_le_bytes([s0, s1]),
            position_counts: i32::from_le_bytes([p0, p1, p2, p3]),
            effort_actual: i16::from_le_bytes([e0, e1]),
        };
        Ok((node, feedback))
    }
}

// --- CiA 402 ----------------------------------------------------------------

/// CiA 402 controlword commands (object 0x6040).
pub mod controlword {
    pub const DISABLE_VOLTAGE: u16 = 0x0000;
    pub const QUICK_STOP: u16 = 0x0002;
    pub const SHUTDOWN: u16 = 0x0006;
    pub const SWITCH_ON: u16 = 0x0007;
    pub const ENABLE_OPERATION: u16 = 0x000F;
    /// A rising edge of bit 7 resets a fault.
    pub const FAULT_RESET: u16 = 0x0080;
}

/// CiA 402 power state machine state, decoded from the statusword (object 0x6041).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cia402State {
    NotReadyToSwitchOn,
    SwitchOnDisabled,
    ReadyToSwitchOn,
    SwitchedOn,
    OperationEnabled,
    QuickStopActive,
    FaultReactionActive,
    Fault,
    /// A statusword matching none of the state patterns.
    Unknown(u16),
}

impl Cia402State {
    /// Decodes the state bits (0..3, 5, 6); the masks are mutually exclusive.
    pub const fn from_statusword(sw: u16) -> Self {
        match (sw & 0x4F, sw & 0x6F) {
            (0x00, _) => Self::NotReadyToSwitchOn,
            (0x40, _) => Self::SwitchOnDisabled,
            (0x08, _) => Self::Fault,
            (0x0F, _) => Self::FaultReactionActive,
            (_, 0x21) => Self::ReadyToSwitchOn,
            (_, 0x23) => Self::SwitchedOn,
            (_, 0x27) => Self::OperationEnabled,
            (_, 0x07) => Self::QuickStopActive,
            _ => Self::Unknown(sw),
        }
    }

    /// A minimal statusword in this state (only the state bits set), for the virtual
    /// drive; `Unknown(sw)` gives back `sw`.
    pub const fn statusword(self) -> u16 {
        match self {
            Self::NotReadyToSwitchOn => 0x0000,
            Self::SwitchOnDisabled => 0x0040,
            Self::ReadyToSwitchOn => 0x0021,
            Self::SwitchedOn => 0x0023,
            Self::OperationEnabled => 0x0027,
            Self::QuickStopActive => 0x0007,
            Self::FaultReactionActive => 0x000F,
            Self::Fault => 0x0008,
            Self::Unknown(sw) => sw,
        }
    }
}

#[cfg(test)]
#[path = "pdo_tests.rs"]
mod tests;
