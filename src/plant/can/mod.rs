//! The real arm over CAN: CANopen frames, the bus seam, the EPOS driver and the virtual
//! drive used to rehearse without hardware.
//!
//! - codec (pure): [`frame`] (CAN frame, COB-IDs, NMT, SYNC, heartbeat, EMCY), [`sdo`]
//!   (expedited SDO), [`pdo`] (the fixed RPDO1/TPDO1 mapping, CiA 402 words);
//! - the bus seam: [`bus`] ([`CanBus`], SocketCAN) and [`memory_bus`] (tests, virtual
//!   drives).

pub mod bus;
pub mod frame;
pub mod memory_bus;
pub mod pdo;
pub mod sdo;
#[cfg(test)]
mod test_support;

pub use bus::{BusError, CanBus, SocketCanBus};
pub use frame::{CanFrame, NodeId};
pub use memory_bus::{MemoryBus, MemoryEndpoint, Responder};
