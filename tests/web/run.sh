#!/usr/bin/env bash
# Runs one compass-web test script after installing what it needs into WEB_TEST_DEPS (outside the
# source tree): playwright-core from the committed lock file (npm ci; no browser download, the
# tests drive the system's Chromium) and promtool taken out of Debian's prometheus package
# (installing the package would start a Prometheus server from its postinst).
#   run.sh SCRIPT.mjs     with COMPASS_BIN_DIR and WEB_TEST_DEPS set (ctest sets both)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
deps=${WEB_TEST_DEPS:?WEB_TEST_DEPS: where the test dependencies go}
mkdir -p "$deps"

command -v node >/dev/null || { echo "web tests: node is missing (bash tools/deps.sh installs it)" >&2; exit 1; }

# Two tests may set up at once (ctest -j2): one at a time.
exec 9>"$deps/.lock"
flock 9
if ! cmp -s "$here/package-lock.json" "$deps/package-lock.json" || [ ! -d "$deps/node_modules/playwright-core" ]; then
  cp "$here/package.json" "$here/package-lock.json" "$deps/"
  (cd "$deps" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --ignore-scripts --no-audit --no-fund --loglevel=error)
fi
if [ ! -x "$deps/promtool" ]; then
  work=$(mktemp -d)
  (cd "$work" && apt-get download -qq prometheus >/dev/null && dpkg-deb -x prometheus_*.deb root)
  cp "$work/root/usr/bin/promtool" "$deps/promtool"
  rm -rf "$work"
fi
flock -u 9

export CHROMIUM=${CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}
exec node "$here/$1"
