# Sourced by the xdotool scripts in tests/gui/: builds the window if needed, starts Xvfb at
# $WINDOW_SIZE on $WINDOW_DISPLAY and the window on it with its event log
# (`adaptune --log-events`, on stderr, in $log), in a configuration directory of its own
# (no saved window size: the bench default), and defines fail, title and wait_title.
# Screenshots go to $out (target/tmp). Everything is stopped and removed at exit.
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
bin=target/release/adaptune
[ -x "$bin" ] || cargo build --release --bin adaptune
out=target/tmp
mkdir -p "$out"
work=$(mktemp -d)
Xvfb "$WINDOW_DISPLAY" -screen 0 "${WINDOW_SIZE}x24" -nolisten tcp &
xvfb_pid=$!
app_pid=
cleanup() {
  [ -n "$app_pid" ] && kill "$app_pid" 2>/dev/null || true
  kill "$xvfb_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
export DISPLAY="$WINDOW_DISPLAY"
for _ in $(seq 1 50); do xdpyinfo >/dev/null 2>&1 && break; sleep 0.1; done
XDG_CONFIG_HOME="$work/config" "$bin" --log-events 2>"$work/events.log" &
app_pid=$!
log="$work/events.log"

fail() {
  echo "FAIL: $*" >&2
  echo "--- the window's event log:" >&2
  cat "$log" >&2
  exit 1
}
title() { xdotool search --pid "$app_pid" --name . getwindowname 2>/dev/null | head -1; }
wait_title() { # wait_title TEXT SECONDS
  for _ in $(seq 1 $(( $2 * 10 ))); do
    title | grep -q "$1" && return 0
    sleep 0.1
  done
  fail "the title never showed '$1' (it reads '$(title)')"
}
