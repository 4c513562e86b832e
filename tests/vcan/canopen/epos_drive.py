"""One EPOS-like CiA 402 drive on a python-canopen LocalNode, recording what the master did.

python-canopen's LocalNode serves SDO, produces heartbeats (0x1017) and encodes PDOs from
their mapping; a device answers NMT reset, runs the CiA 402 state machine and sends its
TPDOs at SYNC itself, which is what this class adds. Every callback runs on the network's
receive thread; the lists it fills are read once the network is disconnected.
"""

import threading
import time

import canopen

import epos_od

SOD, RTSO, SO, OE, QSA, FAULT = (
    "SWITCH ON DISABLED", "READY TO SWITCH ON", "SWITCHED ON", "OPERATION ENABLED",
    "QUICK STOP ACTIVE", "FAULT",
)
STATUSWORD = {SOD: 0x0040, RTSO: 0x0021, SO: 0x0023, OE: 0x0027, QSA: 0x0007, FAULT: 0x0008}
NMT_OPERATIONAL = 5


def next_state(state, cw, last_cw):
    """The CiA 402 device control state machine (transitions 2-12, 15, 16)."""
    if state == FAULT:
        return SOD if cw & 0x80 and not last_cw & 0x80 else FAULT
    if cw & 0x80:
        return state
    if cw & 0x02 == 0:  # disable voltage: 7, 9, 10, 12
        return SOD
    if cw & 0x06 == 0x02:  # quick stop: 11 from operation enabled, else 7 or 10
        return QSA if state == OE else (SOD if state in (RTSO, SO) else state)
    if cw & 0x07 == 0x06 and state in (SOD, SO, OE):  # shutdown: 2, 6, 8
        return RTSO
    if cw & 0x0F == 0x07 and state in (RTSO, OE):  # switch on 3, disable operation 5
        return SO
    if cw & 0x0F == 0x0F and state in (SO, QSA):  # enable operation: 4, 16
        return OE
    return state


