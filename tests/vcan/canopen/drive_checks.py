"""The checks on what adaptune's master did to the EPOS-like drives (epos_drive.py), from
the drives' records and the run's CSV."""

import csv
import math
import statistics

import epos_od
from epos_drive import OE, RTSO, SO, SOD

GLOBAL_CHECKS = ["csv.rows", "sdo.no_aborts", "sync.count", "sync.period"]
DRIVE_CHECKS = [
    "nmt.bootup", "sdo.device_type_read", "sdo.mode", "pdo.rpdo1_map", "pdo.tpdo1_map",
    "pdo.tpdo2_4_disabled", "heartbeat.producer", "heartbeat.consumer", "heartbeat.master",
    "nmt.start_after_configuration", "cia402.enable_sequence", "rpdo.commands",
    "tpdo.positions", "cia402.clean_disable",
]
PER_PROFILE_CHECKS = {"epos4": ["sdo.rated_torque_read"]}


def read_csv(path):
    """The run's rows; none if the run wrote no CSV (it failed), so the checks still say
    what the drives saw."""
    try:
        with open(path, newline="") as f:
            return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    except FileNotFoundError:
        print(f"python-canopen drives: no {path}: the run wrote no samples", flush=True)
        return []


def check_global(c, bus, drives, rows):
    period_s = bus.get("sync_period_ms", 1.0) * 1e-3
    steps = {round(b["t_s"] - a["t_s"], 9) for a, b in zip(rows, rows[1:])}
    c.check("csv.rows", len(rows) >= 10 and steps == {round(period_s, 9)},
            f"{len(rows)} rows, time steps {sorted(steps)} s (one SYNC period, {period_s} s)")
    aborts = [(d.id, hex(i), s, hex(code)) for d in drives for i, s, code in d.aborts]
    c.check("sdo.no_aborts", not aborts, f"SDO aborts sent by the drives: {aborts}")
    counts = [len(d.syncs) for d in drives]
    c.check("sync.count", min(counts) >= len(rows), f"SYNCs seen {counts}, CSV rows {len(rows)}")
    gaps = [b - a for a, b in zip(drives[0].syncs, drives[0].syncs[1:])]
    median = statistics.median(gaps) if gaps else math.nan
    c.check("sync.period", 0.5 * period_s <= median <= 2.0 * period_s,
            f"median SYNC interval {median * 1e3:.2f} ms (period {period_s * 1e3} ms)")


def last_write(d, index, sub=0):
    values = [v for _, i, s, v in d.sdo_writes if (i, s) == (index, sub)]
    return values[-1] if values else None


def is_subsequence(want, seq):
    it = iter(seq)
    return all(any(x == w for x in it) for w in want)


def check_drive(c, bus, d, i, rows):
    tag = f"[node {d.id} {d.profile}]"
    ok = lambda name, cond, detail: c.check(f"{name} {tag}", cond, detail)
    eq = lambda name, got, want, what: c.equal(f"{name} {tag}", got, want, what)
    resets = [t for t, cmd in d.nmt_commands if cmd in (0x81, 0x82)]
    ok("nmt.bootup", resets and d.bootups == 1 + len(resets),
       f"{len(resets)} NMT resets from the master, {d.bootups} boot-ups sent (power-on + each)")
    reads = {(i_, s) for _, i_, s in d.sdo_reads}
    ok("sdo.device_type_read", (0x1000, 0) in reads, "the master read 0x1000:00")
    if d.profile == "epos4":
        ok("sdo.rated_torque_read", (0x6076, 0) in reads, "the master read 0x6076:00")
    eq("sdo.mode", last_write(d, 0x6060), d.mode, "0x6060 written")
    m = d.maps or {}
    rpdo_want = (epos_od.rpdo1_map(d.profile), (0x200 + d.id, 1))
    eq("pdo.rpdo1_map", (m.get("rpdo1"), m.get("rpdo1_com")), rpdo_want,
       "RPDO1 mapping (index, sub, bits) and (COB-ID, transmission type) at NMT start")
    tpdo_want = (epos_od.tpdo1_map(d.profile), (0x180 + d.id, 1))
    eq("pdo.tpdo1_map", (m.get("tpdo1"), m.get("tpdo1_com")), tpdo_want,
       "TPDO1 mapping and (COB-ID, transmission type) at NMT start")
    cobs = m.get("tpdo2_4_cob_ids") or []
    ok("pdo.tpdo2_4_disabled", len(cobs) == 3 and all(x & epos_od.PDO_DISABLED for x in cobs),
       f"TPDO2-4 COB-IDs {[hex(x) for x in cobs]} (bit 31 set)")
    hb_ms = bus.get("drive_heartbeat_ms", 50)
    ok("heartbeat.producer", m.get("producer_ms") == hb_ms and d.heartbeat_running_at_start,
       f"0x1017 = {m.get('producer_ms')} ms (expected {hb_ms}), producing: "
       f"{d.heartbeat_running_at_start}")
    master, timeout_ms = bus.get("master_node_id", 127), bus.get("heartbeat_timeout_ms", 150)
    eq("heartbeat.consumer", m.get("consumer"), (master << 16) | timeout_ms, "0x1016:01")
    check_master_heartbeat(ok, bus, d, timeout_ms)
    check_start(ok, d)
    check_enable(ok, d)
    check_commands(ok, d, i, rows)
    check_positions(ok, d, i, rows)
    check_disable(ok, d)


