//! The EPOS object dictionary subset the project uses (index, sub-index, name, type) and
//! the SDO writes that configure one drive for the 1 kHz cycle: mode of operation, the
//! fixed RPDO1/TPDO1 mapping with synchronous transmission, and the heartbeats.
//!
//! Pure data: the master ([`super::master`]) sends these writes, the virtual drive
//! ([`super::virtual_drive`]) builds its dictionary from the same table.

use super::frame::NodeId;
use super::sdo::SdoData;
use super::settings::{BusSettings, JointSettings, Profile};

/// One object-dictionary entry: where it is, what it is called, how wide it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Object {
    pub index: u16,
    pub sub: u8,
    pub name: &'static str,
    /// Width in bytes (1, 2 or 4).
    pub size_bytes: u8,
    pub writable: bool,
}

const fn obj(index: u16, sub: u8, name: &'static str, size_bytes: u8, writable: bool) -> Object {
    Object {
        index,
        sub,
        name,
        size_bytes,
        writable,
    }
}

pub const DEVICE_TYPE: Object = obj(0x1000, 0, "device type", 4, false);
pub const ERROR_REGISTER: Object = obj(0x1001, 0, "error register", 1, false);
pub const CONSUMER_HEARTBEAT: Object = obj(0x1016, 1, "consumer heartbeat time", 4, true);
pub const PRODUCER_HEARTBEAT: Object = obj(0x1017, 0, "producer heartbeat time", 2, true);
pub const RPDO1_COB_ID: Object = obj(0x1400, 1, "RPDO1 COB-ID", 4, true);
pub const RPDO1_TRANSMISSION: Object = obj(0x1400, 2, "RPDO1 transmission type", 1, true);
pub const RPDO1_MAP_COUNT: Object = obj(0x1600, 0, "RPDO1 number of mapped objects", 1, true);
pub const RPDO1_MAP_1: Object = obj(0x1600, 1, "RPDO1 mapping 1", 4, true);
pub const RPDO1_MAP_2: Object = obj(0x1600, 2, "RPDO1 mapping 2", 4, true);
pub const TPDO1_COB_ID: Object = obj(0x1800, 1, "TPDO1 COB-ID", 4, true);
pub const TPDO1_TRANSMISSION: Object = obj(0x1800, 2, "TPDO1 transmission type", 1, true);
pub const TPDO2_COB_ID: Object = obj(0x1801, 1, "TPDO2 COB-ID", 4, true);
pub const TPDO3_COB_ID: Object = obj(0x1802, 1, "TPDO3 COB-ID", 4, true);
pub const TPDO4_COB_ID: Object = obj(0x1803, 1, "TPDO4 COB-ID", 4, true);
pub const TPDO1_MAP_COUNT: Object = obj(0x1A00, 0, "TPDO1 number of mapped objects", 1, true);
pub const TPDO1_MAP_1: Object = obj(0x1A00, 1, "TPDO1 mapping 1", 4, true);
pub const TPDO1_MAP_2: Object = obj(0x1A00, 2, "TPDO1 mapping 2", 4, true);
pub const TPDO1_MAP_3: Object = obj(0x1A00, 3, "TPDO1 mapping 3", 4, true);
pub const CURRENT_SETPOINT: Object = obj(0x2030, 0, "current mode setting value (mA)", 2, true);
pub const CONTROLWORD: Object = obj(0x6040, 0, "controlword", 2, true);
pub const STATUSWORD: Object = obj(0x6041, 0, "statusword", 2, false);
pub const MODES_OF_OPERATION: Object = obj(0x6060, 0, "modes of operation", 1, true);
pub const MODES_DISPLAY: Object = obj(0x6061, 0, "modes of operation display", 1, false);
pub const POSITION_ACTUAL: Object = obj(0x6064, 0, "position actual value", 4, false);
pub const VELOCITY_ACTUAL: Object = obj(0x606C, 0, "velocity actual value", 4, false);
pub const TARGET_TORQUE: Object = obj(0x6071, 0, "target torque (per mille)", 2, true);
pub const RATED_TORQUE: Object = obj(0x6076, 0, "motor rated torque (mN·m)", 4, true);
pub const TORQUE_ACTUAL: Object = obj(0x6077, 0, "torque actual value (per mille)", 2, false);
pub const CURRENT_ACTUAL: Object = obj(0x6078, 0, "current actual value (mA)", 2, false);

/// Every object above, for name look-ups and the virtual drive's dictionary.
pub const OBJECTS: &[Object] = &[
    DEVICE_TYPE,
    ERROR_REGISTER,
    CONSUMER_HEARTBEAT,
    PRODUCER_HEARTBEAT,
    RPDO1_COB_ID,
    RPDO1_TRANSMISSION,
    RPDO1_MAP_COUNT,
    RPDO1_MAP_1,
    RPDO1_MAP_2,
    TPDO1_COB_ID,
    TPDO1_TRANSMISSION,
    TPDO2_COB_ID,
    TPDO3_COB_ID,
    TPDO4_COB_ID,
    TPDO1_MAP_COUNT,
    TPDO1_MAP_1,
    TPDO1_MAP_2,
    TPDO1_MAP_3,
    CURRENT_SETPOINT,
    CONTROLWORD,
    STATUSWORD,
    MODES_OF_OPERATION,
    MODES_DISPLAY,
    POSITION_ACTUAL,
    VELOCITY_ACTUAL,
    TARGET_TORQUE,
    RATED_TORQUE,
    TORQUE_ACTUAL,
    CURRENT_ACTUAL,
];

