#!/usr/bin/env bash
# Runs the SocketCAN tests (tests/can_vcan.rs) for real, on vcan0, inside a small QEMU
# VM: this host's kernel has no AF_CAN. Follows docs in /work/shared/notes/vcan-vm.md:
# QEMU TCG, Debian's 6.1 kernel with its CAN modules (apt-get download, not installed),
# a busybox initramfs, and isa-debug-exit for the result.
#
# Inside the VM, /init loads can-dev, vcan, can, can-raw and can-bcm (python-can's periodic
# sends), creates vcan0 and runs the test binary's ignored tests (they are #[ignore]d
# because they need vcan) three times:
# the two with healthy drives, with the virtual drives on a thread in the test (over their
# own socket) and then against `adaptune virtual-drive --iface vcan0` running as a
# separate process; and the EMCY one against a drive process started with
# `--fault-node 2 --emcy-at-s 0.5`. Each run must report exactly the tests it was given as
# passed (a filter that matched nothing would pass with 0 tests). Then `adaptune run
# --plant can` against a virtual-drive process, and the interop with an independent stack,
# python-canopen 2.4.1 on python-can 4.6.1 (tests/vcan/canopen/, put in the initramfs by
# tests/vcan/canopen-root.sh): python-canopen as the master against `adaptune virtual-drive`,
# and EPOS-like drives on python-canopen's LocalNode under `adaptune run --plant can` at a
# 100 Hz SYNC. Each Python script declares its checks and fails if one failed or did not
# run. Exit status: 0 when all passed, non-zero otherwise.
#
# Downloads, the extracted kernel and the Python venv are cached under target/vcan-cache.
# Usage: tests/vcan/run-vm.sh            (from the repository root or anywhere)
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
CACHE="$ROOT/target/vcan-cache"
WORK="$CACHE/work"
mkdir -p "$CACHE"
log() { printf 'run-vm: %s\n' "$*" >&2; }

