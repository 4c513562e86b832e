#!/usr/bin/env bash
# The E-STOP key and the typed gain fields in the real window (issue 19 §1), driven with
# xdotool under Xvfb as a user would, because egui_kittest's key events need not match a
# window's:
#   1. Running, click the ω2 field, select all, type 12, press Escape (no Enter): the
#      window is faulted by the E-STOP and nothing typed was sent; Clear fault, then Start,
#      still sends nothing.
#   2. Type 12 into ω2 and click elsewhere: nothing is sent (the field shows it amber).
#   3. Click back into ω2 and press Enter: now, and only now, ω2 1 → 12 is applied.
# What was sent is read from the window's own event log (`adaptune --log-events`, on
# stderr). Screenshots of each step go to target/tmp/typed-fields-*.png.
# Needs xvfb, xdotool and imagemagick (`apt-get install -y xvfb xdotool imagemagick`).
# Usage: tests/gui/typed-fields-xdotool.sh   (after `cargo build --release`)
set -euo pipefail
WINDOW_SIZE=1600x1000
WINDOW_DISPLAY=":${ADAPTUNE_XVFB_DISPLAY:-95}"
# shellcheck source=tests/gui/window-lib.sh
. "$(dirname "$0")/window-lib.sh"
shot() { import -window root "$out/typed-fields-$1.png"; }
# Where the ω2 field, a neutral spot and the toolbar's buttons are at 1600x1000.
OMEGA2=(${ADAPTUNE_OMEGA2_XY:-245 427})
ELSEWHERE=(800 990)
CLEAR=(${ADAPTUNE_CLEAR_XY:-673 20})
START=(${ADAPTUNE_START_XY:-138 13})
type_omega2() {
  xdotool mousemove "${OMEGA2[@]}" click 1; sleep 0.5
  xdotool key ctrl+a; sleep 0.2
  xdotool type --delay 80 12; sleep 0.5
}

wait_title Running 60
sleep 2
xdotool search --pid "$app_pid" --name . windowfocus || true

echo "1. type 12 into ω2, then Escape"
type_omega2
shot 1-typed
xdotool key Escape; sleep 1.5
shot 1-escaped
wait_title "FAULT: e-stop" 5
grep -q "e-stop" "$log" || fail "no e-stop in the event log"
grep -q "ω2" "$log" && fail "Escape sent ω2"
xdotool mousemove "${CLEAR[@]}" click 1; sleep 1
xdotool mousemove "${START[@]}" click 1; sleep 1
wait_title Running 10
sleep 1
grep -q "ω2" "$log" && fail "Clear fault and Start sent ω2"
echo "   faulted by the E-STOP, and nothing typed was sent"

echo "2. type 12 into ω2, then click elsewhere"
type_omega2
xdotool mousemove "${ELSEWHERE[@]}" click 1; sleep 1.5
shot 2-left
grep -q "ω2" "$log" && fail "a click elsewhere sent ω2"
echo "   nothing was sent"

echo "3. back into ω2, then Enter"
xdotool mousemove "${OMEGA2[@]}" click 1; sleep 0.5
xdotool key Return; sleep 1.5
shot 3-entered
grep -q "ω2 1 → 12" "$log" || fail "Enter did not send ω2 1 → 12"
echo "   Enter sent ω2 1 → 12"
echo "typed fields in the real window: all three cases passed"