/// The name of `index:sub`, or "an object unknown to adaptune".
pub fn object_name(index: u16, sub: u8) -> &'static str {
    OBJECTS
        .iter()
        .find(|o| o.index == index && o.sub == sub)
        .map_or("an object unknown to adaptune", |o| o.name)
}

/// The CiA 402 device type of a servo drive: profile 402, additional information 0x0002.
pub const DEVICE_TYPE_CIA402: u32 = 0x0002_0192;
/// PDO COB-ID bit 31: the PDO is disabled.
pub const PDO_DISABLED: u32 = 0x8000_0000;
/// Transmission type 1: synchronous, every SYNC.
pub const TRANSMISSION_SYNC_EVERY: u8 = 1;

/// The command object RPDO1 carries for a profile.
pub fn command_object(profile: Profile) -> Object {
    match profile {
        Profile::Epos2 => CURRENT_SETPOINT,
        Profile::Epos4 => TARGET_TORQUE,
    }
}

/// The effort object TPDO1 carries for a profile.
pub fn effort_object(profile: Profile) -> Object {
    match profile {
        Profile::Epos2 => CURRENT_ACTUAL,
        Profile::Epos4 => TORQUE_ACTUAL,
    }
}

/// A PDO mapping entry: index, sub-index and length in bits.
pub fn mapping_entry(o: Object) -> u32 {
    (u32::from(o.index) << 16) | (u32::from(o.sub) << 8) | (u32::from(o.size_bytes) * 8)
}

/// One configuration write.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Write {
    pub object: Object,
    pub data: SdoData,
}

fn w(object: Object, data: SdoData) -> Write {
    Write { object, data }
}

/// The writes that configure a drive, in order: mode of operation, RPDO1 and TPDO1 (each
/// disabled, mapped, set synchronous, enabled), TPDO2..4 disabled, the drive's heartbeat
/// and its consumer entry for the master's heartbeat.
pub fn configuration_writes(joint: &JointSettings, bus: &BusSettings) -> Vec<Write> {
    let node = u32::from(joint.node.get());
    let mode = joint.profile.mode_of_operation();
    let consumer = (u32::from(bus.master_node.get()) << 16) | u32::from(bus.heartbeat_timeout_ms);
    let mut writes = vec![
        w(MODES_OF_OPERATION, SdoData::from_i8(mode)),
        w(
            RPDO1_COB_ID,
            SdoData::from_u32(PDO_DISABLED | (0x200 + node)),
        ),
        w(RPDO1_MAP_COUNT, SdoData::from_u8(0)),
        w(RPDO1_MAP_1, SdoData::from_u32(mapping_entry(CONTROLWORD))),
        w(
            RPDO1_MAP_2,
            SdoData::from_u32(mapping_entry(command_object(joint.profile))),
        ),
        w(RPDO1_MAP_COUNT, SdoData::from_u8(2)),
        w(
            RPDO1_TRANSMISSION,
            SdoData::from_u8(TRANSMISSION_SYNC_EVERY),
        ),
        w(RPDO1_COB_ID, SdoData::from_u32(0x200 + node)),
        w(
            TPDO1_COB_ID,
            SdoData::from_u32(PDO_DISABLED | (0x180 + node)),
        ),
        w(TPDO1_MAP_COUNT, SdoData::from_u8(0)),
        w(TPDO1_MAP_1, SdoData::from_u32(mapping_entry(STATUSWORD))),
        w(
            TPDO1_MAP_2,
            SdoData::from_u32(mapping_entry(POSITION_ACTUAL)),
        ),
        w(
            TPDO1_MAP_3,
            SdoData::from_u32(mapping_entry(effort_object(joint.profile))),
        ),
        w(TPDO1_MAP_COUNT, SdoData::from_u8(3)),
        w(
            TPDO1_TRANSMISSION,
            SdoData::from_u8(TRANSMISSION_SYNC_EVERY),
        ),
        w(TPDO1_COB_ID, SdoData::from_u32(0x180 + node)),
    ];
    for (o, base) in [
        (TPDO2_COB_ID, 0x280),
        (TPDO3_COB_ID, 0x380),
        (TPDO4_COB_ID, 0x480),
    ] {
        writes.push(w(o, SdoData::from_u32(PDO_DISABLED | (base + node))));
    }
    writes.push(w(
        PRODUCER_HEARTBEAT,
        SdoData::from_u16(bus.drive_heartbeat_ms),
    ));
    writes.push(w(CONSUMER_HEARTBEAT, SdoData::from_u32(consumer)));
    writes
}

/// Object and value as `0x6060:00 (modes of operation) = -3` for messages.
pub fn describe_write(object: Object, data: &SdoData) -> String {
    format!(
        "0x{:04X}:{:02X} ({}) = {}",
        object.index,
        object.sub,
        object.name,
        data.to_i32()
    )
}

/// `node N` for messages.
pub fn node_text(node: NodeId) -> String {
    format!("node {node}")
}
