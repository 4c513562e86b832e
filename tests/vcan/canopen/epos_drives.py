"""EPOS-like drives on python-canopen 2.4.1's LocalNode, under adaptune's CANopen master.

One LocalNode per joint of the preset, with the object dictionary of epos_od. python-canopen
gives the SDO server, the heartbeat producer and the PDO encoding; this file adds what a
LocalNode leaves to the device: the answer to NMT reset (reset values, boot-up,
pre-operational), the CiA 402 state machine, TPDO1 at each SYNC and RPDO1's command. There
is no arm: each encoder stays within 5 counts of the preset's hold pose ([demand] q_deg),
so the loop stays near its demand, and every position adaptune records can be traced back to
a count a TPDO carried.

On SIGTERM (after `adaptune run` has returned) it checks what the master did: no SDO aborts,
the PDO maps, heartbeats both ways, SYNC, the enable sequence, every RPDO command against
the run's CSV torques, every CSV position against the TPDOs, and a clean disable.

Usage: epos_drives.py IFACE PRESET CSV READY_FILE
"""

import faulthandler
import logging
import signal
import sys
import threading

import canopen

import epos_od
from checks import Checks
from epos_drive import EposLikeDrive
from drive_checks import (
    DRIVE_CHECKS, GLOBAL_CHECKS, PER_PROFILE_CHECKS, check_drive, check_global, read_csv,
)


def main():
    logging.basicConfig(level=logging.ERROR, format="%(name)s: %(message)s")
    # A hang fails the run with every thread's stack instead of the VM's timeout.
    faulthandler.dump_traceback_later(120, exit=True)
    iface, preset, csv_path, ready_file = sys.argv[1:5]
    bus, joints = epos_od.load_preset(preset)
    names = list(GLOBAL_CHECKS)
    for j in joints:
        tag = f"[node {j['node_id']} {j['profile']}]"
        names += [f"{n} {tag}" for n in DRIVE_CHECKS + PER_PROFILE_CHECKS.get(j["profile"], [])]
    checks = Checks("python-canopen drives", names)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    net = canopen.Network()
    net.connect(interface="socketcan", channel=iface)
    hold_deg = epos_od.load_hold_deg(preset)
    drives = [EposLikeDrive(net, j, epos_od.counts_at(j, q)) for j, q in zip(joints, hold_deg)]
    for d in drives:
        d.power_on()
    with open(ready_file, "w") as f:
        f.write("ready\n")
    print(f"python-canopen drives: nodes {[j['node_id'] for j in joints]} on {iface}",
          flush=True)
    stop.wait()
    net.disconnect()

    def body(c):
        rows = read_csv(csv_path)
        check_global(c, bus, drives, rows)
        for i, d in enumerate(drives):
            check_drive(c, bus, d, i, rows)

    sys.exit(checks.run(body))


if __name__ == "__main__":
    main()
