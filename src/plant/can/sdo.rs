//! Pure expedited SDO encode/decode (CiA 301): requests, responses, data and abort codes.
//!
//! Split from `frame.rs`; the same conventions hold (`encode(&self, node)`,
//! `decode(&CanFrame) -> Result<(NodeId, Self), FrameError>`, never panics on bytes).

use super::frame::{
    COB_SDO_RX_BASE, COB_SDO_TX_BASE, CanFrame, FrameError, NodeId, build, exact, node_of,
    sdo_rx_id, sdo_tx_id, unknown, wrong_len,
};
use std::fmt;

/// SDO abort code (CiA 301), displayed as hex plus a description.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SdoAbortCode(pub u32);

macro_rules! abort_codes {
    ($($name:ident = $code:literal, $text:literal;)*) => {
        impl SdoAbortCode {
            $(#[doc = $text] pub const $name: Self = Self($code);)*
            /// Every abort code this module names.
            pub const KNOWN: &'static [Self] = &[$(Self::$name),*];

            /// Human description; `"unknown abort code"` for codes not named here.
            pub const fn describe(self) -> &'static str {
                match self.0 {
                    $($code => $text,)*
                    _ => "unknown abort code",
                }
            }
        }
    };
}

abort_codes! {
    TOGGLE_BIT_NOT_ALTERNATED = 0x0503_0000, "toggle bit not alternated";
    SDO_PROTOCOL_TIMED_OUT = 0x0504_0000, "SDO protocol timed out";
    COMMAND_SPECIFIER_INVALID = 0x0504_0001, "client/server command specifier not valid or unknown";
    UNSUPPORTED_ACCESS = 0x0601_0000, "unsupported access to an object";
    WRITE_ONLY = 0x0601_0001, "attempt to read a write-only object";
    READ_ONLY = 0x0601_0002, "attempt to write a read-only object";
    OBJECT_DOES_NOT_EXIST = 0x0602_0000, "object does not exist in the object dictionary";
    CANNOT_MAP_TO_PDO = 0x0604_0041, "object cannot be mapped to the PDO";
    PDO_LENGTH_EXCEEDED = 0x0604_0042, "mapped objects would exceed the PDO length";
    HARDWARE_ERROR = 0x0606_0000, "access failed due to a hardware error";
    TYPE_LENGTH_MISMATCH = 0x0607_0010, "data type or length of service parameter does not match";
    DATA_TOO_LONG = 0x0607_0012, "data type does not match, length of service parameter too high";
    DATA_TOO_SHORT = 0x0607_0013, "data type does not match, length of service parameter too low";
    SUBINDEX_DOES_NOT_EXIST = 0x0609_0011, "sub-index does not exist";
    VALUE_RANGE_EXCEEDED = 0x0609_0030, "value range of parameter exceeded";
    VALUE_TOO_HIGH = 0x0609_0031, "value of parameter written too high";
    VALUE_TOO_LOW = 0x0609_0032, "value of parameter written too low";
    GENERAL_ERROR = 0x0800_0000, "general error";
    CANNOT_TRANSFER = 0x0800_0020, "data cannot be transferred or stored to the application";
    CANNOT_TRANSFER_LOCAL_CONTROL = 0x0800_0021,
        "data cannot be transferred or stored because of local control";
    CANNOT_TRANSFER_DEVICE_STATE = 0x0800_0022,
        "data cannot be transferred or stored because of the present device state";
}

impl fmt::Display for SdoAbortCode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "0x{:08X} ({})", self.0, self.describe())
    }
}

/// Expedited SDO data: 1 to 4 little-endian bytes. Unused bytes are kept zero, so
/// equality compares size and value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SdoData {
    size_bytes: u8,
    bytes: [u8; 4],
}

macro_rules! sdo_data_types {
    ($($ty:ty => $from:ident, $as:ident;)*) => {$(
        impl SdoData {
            pub fn $from(value: $ty) -> Self {
                Self::padded(&value.to_le_bytes())
            }

            /// The value, if the data is exactly this type's size.
            pub fn $as(&self) -> Result<$ty, FrameError> {
                Ok(<$ty>::from_le_bytes(self.exact()?))
            }
        }

        impl From<$ty> for SdoData {
            fn from(value: $ty) -> Self {
                Self::$from(value)
            }
        }
    )*};
}

