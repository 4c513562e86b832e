//! Pure CANopen frame encode/decode, the core: the CAN frame, node ids and COB-IDs,
//! NMT, SYNC, heartbeat/boot-up and EMCY.
//!
//! Together with [`super::sdo`] (expedited SDO) and [`super::pdo`] (the project's fixed
//! RPDO1/TPDO1 mapping and the CiA 402 words) this owns the byte-level meaning of every
//! CANopen frame the project sends or receives. It does no I/O: no sockets, no clocks,
//! no threads, no allocation. Both ends use it: the master encodes requests and decodes
//! responses, the virtual drive decodes requests and encodes responses.
//!
//! Addressed messages follow one convention: `encode(&self, node) -> CanFrame` and
//! `decode(&CanFrame) -> Result<(NodeId, Self), FrameError>`. Every decoder checks the
//! COB-ID, then the payload length, and never panics on arbitrary bytes.
//! Segmented and block SDO transfers are out of scope and decode to
//! [`FrameError::Unsupported`].

use std::fmt;
use thiserror::Error;

/// Highest 11-bit standard CAN identifier.
pub const MAX_STANDARD_ID: u16 = 0x7FF;
/// Largest classic CAN payload, in bytes.
pub const MAX_PAYLOAD_BYTES: usize = 8;

