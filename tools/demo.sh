#!/usr/bin/env bash
# The main job in one command: installs what is missing (tools/deps.sh), builds every program, and
# runs compassd with simulated compasses (compassd --simulate N starts compass-sim on ptys) with DDS
# bound to loopback and commands on, plus a live view (compass-echo). Ctrl-C stops both.
#   DEVICES=N        simulated compasses (default 2)
#   VIEW="ARGS"      compass-echo arguments (default: --topic device_status; e.g. "--topic attitude --device sim0")
#   CONFIG=FILE      compassd configuration (default deploy/demo.toml: true heading at the sim's place)
#   DURATION=S       stop by itself after S seconds (default: run until Ctrl-C)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

# Every program the next steps in the README use; a new client is one more word here.
programs=(compassd compass-sim compass-echo compass-ctl compass-calibrate compass-eval compass-decode compass-replay)

bash tools/deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"${JOBS:-2}" --target "${programs[@]}" man-pages  # man pages: help2man from tools/deps.sh
# The network rule: DDS stays on loopback.
export CYCLONEDDS_URI="file://$root/deploy/cyclonedds/loopback.xml"

cat <<BANNER

compassd is starting with ${DEVICES:-2} simulated compasses (sim0, sim1, ...), commands on, DDS on loopback.
In a second terminal, paste this first, then try the README's next steps:

  export CYCLONEDDS_URI=$CYCLONEDDS_URI
  cd $root

BANNER
build/bin/compassd --simulate "${DEVICES:-2}" --commands --config "${CONFIG:-deploy/demo.toml}" &
daemon=$!
stop() { kill -TERM "$daemon" 2>/dev/null || true; wait "$daemon" 2>/dev/null || true; }
trap stop EXIT INT TERM
# shellcheck disable=SC2086
if [ -n "${DURATION:-}" ]; then
  timeout --foreground "$DURATION" build/bin/compass-echo ${VIEW:---topic device_status} || true
else
  build/bin/compass-echo ${VIEW:---topic device_status} || true
fi
