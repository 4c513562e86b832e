#!/usr/bin/env bash
# Starts the real adaptune window under Xvfb, lets it run, and writes assets/screenshot.png.
# Needs xvfb and imagemagick (`apt-get install -y xvfb imagemagick`).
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
sleep "$secs"
if ! kill -0 "$app_pid" 2>/dev/null; then
  echo "the window exited early:" >&2
  cat /tmp/adaptune-screenshot.log >&2
  exit 1
fi
DISPLAY="$display" import -window root "$out"
echo "wrote $out"