/// Everything that can go wrong building or decoding a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum FrameError {
    /// The identifier does not fit in 11 bits.
    #[error("CAN id {id:#05X} is not an 11-bit standard id")]
    BadId { id: u16 },
    /// More than 8 payload bytes were given to [`CanFrame::new`].
    #[error("CAN payload of {got} bytes exceeds 8")]
    PayloadTooLong { got: usize },
    /// A node id outside `1..=127`.
    #[error("node id {node} is outside 1..=127")]
    BadNode { node: u8 },
    /// A PDO number outside `1..=4`.
    #[error("PDO number {pdo_number} is outside 1..=4")]
    BadPdoNumber { pdo_number: u8 },
    /// The frame's COB-ID is not the message type this decoder handles.
    #[error("{what}: COB-ID {id:#05X} is not this message type")]
    WrongCobId { what: &'static str, id: u16 },
    /// Wrong payload length. For SYNC `expected` is the maximum (1); for SDO data
    /// it is the maximum (4) or the accessor's type size.
    #[error("{what}: expected {expected} bytes, got {got}")]
    WrongLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// A command specifier or state byte this module does not know.
    #[error("{what}: unknown byte {byte:#04X}")]
    UnknownCommand { what: &'static str, byte: u8 },
    /// A valid CANopen feature this module deliberately does not implement.
    #[error("unsupported: {0}")]
    Unsupported(&'static str),
}

pub(super) const fn wrong_len(what: &'static str, expected: usize, got: usize) -> FrameError {
    FrameError::WrongLength {
        what,
        expected,
        got,
    }
}

pub(super) const fn unknown(what: &'static str, byte: u8) -> FrameError {
    FrameError::UnknownCommand { what, byte }
}

/// A classic CAN 2.0A data frame: 11-bit id and up to 8 payload bytes.
///
/// Fields are public for cheap interop with the socket layer; [`CanFrame::new`] is the
/// validating constructor. Bytes of `data` past `len` are zero in every frame this
/// module builds. Decoders treat `len > 8` as a wrong length, never as an index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CanFrame {
    /// 11-bit standard identifier (COB-ID), `0..=0x7FF`.
    pub id: u16,
    /// Payload length in bytes, `0..=8`.
    pub len: u8,
    /// Payload; only the first `len` bytes are meaningful.
    pub data: [u8; 8],
}

impl CanFrame {
    /// Builds a frame, rejecting ids above 0x7FF and payloads longer than 8 bytes.
    pub fn new(id: u16, payload: &[u8]) -> Result<Self, FrameError> {
        if id > MAX_STANDARD_ID {
            return Err(FrameError::BadId { id });
        }
        if payload.len() > MAX_PAYLOAD_BYTES {
            return Err(FrameError::PayloadTooLong { got: payload.len() });
        }
        Ok(build(id, payload))
    }

    /// The meaningful payload bytes (clamped to 8 if `len` was set out of range).
    pub fn payload(&self) -> &[u8] {
        let n = usize::from(self.len).min(MAX_PAYLOAD_BYTES);
        &self.data[..n]
    }
}

/// Frame from an id valid by construction and at most 8 bytes (extra bytes dropped).
pub(super) fn build(id: u16, payload: &[u8]) -> CanFrame {
    let (mut data, n) = ([0u8; 8], payload.len().min(MAX_PAYLOAD_BYTES));
    data[..n].copy_from_slice(&payload[..n]);
    let len = n as u8;
    CanFrame { id, len, data }
}

/// The payload as an array, if and only if it is exactly `N` bytes long.
pub(super) fn exact<const N: usize>(
    frame: &CanFrame,
    what: &'static str,
) -> Result<[u8; N], FrameError> {
    let got = usize::from(frame.len);
    let payload = frame.data.get(..got).unwrap_or(&[]);
    <[u8; N]>::try_from(payload).map_err(|_| wrong_len(what, N, got))
}

/// The node of a `base + node` COB-ID, or `WrongCobId`.
pub(super) fn node_of(
    frame: &CanFrame,
    base: u16,
    what: &'static str,
) -> Result<NodeId, FrameError> {
    match NodeId::new((frame.id & 0x7F) as u8) {
        Ok(node) if frame.id & !0x7F == base => Ok(node),
        _ => Err(FrameError::WrongCobId { what, id: frame.id }),
    }
}

// --- Node ids and COB-IDs ----------------------------------------------------

/// A CANopen node id, guaranteed to be in `1..=127`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct NodeId(u8);

impl NodeId {
    /// Lowest valid node id.
    pub const MIN: u8 = 1;
    /// Highest valid node id.
    pub const MAX: u8 = 127;

    /// Validates a raw node id.
    pub const fn new(raw: u8) -> Result<Self, FrameError> {
        if raw >= Self::MIN && raw <= Self::MAX {
            Ok(Self(raw))
        } else {
            Err(FrameError::BadNode { node: raw })
        }
    }

    /// The raw node id, `1..=127`.
    pub const fn get(self) -> u8 {
        self.0
    }
}

impl fmt::Display for NodeId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

/// NMT node control (master -> all nodes).
pub const COB_NMT: u16 = 0x000;
/// SYNC (exactly 0x080; 0x081..=0x0FF are EMCY).
pub const COB_SYNC: u16 = 0x080;
/// EMCY base; the COB-ID is base + node.
pub const COB_EMCY_BASE: u16 = 0x080;
/// TPDO1..4 bases (drive -> master); the COB-ID is base + node.
pub const COB_TPDO_BASE: [u16; 4] = [0x180, 0x280, 0x380, 0x480];
/// RPDO1..4 bases (master -> drive); the COB-ID is base + node.
pub const COB_RPDO_BASE: [u16; 4] = [0x200, 0x300, 0x400, 0x500];
/// SDO server -> client (responses) base.
pub const COB_SDO_TX_BASE: u16 = 0x580;
/// SDO client -> server (requests) base.
pub const COB_SDO_RX_BASE: u16 = 0x600;
/// Heartbeat / boot-up base.
pub const COB_HEARTBEAT_BASE: u16 = 0x700;

/// EMCY COB-ID of `node` (0x080 + node).
pub const fn emcy_id(node: NodeId) -> u16 {
    COB_EMCY_BASE + node.0 as u16
}

/// TPDO `pdo_number` (1..=4) COB-ID of `node`.
pub fn tpdo_id(pdo_number: u8, node: NodeId) -> Result<u16, FrameError> {
    pdo_id(&COB_TPDO_BASE, pdo_number, node)
}

/// RPDO `pdo_number` (1..=4) COB-ID of `node`.
pub fn rpdo_id(pdo_number: u8, node: NodeId) -> Result<u16, FrameError> {
    pdo_id(&COB_RPDO_BASE, pdo_number, node)
}

fn pdo_id(bases: &[u16; 4], pdo_number: u8, node: NodeId) -> Result<u16, FrameError> {
    let base = pdo_number
        .checked_sub(1)
        .and_then(|i| bases.get(usize::from(i)));
    let base = base.ok_or(FrameError::BadPdoNumber { pdo_number })?;
    Ok(base + u16::from(node.0))
}

/// SDO server -> client COB-ID of `node` (0x580 + node).
pub const fn sdo_tx_id(node: NodeId) -> u16 {
    COB_SDO_TX_BASE + node.0 as u16
}

/// SDO client -> server COB-ID of `node` (0x600 + node).
pub const fn sdo_rx_id(node: NodeId) -> u16 {
    COB_SDO_RX_BASE + node.0 as u16
}

/// Heartbeat / boot-up COB-ID of `node` (0x700 + node).
pub const fn heartbeat_id(node: NodeId) -> u16 {
    COB_HEARTBEAT_BASE + node.0 as u16
}

/// What a COB-ID means under the CiA 301 predefined connection set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CobKind {
    Nmt,
    Sync,
    Emcy(NodeId),
    /// TPDO number (1..=4) and node.
    Tpdo(u8, NodeId),
    /// RPDO number (1..=4) and node.
    Rpdo(u8, NodeId),
    SdoTx(NodeId),
    SdoRx(NodeId),
    Heartbeat(NodeId),
    /// Anything else (TIME 0x100, LSS, base + node 0, ids above 0x7FF, ...).
    Unknown(u16),
}

