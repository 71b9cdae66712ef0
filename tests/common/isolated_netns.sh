#!/bin/sh
# Runs one test in a network namespace of its own with only loopback up, so its DDS participants
# (and compassd's, and the clients') meet nobody else's: not the other tests under ctest -j2, not
# another checkout's tests, not a program on this machine. Without the privilege to make one
# (no root, no user namespaces) the test runs as it is, and says so. COMPASS_TEST_NETNS tells the
# test which it got (own or shared).
export COMPASS_TEST_NETNS=own
if unshare -n true 2>/dev/null; then
  exec unshare -n sh -c 'ip link set lo up && exec "$@"' isolated_netns "$@"
fi
if unshare -rn true 2>/dev/null; then
  exec unshare -rn sh -c 'ip link set lo up && exec "$@"' isolated_netns "$@"
fi
echo "isolated_netns: cannot create a network namespace here; running without isolation" >&2
COMPASS_TEST_NETNS=shared exec "$@"
