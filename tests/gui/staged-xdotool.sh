#!/usr/bin/env bash
# "Apply together" in the real window at 1280x800 (issue 19 §5), driven with xdotool
# under Xvfb as a user would:
#   1. Running, switch "apply together" on; type 2 into ω2 (Enter), 12 into Kr1 (Enter)
#      and drag the Kr2 slider: nothing is applied (the window's event log says so), and
#      the staged gains show amber dots and an "Apply 3 changes" button (screenshot).
#   2. Click Apply: one "applied:" line names ω2, Kr1 and Kr2 together.
#   3. Stage ω2 again, press Escape (E-STOP): nothing staged is sent.
# What was sent is read from the window's own event log (`adaptune --log-events`, on
# stderr). Screenshots go to target/tmp/staged-*.png.
# Needs xvfb, xdotool and imagemagick (`apt-get install -y xvfb xdotool imagemagick`).
# Usage: tests/gui/staged-xdotool.sh   (after `cargo build --release`)
set -euo pipefail
WINDOW_SIZE=1280x800
WINDOW_DISPLAY=":${ADAPTUNE_XVFB_DISPLAY:-96}"
# shellcheck source=tests/gui/window-lib.sh
. "$(dirname "$0")/window-lib.sh"
shot() { import -window root "$out/staged-$1.png"; }
applied() { grep -c "applied: " "$log" || true; }
# Where things are at 1280x800 with "apply together" on (its bar is one line high).
SWITCH=(33 272)
OMEGA2=(105 640)
KR1=(105 713)
KR2_SLIDER_Y=736
APPLY=(88 302)
type_into() { # type_into X Y TEXT
  xdotool mousemove "$1" "$2" click 1; sleep 0.5
  xdotool key ctrl+a; sleep 0.2
  xdotool type --delay 80 "$3"; sleep 0.3
  xdotool key Return; sleep 0.8
}

wait_title Running 60
sleep 2
xdotool search --pid "$app_pid" --name . windowfocus || true

echo "1. apply together on; ω2, Kr1 typed and Kr2 dragged"
xdotool mousemove "${SWITCH[@]}" click 1; sleep 1
type_into "${OMEGA2[@]}" 2
type_into "${KR1[@]}" 12
# The Kr2 handle sits at Kr2 = 5 on its log rail; 40 px right is about Kr2 = 12.5.
xdotool mousemove 124 "$KR2_SLIDER_Y" mousedown 1; sleep 0.3
for dx in $(seq 4 4 40); do xdotool mousemove $(( 124 + dx )) "$KR2_SLIDER_Y"; sleep 0.05; done
xdotool mouseup 1; sleep 1.5
shot 1-staged
[ "$(applied)" = 0 ] || fail "a staged change was sent"
echo "   nothing was sent"

echo "2. Apply"
xdotool mousemove "${APPLY[@]}" click 1; sleep 1.5
shot 2-applied
[ "$(applied)" = 1 ] || fail "Apply did not send exactly one change ($(applied))"
line=$(grep "applied: " "$log")
for g in "ω2 1 → 2" "Kr1 10 → 12" "Kr2 5 → "; do
  echo "$line" | grep -q "$g" || fail "the applied change lacks '$g': $line"
done
echo "   one change: ${line#*applied: }"

echo "3. stage ω2 again, then Escape"
type_into "${OMEGA2[@]}" 3
xdotool key Escape; sleep 1.5
shot 3-escaped
wait_title "FAULT: e-stop" 5
[ "$(applied)" = 1 ] || fail "the E-STOP sent a staged change"
echo "   faulted by the E-STOP, and nothing staged was sent"
echo "apply together in the real window: all three cases passed"