/// Classifies a COB-ID. Total: every `u16` maps to some [`CobKind`].
pub fn classify(id: u16) -> CobKind {
    let Ok(node) = NodeId::new((id & 0x7F) as u8) else {
        return match id {
            COB_NMT => CobKind::Nmt,
            COB_SYNC => CobKind::Sync,
            _ => CobKind::Unknown(id),
        };
    };
    match id & !0x7F {
        0x080 => CobKind::Emcy(node),
        0x180 => CobKind::Tpdo(1, node),
        0x200 => CobKind::Rpdo(1, node),
        0x280 => CobKind::Tpdo(2, node),
        0x300 => CobKind::Rpdo(2, node),
        0x380 => CobKind::Tpdo(3, node),
        0x400 => CobKind::Rpdo(3, node),
        0x480 => CobKind::Tpdo(4, node),
        0x500 => CobKind::Rpdo(4, node),
        0x580 => CobKind::SdoTx(node),
        0x600 => CobKind::SdoRx(node),
        0x700 => CobKind::Heartbeat(node),
        _ => CobKind::Unknown(id),
    }
}

// --- NMT, SYNC, heartbeat, EMCY ---------------------------------------------

/// NMT node-control command specifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NmtCommand {
    Start = 0x01,
    Stop = 0x02,
    PreOperational = 0x80,
    ResetNode = 0x81,
    ResetCommunication = 0x82,
}

impl NmtCommand {
    pub const fn as_byte(self) -> u8 {
        self as u8
    }

    pub const fn from_byte(byte: u8) -> Result<Self, FrameError> {
        match byte {
            0x01 => Ok(Self::Start),
            0x02 => Ok(Self::Stop),
            0x80 => Ok(Self::PreOperational),
            0x81 => Ok(Self::ResetNode),
            0x82 => Ok(Self::ResetCommunication),
            _ => Err(unknown("NMT command", byte)),
        }
    }
}

/// Which nodes an NMT command addresses (node byte 0 = all).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NmtTarget {
    All,
    Node(NodeId),
}

/// An NMT node-control frame: id 0x000, `[command, target]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Nmt {
    pub command: NmtCommand,
    pub target: NmtTarget,
}

impl Nmt {
    pub fn encode(&self) -> CanFrame {
        let target = match self.target {
            NmtTarget::All => 0,
            NmtTarget::Node(node) => node.get(),
        };
        build(COB_NMT, &[self.command.as_byte(), target])
    }