sdo_data_types! {
    u8 => from_u8, as_u8;
    i8 => from_i8, as_i8;
    u16 => from_u16, as_u16;
    i16 => from_i16, as_i16;
    u32 => from_u32, as_u32;
    i32 => from_i32, as_i32;
}

impl SdoData {
    /// From 1..=4 little-endian bytes (e.g. a 3-byte object).
    pub fn from_le_bytes(src: &[u8]) -> Result<Self, FrameError> {
        match src.len() {
            1..=4 => Ok(Self::padded(src)),
            got => Err(wrong_len("expedited SDO data", 4, got)),
        }
    }

    /// `src` clamped to 1..=4 bytes (an empty `src` gives one zero byte).
    fn padded(src: &[u8]) -> Self {
        let (mut bytes, n) = ([0u8; 4], src.len().min(4));
        bytes[..n].copy_from_slice(&src[..n]);
        let size_bytes = n.max(1) as u8;
        Self { size_bytes, bytes }
    }

    /// Number of data bytes, 1..=4.
    pub const fn size_bytes(&self) -> usize {
        self.size_bytes as usize
    }

    /// The data bytes, little-endian.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes[..self.size_bytes().min(4)]
    }

    /// Zero-extended value, whatever the size.
    pub const fn to_u32(&self) -> u32 {
        u32::from_le_bytes(self.bytes)
    }

    /// Sign-extended value from the data's own width (1-byte 0xFF is -1).
    pub const fn to_i32(&self) -> i32 {
        let shift = match self.size_bytes {
            1 => 24,
            2 => 16,
            3 => 8,
            _ => 0,
        };
        ((self.to_u32() << shift) as i32) >> shift
    }

    fn exact<const N: usize>(&self) -> Result<[u8; N], FrameError> {
        let got = self.size_bytes();
        <[u8; N]>::try_from(self.as_bytes()).map_err(|_| wrong_len("expedited SDO data", N, got))
    }

    /// Expedited initiate command byte with size indicated: n = 4 - size in bits 3..2.
    fn command(&self, base: u8) -> u8 {
        base | ((4 - self.size_bytes.clamp(1, 4)) << 2)
    }
}

/// Client -> server SDO (sent by the master on 0x600 + node).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SdoRequest {
    /// Expedited download (write).
    Download { index: u16, sub: u8, data: SdoData },
    /// Initiate upload (read).
    Upload { index: u16, sub: u8 },
    Abort {
        index: u16,
        sub: u8,
        code: SdoAbortCode,
    },
}

/// Server -> client SDO (sent by the drive on 0x580 + node).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SdoResponse {
    DownloadAck {
        index: u16,
        sub: u8,
    },
    /// Expedited upload data.
    UploadData {
        index: u16,
        sub: u8,
        data: SdoData,
    },
    Abort {
        index: u16,
        sub: u8,
        code: SdoAbortCode,
    },
}

const SDO_DOWNLOAD_EXPEDITED: u8 = 0x23; // ccs=1, e=1, s=1
const SDO_UPLOAD_REQUEST: u8 = 0x40; // ccs=2
const SDO_UPLOAD_EXPEDITED: u8 = 0x43; // scs=2, e=1, s=1
const SDO_DOWNLOAD_ACK: u8 = 0x60; // scs=3
const SDO_ABORT: u8 = 0x80; // cs=4

/// An SDO frame: 8 bytes, `[command, index LE, sub, tail]`.
fn sdo_frame(id: u16, command: u8, (index, sub): (u16, u8), tail: [u8; 4]) -> CanFrame {
    let [i0, i1] = index.to_le_bytes();
    let [t0, t1, t2, t3] = tail;
    build(id, &[command, i0, i1, sub, t0, t1, t2, t3])
}

/// Expedited data of an initiate command byte: e=1 with s=1 gives 4 - n bytes,
/// e=1 with s=0 gives 4 bytes; e=0 (segmented) is unsupported.
fn expedited(cmd: u8, tail: [u8; 4], segmented: &'static str) -> Result<SdoData, FrameError> {
    if cmd & 0x02 == 0 {
        return Err(FrameError::Unsupported(segmented));
    }
    let size_bytes = if cmd & 0x01 == 0 {
        4 // s = 0: size not indicated
    } else {
        4 - usize::from((cmd >> 2) & 0x03) // n (bits 3..2) = unused bytes
    };
    Ok(SdoData::padded(tail.get(..size_bytes).unwrap_or(&tail)))
}

