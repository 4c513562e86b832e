"""python-canopen 2.4.1 as the CANopen master against `adaptune virtual-drive`.

Per drive of the preset (EPOS2 and EPOS4 profiles): NMT boot-up, SDO reads and writes,
the SDO abort codes for a missing object, a missing sub-index, a read-only object and a
wrong length, heartbeats in each NMT state, no SDO answers when stopped, the CiA 402 state
machine over SDO (python-canopen's BaseNode402), the heartbeat-consumer fault with its
EMCY and a fault reset, and then the PDO path: RPDO1/TPDO1 configured by python-canopen's
PdoMap.save(), SYNC at 100 Hz, the state machine over PDOs and the effort following the
command.

Usage: master_checks.py IFACE PRESET
"""

import faulthandler
import logging
import statistics
import sys
import threading
import time

import canopen
from canopen.profiles.p402 import BaseNode402

import epos_od
from checks import Checks

ABORT_MISSING_OBJECT = 0x06020000
ABORT_MISSING_SUB = 0x06090011
ABORT_READ_ONLY = 0x06010002
ABORT_LENGTH = 0x06070010
EMCY_HEARTBEAT_LOST = 0x8130
SYNC_PERIOD_S = 0.01  # 100 Hz: what Python under TCG keeps up with

CHECKS = [
    "nmt.bootup", "sdo.read.device_type", "sdo.read.rpdo1_cob_id_default",
    "sdo.read.statusword", "sdo.write_read.heartbeat_time", "sdo.write.mode",
    "sdo.abort.missing_object", "sdo.abort.missing_subindex", "sdo.abort.read_only_statusword",
    "sdo.abort.read_only_device_type", "sdo.abort.wrong_length",
    "heartbeat.pre_operational", "heartbeat.operational", "heartbeat.stopped",
    "nmt.stopped_no_sdo", "cia402.switch_on_disabled", "cia402.operation_enabled",
    "cia402.effort_follows_command", "cia402.disable_operation", "cia402.quick_stop",
    "cia402.disable_voltage", "emcy.heartbeat_lost", "cia402.fault", "cia402.fault_reset",
    "pdo.configured", "pdo.tpdo_on_sync", "pdo.cia402_operation_enabled",
    "pdo.effort_follows_rpdo", "pdo.cia402_switch_on_disabled",
]
PER_PROFILE_CHECKS = {"epos4": ["sdo.read.rated_torque"]}


class Heartbeats:
    """Every heartbeat of a node: (monotonic time, state byte)."""

    def __init__(self, network, node_id):
        self.seen = []
        self.changed = threading.Condition()
        network.subscribe(0x700 + node_id, self.on_frame)

    def on_frame(self, can_id, data, timestamp):
        with self.changed:
            self.seen.append((time.monotonic(), data[0] if data else None))
            self.changed.notify_all()

    def wait(self, since, pred, timeout_s):
        """The heartbeats after index `since` once `pred` accepts them, or None."""
        deadline = time.monotonic() + timeout_s
        with self.changed:
            while not pred(self.seen[since:]):
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self.changed.wait(left)
            return self.seen[since:]


def expect_abort(c, name, action, code):
    try:
        action()
    except canopen.SdoAbortedError as e:
        return c.equal(name, e.code, code, "abort code")
    return c.check(name, False, "no abort: the drive accepted it")


def nmt_and_sdo(c, net, node, hb, joint):
    nid, profile = node.id, joint["profile"]
    # Reset communication, again every second until a boot-up answers (the drive process
    # may still be opening the interface).
    booted, deadline = None, time.monotonic() + 10.0
    while booted is None and time.monotonic() < deadline:
        mark = len(hb.seen)
        node.nmt.send_command(0x82)
        booted = hb.wait(mark, lambda s: any(state == 0 for _, state in s), 1.0)
    c.check("nmt.bootup", booted is not None, f"boot-up 0x{0x700 + nid:03X} [00] seen: {booted}")
    up = lambda i, s=0: node.sdo.upload(i, s)
    u32 = lambda b: int.from_bytes(b, "little", signed=False)
    c.equal("sdo.read.device_type", u32(up(0x1000)), epos_od.DEVICE_TYPE_CIA402, "0x1000")
    c.equal("sdo.read.rpdo1_cob_id_default", u32(up(0x1400, 1)) & 0x1FFFFFFF, 0x200 + nid,
            "0x1400:01 after reset communication, valid bit masked (the pre-defined set)")
    sw = u32(up(0x6041))
    c.check("sdo.read.statusword", sw & 0x4F == 0x40, f"0x6041 = 0x{sw:04X}: switch on disabled")
    if profile == "epos4":
        want = round(joint["rated_torque_nm"] * 1000)
        c.equal("sdo.read.rated_torque", u32(up(0x6076)), want, "0x6076 (mN·m)")
    node.sdo.download(0x1017, 0, (20).to_bytes(2, "little"))
    c.equal("sdo.write_read.heartbeat_time", u32(up(0x1017)), 20, "0x1017 read back")
    mode = epos_od.PROFILES[profile]["mode"]
    node.sdo.download(0x6060, 0, mode.to_bytes(1, "little", signed=True))
    shown = int.from_bytes(up(0x6061), "little", signed=True)
    c.equal("sdo.write.mode", shown, mode, "0x6061 after writing 0x6060")
    expect_abort(c, "sdo.abort.missing_object", lambda: up(0x2100), ABORT_MISSING_OBJECT)
    expect_abort(c, "sdo.abort.missing_subindex", lambda: up(0x1017, 1), ABORT_MISSING_SUB)
    expect_abort(c, "sdo.abort.read_only_statusword",
                 lambda: node.sdo.download(0x6041, 0, b"\x06\x00"), ABORT_READ_ONLY)
    expect_abort(c, "sdo.abort.read_only_device_type",
                 lambda: node.sdo.download(0x1000, 0, b"\x00\x00\x00\x00"), ABORT_READ_ONLY)
    expect_abort(c, "sdo.abort.wrong_length",
                 lambda: node.sdo.download(0x1017, 0, b"\x14"), ABORT_LENGTH)


