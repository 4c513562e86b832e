#!/usr/bin/env bash
# Starts the real adaptune window under Xvfb, lets it run, and writes assets/screenshot.png.
# Needs xvfb and imagemagick (`apt-get install -y xvfb imagemagick`); with xdotool it also
# types two gain changes into the window (Kr2 at 3 s, λ1 at 5 s), as a user would, so the
# shot shows the change markers and the gain history.
# Usage: tests/gui/screenshot.sh [seconds=8] [output=assets/screenshot.png]
set -euo pipefail
cd "$(dirname "$0")/../.."
secs="${1:-8}"
out="${2:-assets/screenshot.png}"
cargo build --release --bin adaptune
display=":${ADAPTUNE_XVFB_DISPLAY:-97}"
Xvfb "$display" -screen 0 1600x1000x24 -nolisten tcp &
xvfb_pid=$!
trap 'kill "$app_pid" 2>/dev/null || true; kill "$xvfb_pid" 2>/dev/null || true' EXIT
sleep 1
DISPLAY="$display" ./target/release/adaptune > /tmp/adaptune-screenshot.log 2>&1 &
app_pid=$!
if command -v xdotool > /dev/null; then
  # Coordinates of the Kr2 and λ1 typed fields in the 1600x1000 layout.
  type_gain() {
    export DISPLAY="$display"
    xdotool windowfocus "$(xdotool search --name adaptune | head -1)" || true
    xdotool mousemove "$1" "$2"; sleep 0.3
    xdotool click 1; sleep 0.3
    xdotool key ctrl+a; sleep 0.2
    xdotool type --delay 50 "$3"; sleep 0.3
    xdotool key Return; sleep 0.2
    xdotool mousemove 800 995
  }
  sleep 3; type_gain 185 483 12
  sleep 2; type_gain 185 533 0.8
  sleep $(( secs > 7 ? secs - 7 : 1 ))
else
  sleep "$secs"
fi
if ! kill -0 "$app_pid" 2>/dev/null; then
  echo "the window exited early:" >&2
  cat /tmp/adaptune-screenshot.log >&2
  exit 1
fi
DISPLAY="$display" import -window root "$out"
echo "wrote $out"