/// Error for a command specifier that is neither expedited initiate, upload nor abort.
const fn sdo_unhandled(command: u8, what: &'static str) -> FrameError {
    match command >> 5 {
        5 | 6 => FrameError::Unsupported("SDO block transfer"),
        7 => unknown(what, command),
        _ => FrameError::Unsupported("SDO segment (segmented transfer)"),
    }
}

impl SdoRequest {
    /// The object addressed, `(index, sub)`.
    pub const fn object(&self) -> (u16, u8) {
        match *self {
            Self::Download { index, sub, .. }
            | Self::Upload { index, sub }
            | Self::Abort { index, sub, .. } => (index, sub),
        }
    }

    pub fn encode(&self, node: NodeId) -> CanFrame {
        let (command, tail) = match *self {
            Self::Download { data, .. } => (data.command(SDO_DOWNLOAD_EXPEDITED), data.bytes),
            Self::Upload { .. } => (SDO_UPLOAD_REQUEST, [0; 4]),
            Self::Abort { code, .. } => (SDO_ABORT, code.0.to_le_bytes()),
        };
        sdo_frame(sdo_rx_id(node), command, self.object(), tail)
    }

    /// Decodes a request on 0x600 + node. Command-byte bits CiA 301 marks unused
    /// are ignored; e=1, s=0 is taken as 4 bytes.
    pub fn decode(frame: &CanFrame) -> Result<(NodeId, Self), FrameError> {
        let node = node_of(frame, COB_SDO_RX_BASE, "SDO request")?;
        let [cmd, i0, i1, sub, t0, t1, t2, t3] = exact(frame, "SDO request")?;
        let (index, tail) = (u16::from_le_bytes([i0, i1]), [t0, t1, t2, t3]);
        let code = SdoAbortCode(u32::from_le_bytes(tail));
        let request = match cmd >> 5 {
            1 => {
                let data = expedited(cmd, tail, "segmented SDO download (e=0)")?;
                Self::Download { index, sub, data }
            }
            2 => Self::Upload { index, sub },
            4 => Self::Abort { index, sub, code },
            _ => return Err(sdo_unhandled(cmd, "SDO client command specifier")),
        };
        Ok((node, request))
    }
}

impl SdoResponse {
    /// The object addressed, `(index, sub)`.
    pub const fn object(&self) -> (u16, u8) {
        match *self {
            Self::DownloadAck { index, sub }
            | Self::UploadData { index, sub, .. }
            | Self::Abort { index, sub, .. } => (index, sub),
        }
    }

    pub fn encode(&self, node: NodeId) -> CanFrame {
        let (command, tail) = match *self {
            Self::DownloadAck { .. } => (SDO_DOWNLOAD_ACK, [0; 4]),
            Self::UploadData { data, .. } => (data.command(SDO_UPLOAD_EXPEDITED), data.bytes),
            Self::Abort { code, .. } => (SDO_ABORT, code.0.to_le_bytes()),
        };
        sdo_frame(sdo_tx_id(node), command, self.object(), tail)
    }

    /// Decodes a response on 0x580 + node. Accepts 0x42 (expedited, size not
    /// indicated) as 4 bytes; command-byte bits CiA 301 marks unused are ignored.
    pub fn decode(frame: &CanFrame) -> Result<(NodeId, Self), FrameError> {
        let node = node_of(frame, COB_SDO_TX_BASE, "SDO response")?;
        let [cmd, i0, i1, sub, t0, t1, t2, t3] = exact(frame, "SDO response")?;
        let (index, tail) = (u16::from_le_bytes([i0, i1]), [t0, t1, t2, t3]);
        let code = SdoAbortCode(u32::from_le_bytes(tail));
        let response = match cmd >> 5 {
            3 => Self::DownloadAck { index, sub },
            2 => {
                let data = expedited(cmd, tail, "segmented SDO upload (e=0)")?;
                Self::UploadData { index, sub, data }
            }
            4 => Self::Abort { index, sub, code },
            _ => return Err(sdo_unhandled(cmd, "SDO server command specifier")),
        };
        Ok((node, response))
    }
}

#[cfg(test)]
#[path = "sdo_tests.rs"]
mod tests;