def heartbeat_states(c, node, hb):
    mark = len(hb.seen)
    got = hb.wait(mark, lambda s: len(s) >= 10, 5.0) or hb.seen[mark:]
    gaps_ms = [1e3 * (b[0] - a[0]) for a, b in zip(got, got[1:])]
    median = statistics.median(gaps_ms) if gaps_ms else None
    states = {s for _, s in got}
    c.check("heartbeat.pre_operational",
            len(got) >= 10 and states == {0x7F} and 10 <= median <= 40,
            f"{len(got)} heartbeats, states {sorted(states)} (0x7F), median period {median} ms (20)")
    for command, state, name in ((0x01, 0x05, "heartbeat.operational"),
                                 (0x02, 0x04, "heartbeat.stopped")):
        mark = len(hb.seen)
        node.nmt.send_command(command)
        got = hb.wait(mark, lambda s: len(s) >= 2 and s[-1][1] == state and s[-2][1] == state, 3.0)
        c.check(name, got is not None, f"NMT 0x{command:02X}: two heartbeats with state "
                f"0x{state:02X}; last seen {[s for _, s in hb.seen[-3:]]}")
    try:  # one attempt: python-canopen's MAX_RETRIES = 1 means no retry
        node.sdo.upload(0x1000, 0)
        c.check("nmt.stopped_no_sdo", False, "a stopped node answered an SDO upload")
    except canopen.SdoCommunicationError as e:
        c.check("nmt.stopped_no_sdo", True, f"no answer while stopped ({e})")
    mark = len(hb.seen)
    node.nmt.send_command(0x80)  # back to pre-operational for the state machine
    hb.wait(mark, lambda s: s and s[-1][1] == 0x7F, 3.0)


def cia402_over_sdo(c, net, node, joint):
    profile = joint["profile"]
    command, effort = epos_od.PROFILES[profile]["command"], epos_od.PROFILES[profile]["effort"]
    i16 = lambda b: int.from_bytes(b, "little", signed=True)
    node.setup_402_state_machine(read_pdos=False)  # statusword and controlword by SDO
    c.equal("cia402.switch_on_disabled", node.state, "SWITCH ON DISABLED", "first state")
    node.state = "OPERATION ENABLED"
    c.equal("cia402.operation_enabled", node.state, "OPERATION ENABLED", "after the walk")
    node.sdo.download(command, 0, (300).to_bytes(2, "little", signed=True))
    c.equal("cia402.effort_follows_command", i16(node.sdo.upload(effort, 0)), 300,
            f"0x{effort:04X} after 0x{command:04X} = 300")
    node.state = "SWITCHED ON"
    got = i16(node.sdo.upload(effort, 0))
    c.check("cia402.disable_operation", node.state == "SWITCHED ON" and got == 0,
            f"state {node.state}, effort {got} (0)")
    node.state = "OPERATION ENABLED"
    node.state = "QUICK STOP ACTIVE"
    c.equal("cia402.quick_stop", node.state, "QUICK STOP ACTIVE", "after controlword 0x02")
    node.state = "SWITCH ON DISABLED"
    c.equal("cia402.disable_voltage", node.state, "SWITCH ON DISABLED", "after controlword 0x00")
    # The heartbeat consumer: master 0x7E, 150 ms; one heartbeat, then silence.
    node.sdo.download(0x1016, 1, ((0x7E << 16) | 150).to_bytes(4, "little"))
    node.state = "OPERATION ENABLED"
    logged = len(node.emcy.log)
    net.send_message(0x77E, [0x05])
    deadline = time.monotonic() + 3.0
    while len(node.emcy.log) == logged and time.monotonic() < deadline:
        time.sleep(0.01)
    codes = [e.code for e in node.emcy.log[logged:]]
    c.check("emcy.heartbeat_lost", EMCY_HEARTBEAT_LOST in codes,
            f"EMCY codes {[hex(x) for x in codes]} (0x8130)")
    c.equal("cia402.fault", node.state, "FAULT", "after the master heartbeat stopped")
    node.sdo.download(0x1016, 1, (0).to_bytes(4, "little"))
    node.state = "SWITCH ON DISABLED"  # fault reset: controlword 0x80
    c.equal("cia402.fault_reset", node.state, "SWITCH ON DISABLED", "after controlword 0x80")