    pub fn decode(frame: &CanFrame) -> Result<Self, FrameError> {
        if frame.id != COB_NMT {
            return Err(FrameError::WrongCobId {
                what: "NMT",
                id: frame.id,
            });
        }
        let [command, target] = exact(frame, "NMT")?;
        let target = match target {
            0 => NmtTarget::All,
            raw => NmtTarget::Node(NodeId::new(raw)?),
        };
        Ok(Self {
            command: NmtCommand::from_byte(command)?,
            target,
        })
    }
}

/// SYNC frame: id 0x080 with no payload, or with a 1-byte counter (CiA 301 counts
/// 1..=240; any byte value is encoded and accepted here).
pub fn encode_sync(counter: Option<u8>) -> CanFrame {
    match counter {
        None => build(COB_SYNC, &[]),
        Some(counter) => build(COB_SYNC, &[counter]),
    }
}

/// Decodes a SYNC frame, returning its counter if present.
pub fn decode_sync(frame: &CanFrame) -> Result<Option<u8>, FrameError> {
    if frame.id != COB_SYNC {
        return Err(FrameError::WrongCobId {
            what: "SYNC",
            id: frame.id,
        });
    }
    match frame.len {
        0 => Ok(None),
        1 => Ok(Some(frame.data[0])),
        got => Err(wrong_len("SYNC", 1, usize::from(got))),
    }
}

/// NMT state reported in a heartbeat (`BootUp` is the one-off boot-up message).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NmtState {
    BootUp = 0x00,
    Stopped = 0x04,
    Operational = 0x05,
    PreOperational = 0x7F,
}

impl NmtState {
    pub const fn as_byte(self) -> u8 {
        self as u8
    }

    /// Unknown state bytes (including a node-guarding toggle bit 7) are an error.
    pub const fn from_byte(byte: u8) -> Result<Self, FrameError> {
        match byte {
            0x00 => Ok(Self::BootUp),
            0x04 => Ok(Self::Stopped),
            0x05 => Ok(Self::Operational),
            0x7F => Ok(Self::PreOperational),
            _ => Err(unknown("NMT state", byte)),
        }
    }

    /// Heartbeat / boot-up frame: id 0x700 + node, `[state]`.
    pub fn encode_heartbeat(self, node: NodeId) -> CanFrame {
        build(heartbeat_id(node), &[self.as_byte()])
    }

    pub fn decode_heartbeat(frame: &CanFrame) -> Result<(NodeId, Self), FrameError> {
        let node = node_of(frame, COB_HEARTBEAT_BASE, "heartbeat")?;
        let [state] = exact(frame, "heartbeat")?;
        Ok((node, Self::from_byte(state)?))
    }
}

/// An emergency message: id 0x080 + node, 8 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Emcy {
    /// CiA 301 / device error code (0x0000 = error reset / no error).
    pub error_code: u16,
    /// Error register, object 0x1001.
    pub error_register: u8,
    /// Bytes 3..8, manufacturer specific.
    pub manufacturer_specific: [u8; 5],
}

impl Emcy {
    /// True for the "error reset / no error" EMCY (error code 0).
    pub const fn is_error_reset(&self) -> bool {
        self.error_code == 0
    }

    pub fn encode(&self, node: NodeId) -> CanFrame {
        let [c0, c1] = self.error_code.to_le_bytes();
        let [m0, m1, m2, m3, m4] = self.manufacturer_specific;
        let data = [c0, c1, self.error_register, m0, m1, m2, m3, m4];
        build(emcy_id(node), &data)
    }

    pub fn decode(frame: &CanFrame) -> Result<(NodeId, Self), FrameError> {
        let node = node_of(frame, COB_EMCY_BASE, "EMCY")?;
        let [c0, c1, error_register, m0, m1, m2, m3, m4] = exact(frame, "EMCY")?;
        let error_code = u16::from_le_bytes([c0, c1]);
        let manufacturer_specific = [m0, m1, m2, m3, m4];
        Ok((
            node,
            Self {
                error_code,
                error_register,
                manufacturer_specific,
            },
        ))
    }
}

#[cfg(test)]
#[path = "frame_tests.rs"]
mod tests;