def check_master_heartbeat(ok, bus, d, timeout_ms):
    beats = d.master_heartbeats
    gaps_ms = [1e3 * (b[0] - a[0]) for a, b in zip(beats, beats[1:])]
    period = bus.get("master_heartbeat_ms", 50)
    median = statistics.median(gaps_ms) if gaps_ms else math.nan
    states = {s for _, s in beats}
    ok("heartbeat.master",
       len(beats) >= 5 and states == {0x05} and max(gaps_ms) < timeout_ms
       and 0.5 * period <= median <= 2 * period,
       f"{len(beats)} master heartbeats, states {sorted(states)} (5), median gap "
       f"{median:.1f} ms (period {period}), largest {max(gaps_ms, default=math.nan):.1f} ms "
       f"(consumer time {timeout_ms})")


def check_start(ok, d):
    starts = [t for t, cmd in d.nmt_commands if cmd == 0x01]
    config = [t for t, i, _, _ in d.sdo_writes if 0x1400 <= i <= 0x1A03 or i in (0x1016, 0x1017)]
    before = bool(starts and config and max(config) < starts[0])
    ok("nmt.start_after_configuration", before,
       f"{len(config)} configuration writes, {len(starts)} NMT starts, all writes before the "
       f"first start: {before}")


def check_enable(ok, d):
    sdo_cws = [cw for _, cw, via, _, _ in d.controlwords if via == "sdo"]
    states = [s for _, s in d.states]
    ok("cia402.enable_sequence",
       is_subsequence([0x06, 0x07, 0x0F], sdo_cws) and is_subsequence([RTSO, SO, OE], states),
       f"controlwords by SDO {[hex(x) for x in sdo_cws]}, states {states}")


def check_commands(ok, d, i, rows):
    got = [cmd for _, cw, cmd, state in d.rpdos if cw == 0x0F and state == OE]
    want = [epos_od.expected_command(d.joint, r[f"tau{i + 1}_nm"]) for r in rows]
    worst = max((abs(a - b) for a, b in zip(got, want)), default=None)
    ok("rpdo.commands", len(got) == len(want) and worst is not None and worst <= 1,
       f"{len(got)} RPDO1 commands with enable operation, {len(want)} CSV rows; largest "
       f"difference from the CSV torque's command {worst} (at most 1 for rounding); "
       f"first {got[:3]} vs {want[:3]}")


def check_positions(ok, d, i, rows):
    j = d.joint
    per_rad = j.get("counts_per_rev", 2048) * j["gear_ratio"] / (2 * math.pi)
    zero = j.get("zero_offset_counts", 0)
    sent = set(d.tpdo_counts)
    counts = [j.get("direction", 1) * r[f"q{i + 1}_rad"] * per_rad + zero for r in rows]
    off = [x for x in counts if abs(x - round(x)) > 1e-6 or round(x) not in sent]
    distinct = len({round(x) for x in counts})
    ok("tpdo.positions", bool(rows) and not off and distinct > 1,
       f"{len(rows)} CSV positions ({distinct} distinct), {len(off)} not a count some TPDO1 "
       f"carried "
       f"(first {counts[:1]}, last {counts[-1:]}, TPDO counts {min(sent, default=None)}.."
       f"{max(sent, default=None)})")


def check_disable(ok, d):
    """Left operation enabled by disable operation (0x07, by SDO) after a zero command, and
    never faulted after. adaptune's backend then quick-stops every drive as it shuts down
    (Worker::make_safe), which takes a switched-on drive to switch on disabled: allowed."""
    leaving = [(t, cw, via, new) for t, cw, via, old, new in d.controlwords
               if old == OE and new != OE]
    t, cw, via, new = leaving[-1] if leaving else (None, None, None, None)
    zeroed = [v for t_, i, _, v in d.sdo_writes if i == d.command_index and t is not None
              and t_ < t]
    after = [s for t_, s in d.states if t is not None and t_ >= t]
    later = [f"0x{c:02X} by {v}" for t_, c, v, _, _ in d.controlwords if t is not None and t_ > t]
    ok("cia402.clean_disable",
       (cw, via, new) == (0x07, "sdo", SO) and zeroed[-1:] == [0] and "FAULT" not in after
       and after[-1] in (SO, SOD) and d.command == 0 and d.effort() == 0,
       f"left operation enabled by controlword {cw if cw is None else hex(cw)} by {via} to "
       f"{new} (0x7 by sdo to SWITCHED ON), command before it {zeroed[-1:]} (0); then "
       f"controlwords {later}, states {after}; command {d.command}, effort {d.effort()}")