def pdo_cycle(c, net, node, joint):
    profile = joint["profile"]
    command, effort = epos_od.PROFILES[profile]["command"], epos_od.PROFILES[profile]["effort"]
    rpdo, tpdo = node.rpdo[1], node.tpdo[1]
    rpdo.read()
    rpdo.clear()
    for index in (0x6040, command):
        rpdo.add_variable(index)
    rpdo.trans_type, rpdo.enabled = 1, True
    rpdo.save()
    tpdo.read()
    tpdo.clear()
    for index in (0x6041, 0x6064, effort):
        tpdo.add_variable(index)
    tpdo.trans_type, tpdo.enabled = 1, True
    tpdo.save()
    back = [int.from_bytes(node.sdo.upload(0x1A00, s), "little") for s in range(4)]
    want = [3] + [(i << 16) | (s << 8) | b for i, s, b in epos_od.tpdo1_map(profile)]
    c.equal("pdo.configured", back, want, "0x1A00:00..03 read back after PdoMap.save()")
    node.nmt.send_command(0x01)
    node.setup_402_state_machine(read_pdos=False)  # now statusword by TPDO, controlword by RPDO
    rpdo[0x6040].raw = 0
    rpdo[command].raw = 0
    rpdo.start(SYNC_PERIOD_S)
    net.sync.start(SYNC_PERIOD_S)
    try:
        stamp = tpdo.wait_for_reception(3.0)
        c.check("pdo.tpdo_on_sync", stamp is not None and tpdo[0x6041].raw & 0x4F == 0x40,
                f"TPDO1 0x{0x180 + node.id:03X} after SYNC: statusword "
                f"0x{tpdo[0x6041].raw:04X}, position {tpdo[0x6064].raw}")
        node.state = "OPERATION ENABLED"
        c.equal("pdo.cia402_operation_enabled", node.state, "OPERATION ENABLED", "by PDO")
        rpdo[command].raw = 400
        deadline = time.monotonic() + 3.0
        while tpdo[effort].raw != 400 and time.monotonic() < deadline:
            tpdo.wait_for_reception(0.5)
        c.equal("pdo.effort_follows_rpdo", tpdo[effort].raw, 400, f"TPDO 0x{effort:04X}")
        rpdo[command].raw = 0
        node.state = "SWITCH ON DISABLED"
        c.equal("pdo.cia402_switch_on_disabled", node.state, "SWITCH ON DISABLED", "by PDO")
    finally:
        net.sync.stop()
        rpdo.stop()


def main():
    logging.basicConfig(level=logging.ERROR, format="%(name)s: %(message)s")
    # A hang fails the run with every thread's stack instead of the VM's timeout.
    faulthandler.dump_traceback_later(90, exit=True)
    iface, preset = sys.argv[1], sys.argv[2]
    _, joints = epos_od.load_preset(preset)
    names = []
    for j in joints:
        tag = f"[node {j['node_id']} {j['profile']}]"
        names += [f"{n} {tag}" for n in CHECKS + PER_PROFILE_CHECKS.get(j["profile"], [])]
    checks = Checks("python-canopen master", names)

    def body(all_checks):
        net = canopen.Network()
        net.connect(interface="socketcan", channel=iface)
        try:
            for j in joints:
                tag = f"[node {j['node_id']} {j['profile']}]"
                c = Tagged(all_checks, tag)
                node = BaseNode402(j["node_id"], epos_od.build(j["node_id"], j["profile"],
                                                               tpdos=1))
                net.add_node(node)
                node.sdo.RESPONSE_TIMEOUT, node.sdo.MAX_RETRIES = 1.0, 1
                for attr in ("TIMEOUT_SWITCH_STATE_FINAL", "TIMEOUT_SWITCH_STATE_SINGLE",
                             "TIMEOUT_CHECK_TPDO"):
                    setattr(node, attr, 3.0)
                hb = Heartbeats(net, node.id)
                nmt_and_sdo(c, net, node, hb, j)
                heartbeat_states(c, node, hb)
                cia402_over_sdo(c, net, node, j)
                pdo_cycle(c, net, node, j)
        finally:
            net.disconnect()

    sys.exit(checks.run(body))


class Tagged:
    """The checks of one drive: names get the drive's tag."""

    def __init__(self, checks, tag):
        self.checks, self.tag = checks, tag

    def check(self, name, ok, detail=""):
        return self.checks.check(f"{name} {self.tag}", ok, detail)

    def equal(self, name, got, want, what=""):
        return self.checks.equal(f"{name} {self.tag}", got, want, what)


if __name__ == "__main__":
    main()
