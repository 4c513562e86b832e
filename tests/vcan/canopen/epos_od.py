"""The object dictionary of an EPOS-like CiA 402 drive, built in code for python-canopen.

What adaptune's master reads, writes and maps (see docs/can-bench.md, "What goes on the
bus"), written down here from CiA 301/402 and Maxon's EPOS2/EPOS4 firmware documentation
rather than from adaptune's own table, plus the PDO communication records a CiA 301
device has. Also the preset reader both scripts use for their expectations.
"""

import tomllib

from canopen import objectdictionary as od

DEVICE_TYPE_CIA402 = 0x00020192  # profile 402, servo drive
PDO_DISABLED = 0x80000000

# Per profile: mode of operation, the command RPDO1 carries and the effort TPDO1 carries.
PROFILES = {
    "epos2": {"mode": -3, "command": 0x2030, "effort": 0x6078},  # current mode, mA
    "epos4": {"mode": 10, "command": 0x6071, "effort": 0x6077},  # CST, per mille
}

# The PDO maps adaptune's docs promise, as (index, sub, bits).
def rpdo1_map(profile):
    return [(0x6040, 0, 16), (PROFILES[profile]["command"], 0, 16)]


def tpdo1_map(profile):
    return [(0x6041, 0, 16), (0x6064, 0, 32), (PROFILES[profile]["effort"], 0, 16)]


def _var(name, index, sub, data_type, access, default=None):
    v = od.ODVariable(name, index, sub)
    v.data_type = data_type
    v.access_type = access
    v.default = default
    return v


def _record(dictionary, index, name, members):
    record = od.ODRecord(name, index)
    for sub, (member, data_type, access, default) in enumerate(members):
        record.add_member(_var(member, index, sub, data_type, access, default))
    dictionary.add_object(record)


def _pdo(dictionary, com_index, map_index, cob_id, name):
    u8, u32 = od.UNSIGNED8, od.UNSIGNED32
    _record(
        dictionary,
        com_index,
        f"{name} communication parameter",
        [
            ("Highest sub-index supported", u8, "const", 2),
            ("COB-ID", u32, "rw", cob_id),
            ("Transmission type", u8, "rw", 255),
        ],
    )
    entries = [("Number of mapped objects", u8, "rw", 0)]
    entries += [(f"Mapped object {i}", u32, "rw", 0) for i in range(1, 9)]
    _record(dictionary, map_index, f"{name} mapping parameter", entries)


def build(node_id, profile, rated_torque_mnm=None, tpdos=4):
    """The dictionary of drive `node_id` with `profile` ("epos2" or "epos4"): RPDO1 and
    `tpdos` TPDOs, heartbeats, the CiA 402 objects and the profile's command and effort."""
    u8, u16, u32 = od.UNSIGNED8, od.UNSIGNED16, od.UNSIGNED32
    i8, i16, i32 = od.INTEGER8, od.INTEGER16, od.INTEGER32
    d = od.ObjectDictionary()
    d.node_id = node_id
    d.add_object(_var("Device type", 0x1000, 0, u32, "ro", DEVICE_TYPE_CIA402))
    d.add_object(_var("Error register", 0x1001, 0, u8, "ro", 0))
    _record(
        d,
        0x1016,
        "Consumer heartbeat time",
        [("Number of entries", u8, "const", 1), ("Consumer heartbeat time 1", u32, "rw", 0)],
    )
    d.add_object(_var("Producer heartbeat time", 0x1017, 0, u16, "rw", 0))
    _pdo(d, 0x1400, 0x1600, PDO_DISABLED | (0x200 + node_id), "RPDO1")
    for n in range(tpdos):
        cob = PDO_DISABLED | (0x180 + 0x100 * n + node_id)
        _pdo(d, 0x1800 + n, 0x1A00 + n, cob, f"TPDO{n + 1}")
    d.add_object(_var("Controlword", 0x6040, 0, u16, "rw", 0))
    d.add_object(_var("Statusword", 0x6041, 0, u16, "ro", 0))
    d.add_object(_var("Modes of operation", 0x6060, 0, i8, "rw", 0))
    d.add_object(_var("Modes of operation display", 0x6061, 0, i8, "ro", 0))
    d.add_object(_var("Position actual value", 0x6064, 0, i32, "ro", 0))
    d.add_object(_var("Velocity actual value", 0x606C, 0, i32, "ro", 0))
    if profile == "epos2":
        d.add_object(_var("Current mode setting value", 0x2030, 0, i16, "rw", 0))
        d.add_object(_var("Current actual value", 0x6078, 0, i16, "ro", 0))
    elif profile == "epos4":
        d.add_object(_var("Target torque", 0x6071, 0, i16, "rw", 0))
        d.add_object(_var("Motor rated torque", 0x6076, 0, u32, "rw", rated_torque_mnm or 0))
        d.add_object(_var("Torque actual value", 0x6077, 0, i16, "ro", 0))
    else:
        raise ValueError(f"profile {profile!r}: must be epos2 or epos4")
    return d


def load_preset(path):
    """The [can] section of a scenario file: (bus table, list of joint tables)."""
    with open(path, "rb") as f:
        can = tomllib.load(f)["can"]
    return can.get("bus", {}), can["joints"]


def load_hold_deg(path):
    """The joint angles of the scenario's hold demand ([demand] type = "hold")."""
    with open(path, "rb") as f:
        demand = tomllib.load(f)["demand"]
    if demand.get("type") != "hold":
        raise ValueError(f"{path}: [demand] must be a hold (the drives stand at its pose)")
    return demand["q_deg"]


def counts_at(joint, q_deg):
    """The encoder count at joint angle `q_deg`, per the units in docs/can-bench.md."""
    per_deg = joint.get("counts_per_rev", 2048) * joint["gear_ratio"] / 360.0
    return round(joint.get("direction", 1) * q_deg * per_deg + joint.get("zero_offset_counts", 0))


def max_command(joint):
    """The largest command adaptune may send, in the drive's unit (its current limit)."""
    if joint["profile"] == "epos2":
        return int(joint["max_current_a"] * 1000.0)
    kt, rated = joint["torque_constant_nm_per_a"], joint["rated_torque_nm"]
    return int(joint["max_current_a"] * kt / rated * 1000.0)


def expected_command(joint, tau_nm):
    """The drive command for joint torque `tau_nm`, per the units in docs/can-bench.md."""
    motor_nm = joint.get("direction", 1) * tau_nm / joint["gear_ratio"]
    if joint["profile"] == "epos2":
        raw = motor_nm / joint["torque_constant_nm_per_a"] * 1000.0
    else:
        raw = motor_nm / joint["rated_torque_nm"] * 1000.0
    limit = max_command(joint)
    return max(-limit, min(limit, round(raw)))
