#!/usr/bin/env bash
# Builds the downstream examples against a staged install of libcompass-dev only (no path into
# this tree: the C one with pkg-config, the C++ one with find_package), then runs both against
# `compassd --simulate 1` on the loopback profile and checks they print the simulated device's
# attitude.
#   build_and_run.sh BUILD_DIR [INSTALLED_PREFIX]
# With INSTALLED_PREFIX (e.g. /usr, where the .debs put it) nothing is staged and compassd is the
# installed one.
set -euo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(cd "$here/../.." && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/compass-downstream-XXXXXX")
daemon_pid=""
cleanup() {
  if [ -n "$daemon_pid" ]; then kill "$daemon_pid" 2>/dev/null || true; wait "$daemon_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

if [ $# -ge 2 ]; then
  prefix=$2
  compassd=$prefix/sbin/compassd
  profile=file://$prefix/share/compassd/cyclonedds/loopback.xml
else
  prefix=$work/stage
  cmake --install "$build" --prefix "$prefix" --component dev >"$work/install.log"
  compassd=$build/bin/compassd
  profile=file://$source_dir/deploy/cyclonedds/loopback.xml
fi
pc=$(find "$prefix/lib" -name compass-idl.pc -path '*/pkgconfig/*' | head -n 1)
[ -n "$pc" ] || { echo "no compass-idl.pc under $prefix/lib" >&2; exit 1; }

echo "== C example, pkg-config $(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --modversion compass-idl)"
cp "$here/c/attitude_echo.c" "$here/c/Makefile" "$work/"
PKG_CONFIG_PATH="$(dirname "$pc")" make -s -C "$work" attitude_echo
echo "== C++ example, find_package(compass)"
cmake -S "$here/cpp" -B "$work/cpp" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >"$work/cpp.log" 2>&1 ||
  { cat "$work/cpp.log" >&2; exit 1; }
cmake --build "$work/cpp" >>"$work/cpp.log" 2>&1 || { cat "$work/cpp.log" >&2; exit 1; }

# The device id carries this process's pid so concurrent runs on the loopback domain stay apart.
host=downstream$$
export CYCLONEDDS_URI=$profile
"$compassd" --simulate 1 --hostname "$host" --log-level warn >"$work/compassd.log" 2>&1 &
daemon_pid=$!

check() {  # NAME PROGRAM: 5 samples of this run's device within 30 s
  local name=$1 program=$2 out
  out=$("$program" 0 30 | grep -m 5 "^$host/sim0 " || true)
  if [ "$(printf '%s\n' "$out" | grep -c "heading_magnetic_deg=")" -ne 5 ]; then
    echo "$name: fewer than 5 attitude samples of $host/sim0" >&2
    cat "$work/compassd.log" >&2
    exit 1
  fi
  echo "$name: $(printf '%s\n' "$out" | head -n 1)"
}
check C "$work/attitude_echo"
check C++ "$work/cpp/attitude_echo"
echo "downstream: ok"
