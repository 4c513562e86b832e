#!/usr/bin/env bash
# Puts python-canopen 2.4.1 with python-can 4.6.1 (from PyPI) and Debian's python3 into
# the VM's initramfs root, for the interop checks in tests/vcan/canopen/ (run-vm.sh calls
# this). The venv is built once with the host's /usr/bin/python3 and cached under
# CACHE/canopen-venv; the initramfs gets that interpreter, its shared libraries, its
# standard library without the parts a CAN script never imports (tests, tkinter, idle,
# lib2to3, distutils, the build config), the venv's packages but pip/setuptools, and the
# scripts. Usage: tests/vcan/canopen-root.sh CACHE ROOT
set -euo pipefail
CACHE=$1
R=$2
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
log() { printf 'canopen-root: %s\n' "$*" >&2; }
PY=/usr/bin/python3
PIN="canopen==2.4.1 python-can==4.6.1"

if [[ ! -x $PY ]] || ! $PY -c 'import venv, ensurepip' 2>/dev/null; then
  log "installing python3 and python3-venv"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    python3 python3-venv >/dev/null
fi
VENV="$CACHE/canopen-venv"
if [[ "$(cat "$VENV/pinned" 2>/dev/null)" != "$PIN" ]]; then
  log "creating the venv with $PIN"
  rm -rf "$VENV"
  $PY -m venv "$VENV"
  # shellcheck disable=SC2086
  "$VENV/bin/pip" install --quiet --disable-pip-version-check $PIN
  echo "$PIN" >"$VENV/pinned"
fi
"$VENV/bin/python" -c 'import canopen, can; assert canopen.__version__ == "2.4.1", canopen.__version__; assert can.__version__ == "4.6.1", can.__version__'

# The interpreter (a real file, not the python3 symlink) and its libraries.
PYBIN=$(readlink -f $PY)
VER=$($PY -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
STDLIB=$($PY -c 'import sysconfig; print(sysconfig.get_path("stdlib"))')
mkdir -p "$R/usr/bin" "$R/opt/canopen"
cp "$PYBIN" "$R/usr/bin/python3"
mkdir -p "$R$STDLIB"
(cd "$STDLIB" && tar -c --exclude='./test' --exclude='./idlelib' --exclude='./tkinter' \
  --exclude='./turtledemo' --exclude='./ensurepip' --exclude='./lib2to3' --exclude='./pydoc_data' \
  --exclude='./distutils' --exclude='./config-*' --exclude='./site-packages' \
  --exclude='./dist-packages' --exclude='./venv' --exclude='*/tests' --exclude='*/test' \
  --exclude='./lib-dynload/_test*' --exclude='./lib-dynload/xx*' --exclude='./lib-dynload/_tkinter*' \
  --exclude='./lib-dynload/_curses*' --exclude='./lib-dynload/_ssl*' \
  --exclude='./lib-dynload/_hashlib*' --exclude='./lib-dynload/readline*' --exclude='./lib-dynload/_dbm*' \
  --exclude='./lib-dynload/_gdbm*' --exclude='./lib-dynload/nis*' --exclude='./lib-dynload/ossaudiodev*' \
  . ) | tar -x -C "$R$STDLIB"
SITE=$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_path("purelib"))')
(cd "$SITE" && tar -c --exclude='./pip*' --exclude='./setuptools*' --exclude='./pkg_resources' \
  --exclude='./_distutils_hack' --exclude='./distutils-precedence.pth' .) |
  tar -x -C "$R/opt/canopen"
for f in "$PYBIN" "$R$STDLIB"/lib-dynload/*.so $(find "$R/opt/canopen" -name '*.so'); do
  for lib in $(ldd "$f" 2>/dev/null | grep -o '/[^ ]*'); do
    [[ -e "$R$lib" ]] || cp --parents -L "$lib" "$R/"
  done
done
# glibc loads libgcc_s when a thread exits (python-can's receive thread): ldd misses it.
GCC_S=$(ldconfig -p | awk '/libgcc_s.so.1 .*x86-64/ {print $NF; exit}')
[[ -n "$GCC_S" ]] && cp --parents -L "$GCC_S" "$R/"
mkdir -p "$R/canopen"
cp "$HERE"/canopen/*.py "$R/canopen/"
log "python $VER with $(cd "$R/opt/canopen" && echo *.dist-info | tr ' ' '\n' | sed 's/\.dist-info//' | tr '\n' ' ')in the initramfs ($(du -sh "$R/usr/lib/python$VER" "$R/opt/canopen" | awk '{print $1}' | tr '\n' ' '))"