# --- 1. Host packages -------------------------------------------------------------
need=()
for pkg in qemu-system-x86 busybox-static cpio xz-utils; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
if ((${#need[@]})); then
  log "installing ${need[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi

# --- 2. Kernel and CAN modules (what linux-image-amd64 points to) --------------------
KPKG=$(apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
[[ -n "$KPKG" ]] || { log "cannot resolve linux-image-amd64"; exit 2; }
KDIR="$CACHE/$KPKG"
MODULES="drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko net/can/can.ko net/can/can-raw.ko net/can/can-bcm.ko"
missing=0
for m in $MODULES; do [[ -f "$KDIR/modules/$(basename "$m")" ]] || missing=1; done
if [[ ! -f "$KDIR/ready" || $missing == 1 ]]; then
  log "downloading $KPKG"
  rm -rf "$KDIR" && mkdir -p "$KDIR"
  (cd "$KDIR" && apt-get download -qq -o APT::Sandbox::User=root "$KPKG")
  dpkg-deb -x "$KDIR"/*.deb "$KDIR/root"
  cp "$KDIR"/root/boot/vmlinuz-* "$KDIR/vmlinuz"
  mkdir -p "$KDIR/modules"
  for m in $MODULES; do
    found=$(find "$KDIR"/root/lib/modules/*/kernel -path "*/$m" | head -n1)
    [[ -n "$found" ]] || { log "module $m not in $KPKG"; exit 2; }
    cp "$found" "$KDIR/modules/"
  done
  # The kernel has CONFIG_PVH=y: QEMU boots the uncompressed vmlinux directly, which
  # saves ~4 s of decompression under TCG. Find the compressed payload in vmlinuz.
  python3 - "$KDIR/vmlinuz" "$KDIR/vmlinux" <<'PY' || log "no vmlinux extracted; booting vmlinuz"
import lzma, sys, zlib
data = open(sys.argv[1], "rb").read()
for magic, make in ((b"\xfd7zXZ\x00", lambda: lzma.LZMADecompressor()),
                    (b"\x1f\x8b\x08", lambda: zlib.decompressobj(16 + zlib.MAX_WBITS))):
    start = 0
    while (i := data.find(magic, start)) >= 0:
        start = i + 1
        try:
            out = make().decompress(data[i:])
        except Exception:
            continue
        if out[:4] == b"\x7fELF":
            open(sys.argv[2], "wb").write(out)
            sys.exit(0)
sys.exit(1)
PY
  rm -rf "$KDIR/root" "$KDIR"/*.deb
  touch "$KDIR/ready"
fi
KERNEL="$KDIR/vmlinuz"
[[ -f "$KDIR/vmlinux" ]] && KERNEL="$KDIR/vmlinux"

# --- 3. The test binary and the adaptune binary ------------------------------------
log "building the can_vcan test binary and adaptune"
TEST_BIN=$(cd "$ROOT" && cargo test --release --no-run --message-format=json --test can_vcan 2>/dev/null |
  grep -o '"executable":"[^"]*can_vcan-[^"]*"' | tail -n1 | sed 's/^"executable":"//; s/"$//')
[[ -x "$TEST_BIN" ]] || { log "no can_vcan executable"; exit 2; }
(cd "$ROOT" && cargo build --release --bin adaptune -q)
ADAPTUNE_BIN="$ROOT/target/release/adaptune"

# --- 4. The initramfs --------------------------------------------------------------
rm -rf "$WORK" && mkdir -p "$WORK/root"/{bin,sbin,proc,sys,dev,tmp,lib/can,etc}
R="$WORK/root"
cp /bin/busybox "$R/bin/busybox"
for applet in $("$R/bin/busybox" --list); do
  [[ "$applet" == busybox ]] && continue
  ln -sf busybox "$R/bin/$applet"
done
cp "$KDIR"/modules/*.ko "$R/lib/can/"
strip --strip-debug -o "$R/bin/can_vcan" "$TEST_BIN"
strip --strip-debug -o "$R/bin/adaptune" "$ADAPTUNE_BIN"
# The shipped vcan preset, with the lenient timing the emulated VM needs (see the tests).
sed -e 's/^watchdog_cycles = .*/watchdog_cycles = 100/' \
    -e 's/^heartbeat_timeout_ms = .*/heartbeat_timeout_ms = 2000/' \
    "$ROOT/assets/can/bert2-vcan.toml" >"$R/bert2-vcan.toml"
# The same arm at a 100 Hz SYNC for the Python drives, which Python under TCG keeps up with
# (the velocity filter's cut-off below the 50 Hz Nyquist rate, SDO answers within 1 s).
sed -e 's/^rate_hz = .*/rate_hz = 100.0/' -e 's/^sync_period_ms = .*/sync_period_ms = 10.0/' \
    -e 's/^tpdo_deadline_ms = .*/tpdo_deadline_ms = 8.0/' \
    -e 's/^\[can.bus\]$/&\nsdo_timeout_ms = 1000\nvelocity_cutoff_hz = 20.0/' \
    "$R/bert2-vcan.toml" >"$R/canopen-vcan.toml"
# The Python drives have no arm: they stand at this pose, which the run holds.
printf '\n[demand]\ntype = "hold"\nq_deg = [1.0, -4.0]\n' >>"$R/canopen-vcan.toml"
"$ROOT/tests/vcan/canopen-root.sh" "$CACHE" "$R"
for bin in "$TEST_BIN" "$ADAPTUNE_BIN"; do
  for lib in $(ldd "$bin" | grep -o '/[^ ]*'); do
    cp --parents -L "$lib" "$R/"
  done
done
cat >"$R/init" <<'INIT'
#!/bin/sh
export PATH=/bin HOME=/ TMPDIR=/tmp RUST_BACKTRACE=1
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
report() {
  # isa-debug-exit on port 0xf4: QEMU exits with (value << 1) | 1.
  printf "\\$(printf '%03o' "$1")" | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
  poweroff -f
}
for m in can-dev vcan can can-raw can-bcm; do
  insmod /lib/can/$m.ko || { echo "VM: insmod $m failed"; report 1; }
done
ip link add dev vcan0 type vcan && ip link set up vcan0 || { echo "VM: no vcan0"; report 1; }
HEALTHY="can_plant_runs_the_closed_loop_over_socketcan bring_up_fails_clearly_when_a_node_is_missing_on_socketcan"
EMCY="an_emcy_from_the_virtual_drive_process_quick_stops_the_plant"
# run_tests N TESTS...: the named ignored tests, exactly; passes only if all N passed.
run_tests() {
  want=$1; shift
  /bin/can_vcan --ignored --exact --test-threads=1 --nocapture "$@" 2>&1 | tee /tmp/tests.log
  grep -q "^test result: ok. $want passed; 0 failed" /tmp/tests.log || {
    echo "VM: expected $want passed tests"; return 1; }
}
export ADAPTUNE_CAN_IFACE=vcan0
echo "VM: vcan0 up; running the SocketCAN tests with in-process drives"
run_tests 2 $HEALTHY
r1=$?
echo "VM: running them against adaptune virtual-drive as a separate process"
/bin/adaptune virtual-drive --iface vcan0 &
drive_pid=$!
sleep 1
export ADAPTUNE_CAN_DRIVES=external
run_tests 2 $HEALTHY
r2=$?
kill $drive_pid 2>/dev/null
wait $drive_pid 2>/dev/null
echo "VM: and against a virtual-drive process told to send an EMCY from node 2 at 0.5 s"
/bin/adaptune virtual-drive --iface vcan0 --fault-node 2 --emcy-at-s 0.5 &
drive_pid=$!
sleep 1
export ADAPTUNE_CAN_DRIVES=external-emcy
run_tests 1 $EMCY
r3=$?
unset ADAPTUNE_CAN_DRIVES
kill $drive_pid 2>/dev/null
wait $drive_pid 2>/dev/null
echo "VM: adaptune run --plant can against a virtual-drive process (the CLI path, backend in real time)"
/bin/adaptune virtual-drive --iface vcan0 &
drive_pid=$!
sleep 1
/bin/adaptune run --plant can --iface vcan0 --preset /bert2-vcan.toml --algo novel --duration 2 \
  --overrun-storm-per-s 0 --csv /tmp/can.csv
r4=$?
rows=$(($(wc -l </tmp/can.csv) - 1))
echo "VM: adaptune run --plant can: exit $r4, $rows CSV rows (expected 2000)"
[ "$rows" = 2000 ] || r4=1
kill $drive_pid 2>/dev/null
wait $drive_pid 2>/dev/null
export PYTHONPATH=/canopen:/opt/canopen PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1
echo "VM: python-canopen as the master against adaptune virtual-drive (node 1 EPOS2, node 2 EPOS4)"
/bin/adaptune virtual-drive --iface vcan0 --preset /bert2-vcan.toml &
drive_pid=$!
sleep 1
/usr/bin/python3 /canopen/master_checks.py vcan0 /bert2-vcan.toml
r5=$?
kill $drive_pid 2>/dev/null
wait $drive_pid 2>/dev/null
echo "VM: EPOS-like drives on python-canopen's LocalNode under adaptune run --plant can (SYNC 100 Hz)"
/usr/bin/python3 /canopen/epos_drives.py vcan0 /canopen-vcan.toml /tmp/py.csv /tmp/drives.ready &
py_pid=$!
n=0
while [ ! -e /tmp/drives.ready ] && [ $n -lt 300 ]; do sleep 0.1; n=$((n + 1)); done
/bin/adaptune run --plant can --iface vcan0 --preset /canopen-vcan.toml --algo novel --duration 2 \
  --overrun-storm-per-s 0 --csv /tmp/py.csv
r6=$?
kill -TERM $py_pid 2>/dev/null
wait $py_pid
r7=$?
echo "VM: in-process drives: exit $r1; external virtual-drive: exit $r2; external with EMCY: exit $r3; CLI run: exit $r4"
echo "VM: python-canopen master: exit $r5; adaptune run on python-canopen drives: exit $r6; their checks: exit $r7"
if [ "$r1" = 0 ] && [ "$r2" = 0 ] && [ "$r3" = 0 ] && [ "$r4" = 0 ] && [ "$r5" = 0 ] && [ "$r6" = 0 ] \
  && [ "$r7" = 0 ]; then report 0; else report 1; fi
INIT
chmod +x "$R/init"
(cd "$R" && find . | cpio -o -H newc --quiet | gzip -1 >"$WORK/initramfs.cpio.gz")

# --- 5. Boot ----------------------------------------------------------------------
log "booting $(basename "$KERNEL") under TCG"
set +e
timeout 300 qemu-system-x86_64 -accel tcg -M q35 -m 768 -smp 1 -nodefaults -display none -monitor none \
  -serial stdio -no-reboot -device isa-debug-exit,iobase=0xf4,iosize=0x04 \
  -kernel "$KERNEL" -initrd "$WORK/initramfs.cpio.gz" -append 'console=ttyS0 quiet panic=-1'
status=$?
set -e
# Only the agreed pass code counts: 0 written → exit 1. A panic or timeout is a failure.
if [[ $status -eq 1 ]]; then
  log "PASS: SocketCAN tests and the python-canopen interop passed on vcan0"
  exit 0
fi
log "FAIL: QEMU exit status $status (1 = pass, 3 = tests failed, 0 = kernel panic, 124 = timeout)"
exit 1
