//! The real arm over CAN: CANopen frames, the bus seam, the EPOS driver and the virtual
//! drive used to rehearse without hardware.
//!
//! - codec (pure): [`frame`] (CAN frame, COB-IDs, NMT, SYNC, heartbeat, EMCY), [`sdo`]
//!   (expedited SDO), [`pdo`] (the fixed RPDO1/TPDO1 mapping, CiA 402 words);
//! - the bus seam: [`bus`] ([`CanBus`], SocketCAN) and [`memory_bus`] (tests, virtual
//!   drives);
//! - the driver: [`settings`] (per-joint and bus settings, unit conversions), [`epos`]
//!   (objects and configuration writes), [`master`] (SDO, NMT, bring-up, CiA 402),
//!   [`cycle`] (SYNC, TPDO collection, watchdogs) and [`plant`] ([`CanPlant`]);
//! - the drives' live state: [`status`] ([`DriveReport`], passed on by the backend);
//! - rehearsal: [`virtual_drive`] (one EPOS), [`virtual_bench`] (the simulated arm with
//!   its drives) and [`virtual_can`] (the whole CAN arm in process, [`VirtualCanArm`]).

pub mod bus;
pub mod cycle;
pub mod epos;
pub mod frame;
pub mod master;
pub mod memory_bus;
pub mod pdo;
pub mod plant;
pub mod sdo;
pub mod settings;
mod settings_example;
mod sim_equivalent;
pub mod status;
#[cfg(test)]
mod test_support;
pub mod virtual_bench;
pub mod virtual_can;
pub mod virtual_drive;

pub use bus::{BusError, CanBus, SocketCanBus};
pub use cycle::CanCounters;
pub use frame::{CanFrame, NodeId};
pub use memory_bus::{MemoryBus, MemoryEndpoint, Responder};
pub use plant::CanPlant;
pub use settings::{CanFile, CanSettings, Profile};
pub use sim_equivalent::with_bus_effects;
pub use status::{DriveReport, DriveStatus};
pub use virtual_bench::{VirtualBench, spawn_bench};
pub use virtual_can::VirtualCanArm;
pub use virtual_drive::{DriveFaults, DriveMismatch, VirtualDrive};
