#!/usr/bin/env bash
# The main job in one command: installs what is missing (tools/deps.sh), builds every program, and
# runs compassd with simulated compasses (compassd --simulate N starts compass-sim on ptys) with DDS
# bound to loopback and commands on, compass-web on http://127.0.0.1:8080/, and compass-top in the
# terminal (without a terminal, e.g. in CI, a compass-top snapshot every 2 s). Ctrl-C (or q) stops all.
#   DEVICES=N        simulated compasses (default 2)
#   VIEW="ARGS"      show compass-echo with these arguments instead of compass-top
#                    (e.g. "--topic attitude --device sim0")
#   WEB_PORT=P       compass-web's port on 127.0.0.1 (default 8080)
#   CONFIG=FILE      compassd configuration (default deploy/demo.toml: true heading at the sim's place)
#   DURATION=S       stop by itself after S seconds (default: run until Ctrl-C)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

# Every program the next steps in the README use; a new client is one more word here.
programs=(compassd compass-sim compass-top compass-web compass-echo compass-ctl compass-calibrate compass-eval
          compass-decode compass-replay)

bash tools/deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"${JOBS:-2}" --target "${programs[@]}" man-pages  # man pages: help2man from tools/deps.sh
# The network rule: DDS stays on loopback.
export CYCLONEDDS_URI="file://$root/deploy/cyclonedds/loopback.xml"

cat <<BANNER

compassd is starting with ${DEVICES:-2} simulated compasses (sim0, sim1, ...), commands on, DDS on loopback.
Browser: http://127.0.0.1:${WEB_PORT:-8080}/  (compass-web; its log: build/compass-web.log)
In a second terminal, paste this first, then try the README's next steps:

  export CYCLONEDDS_URI=$CYCLONEDDS_URI
  cd $root

BANNER
build/bin/compassd --simulate "${DEVICES:-2}" --commands --config "${CONFIG:-deploy/demo.toml}" &
daemon=$!
build/bin/compass-web --listen "127.0.0.1:${WEB_PORT:-8080}" --commands 2>build/compass-web.log &
web=$!
stop() {
  kill -TERM "$web" "$daemon" 2>/dev/null || true
  wait "$web" 2>/dev/null || true
  wait "$daemon" 2>/dev/null || true
}
trap stop EXIT INT TERM
if [ -n "${VIEW:-}" ]; then
  # shellcheck disable=SC2086
  view=(build/bin/compass-echo $VIEW)
elif [ -t 1 ]; then
  view=(build/bin/compass-top)
else
  view=(build/bin/compass-top --refresh 2)  # no terminal: a plain snapshot every 2 s
fi
if [ -n "${DURATION:-}" ]; then
  timeout --foreground "$DURATION" "${view[@]}" || true
else
  "${view[@]}" || true
fi
