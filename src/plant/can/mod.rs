//! The real arm over CAN: CANopen frames, the bus seam, the EPOS driver and the virtual
//! drive used to rehearse without hardware.
//!
//! - codec (pure): [`frame`] (CAN frame, COB-IDs, NMT, SYNC, heartbeat, EMCY), [`sdo`]
//!   (expedited SDO), [`pdo`] (the fixed RPDO1/TPDO1 mapping, CiA 402 words);

pub mod frame;
pub mod pdo;
pub mod sdo;
#[cfg(test)]
mod test_support;