class EposLikeDrive:
    def __init__(self, net, joint, base_counts):
        self.net, self.joint = net, joint
        self.id, self.profile = joint["node_id"], joint["profile"]
        p = epos_od.PROFILES[self.profile]
        self.command_index, self.effort_index, self.mode = p["command"], p["effort"], p["mode"]
        rated = round(joint.get("rated_torque_nm", 0) * 1000) if self.profile == "epos4" else None
        self.node = canopen.LocalNode(self.id, epos_od.build(self.id, self.profile, rated))
        self.lock = threading.RLock()
        self.internal = False
        self.state, self.command, self.last_cw = SOD, 0, 0
        self.base_counts, self.counts = base_counts, base_counts
        self.syncs, self.tpdo_counts, self.rpdos = [], [], []
        self.sdo_writes, self.sdo_reads, self.nmt_commands = [], [], []
        self.states, self.controlwords, self.aborts, self.master_heartbeats = [], [], [], []
        self.bootups, self.maps, self.started_at, self.master_cob = 0, None, None, None
        self.heartbeat_running_at_start = False
        net.add_node(self.node)
        net.unsubscribe(0, self.node.nmt.on_command)
        net.subscribe(0, self.on_nmt)
        net.subscribe(0x80, self.on_sync)
        self.node.add_read_callback(self.on_read)
        self.node.add_write_callback(self.on_write)
        self.node.rpdo[1].add_callback(self.on_rpdo)
        abort = self.node.sdo.abort

        def recording_abort(code=0x08000000):
            self.aborts.append((self.node.sdo._index, self.node.sdo._subindex, code))
            abort(code)

        self.node.sdo.abort = recording_abort

    def power_on(self):
        with self.lock:
            self.reset(whole_node=True)

    def reset(self, whole_node):
        """NMT reset node / communication: reset values, boot-up, pre-operational."""
        self.internal = True
        try:
            self._reset(whole_node)
        finally:
            self.internal = False

    def _reset(self, whole_node):
        self.node.nmt.stop_heartbeat()
        for index in list(self.node.data_store):
            if whole_node or index < 0x2000:
                del self.node.data_store[index]
        if whole_node:
            self.set_state(SOD)
            self.command = 0
        if self.master_cob is not None:
            self.net.unsubscribe(self.master_cob, self.on_master_heartbeat)
            self.master_cob = None
        self.maps = None
        self.node.nmt.send_command(0x81 if whole_node else 0x82)  # state 0: boot-up frame
        self.bootups += 1
        self.node.nmt.send_command(0x80)  # pre-operational; heartbeat per 0x1017

    def on_nmt(self, can_id, data, timestamp):
        command, target = data[0], data[1]
        if target not in (0, self.id):
            return
        with self.lock:
            self.nmt_commands.append((time.monotonic(), command))
            if command in (0x81, 0x82):
                self.reset(whole_node=command == 0x81)
                return
            was = self.node.nmt._state
            self.node.nmt.on_command(can_id, data, timestamp)
            if command == 0x01 and was != NMT_OPERATIONAL:
                self.on_started()

    def on_started(self):
        """NMT start: take the PDO configuration the master wrote, as python-canopen reads it."""
        self.internal = True
        try:
            rpdo, tpdo = self.node.rpdo[1], self.node.tpdo[1]
            rpdo.read()
            tpdo.read()
            raw = lambda i, s: int.from_bytes(self.node.sdo.upload(i, s), "little")
            self.maps = {
                "rpdo1": [(v.index, v.subindex, v.length) for v in rpdo.map],
                "rpdo1_com": (raw(0x1400, 1), rpdo.trans_type),
                "tpdo1": [(v.index, v.subindex, v.length) for v in tpdo.map],
                "tpdo1_com": (raw(0x1800, 1), tpdo.trans_type),
                "tpdo2_4_cob_ids": [raw(0x1800 + n, 1) for n in (1, 2, 3)],
                "consumer": raw(0x1016, 1),
                "producer_ms": raw(0x1017, 0),
            }
        finally:
            self.internal = False
        self.started_at = self.started_at or time.monotonic()
        self.heartbeat_running_at_start = self.node.nmt._send_task is not None
        master = self.maps["consumer"] >> 16
        if master and self.master_cob is None:
            self.master_cob = 0x700 + master
            self.net.subscribe(self.master_cob, self.on_master_heartbeat)

    def on_master_heartbeat(self, can_id, data, timestamp):
        self.master_heartbeats.append((time.monotonic(), data[0] if data else None))

    def set_state(self, state):
        if state != self.state or not self.states:
            self.states.append((time.monotonic(), state))
        self.state = state

    def apply_controlword(self, cw, via):
        new = next_state(self.state, cw, self.last_cw)
        self.last_cw = cw
        if new == OE and self.state != OE:
            self.command = 0  # enabling starts from zero command
        self.controlwords.append((time.monotonic(), cw, via, self.state, new))
        self.set_state(new)

    def statusword(self):
        sw = STATUSWORD[self.state] | 0x0200  # remote
        if self.state in (SO, OE, QSA):
            sw |= 0x0010  # voltage enabled
        return sw

    def mode_shown(self):
        return self.node.object_dictionary[0x6060].decode_raw(
            self.node.data_store.get(0x6060, {}).get(0, b"\x00"))

    def effort(self):
        return self.command if self.state == OE and self.mode_shown() == self.mode else 0

    def value(self, index):
        return {0x6041: self.statusword, 0x6061: self.mode_shown, 0x6064: lambda: self.counts,
                self.effort_index: self.effort}.get(index, lambda: None)()

    def on_read(self, index, subindex, od, **_):
        with self.lock:
            if not self.internal:
                self.sdo_reads.append((time.monotonic(), index, subindex))
            return self.value(index)

    def on_write(self, index, subindex, od, data, **_):
        if self.internal:
            return
        with self.lock:
            value = od.decode_raw(data)
            self.sdo_writes.append((time.monotonic(), index, subindex, value))
            if index == 0x6040:
                self.apply_controlword(value, "sdo")
            elif index == self.command_index:
                self.command = value

    def on_rpdo(self, pdo_map):
        with self.lock:
            if self.node.nmt._state != NMT_OPERATIONAL:
                return
            values = {v.index: v.raw for v in pdo_map}
            command, cw = values.get(self.command_index), values.get(0x6040)
            if command is not None:
                self.command = command
            if cw is not None:
                self.apply_controlword(cw, "rpdo")
            self.rpdos.append((time.monotonic(), cw, command, self.state))

    def on_sync(self, can_id, data, timestamp):
        with self.lock:
            self.syncs.append(time.monotonic())
            if self.state == QSA:
                self.set_state(SOD)  # the quick stop has completed
            if self.node.nmt._state != NMT_OPERATIONAL or self.maps is None:
                return
            tpdo = self.node.tpdo[1]
            if not tpdo.enabled:
                return
            # A triangle of 5 counts about the pose: never a frozen encoder, always near it.
            self.counts = self.base_counts + abs(len(self.tpdo_counts) % 10 - 5)
            for var in tpdo.map:
                v = self.value(var.index)
                if v is not None:
                    var.raw = v
            tpdo.transmit()
            self.tpdo_counts.append(self.counts)
