#!/bin/bash
# DDS Security on a LAN of two hosts: network namespaces this test makes (the daemon's host and a
# client host) joined by a veth pair, removed with the namespaces at the end. compassd runs with a
# compass-pki daemon identity; from the other host:
#   a viewer reads attitude but cannot command (its writer is refused locally, compass-ctl says why);
#   an operator's command is ACKed and compassd logs the operator's identity;
#   an unauthenticated participant (plain LAN profile) receives nothing and its command reaches no one;
#   an identity from another CA and an expired one receive nothing;
#   no line of Cyclone's reaches stderr around compassd's logging;
#   a capture of the secured traffic (tshark) holds no device_id in clear and no DATA of a user
#   writer, where the same checks on an unsecured daemon's traffic find both.
# Usage: test_secure_lan.sh BIN_DIR SOURCE_DIR. Exit 77 (skipped) when namespaces cannot be made.
set -uo pipefail
BIN=$1
SRC=$2
if [[ ${COMPASS_IN_NS:-} != 1 ]]; then
  command -v ip >/dev/null && command -v nsenter >/dev/null && unshare -n true 2>/dev/null || { echo "no namespaces"; exit 77; }
  COMPASS_IN_NS=1 exec unshare -n "$0" "$@"
fi

WORK=$(mktemp -d /tmp/secure-lan-XXXXXX)
fail=0
check() {  # description, then a command that must succeed
  local what=$1
  shift
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fail=1; fi
}
cleanup() {
  [[ -n ${DAEMON:-} ]] && kill "$DAEMON" 2>/dev/null && wait "$DAEMON" 2>/dev/null
  [[ -n ${CAPTURE:-} ]] && kill "$CAPTURE" 2>/dev/null
  [[ -n ${CLIENT_NS:-} ]] && kill "$CLIENT_NS" 2>/dev/null
  ip link del va 2>/dev/null
  [[ -n ${KEEP_WORK:-} ]] || rm -rf "$WORK"
}
trap cleanup EXIT

# Host A is this namespace; host B a namespace held by a sleeping process.
ip link set lo up
unshare -n sleep 600 &
CLIENT_NS=$!
sleep 0.2
ip link add va type veth peer name vb || { echo "no veth"; exit 77; }
ip link set vb netns "$CLIENT_NS"
ip addr add 10.78.0.1/24 dev va && ip link set va up && ip route add 239.0.0.0/8 dev va
on_b() { nsenter -t "$CLIENT_NS" -n "$@"; }
on_b ip link set lo up
on_b ip addr add 10.78.0.2/24 dev vb && on_b ip link set vb up && on_b ip route add 239.0.0.0/8 dev vb
for _ in $(seq 100); do
  ip link show va | grep -q "state UP" && on_b ip link show vb | grep -q "state UP" && break
  sleep 0.05
done

PKI="$BIN/compass-pki"
K=$WORK/keys
"$PKI" init "$K" >/dev/null
"$PKI" issue "$K" bow --role daemon --lan >/dev/null
"$PKI" issue "$K" alice --role operator --lan >/dev/null
"$PKI" issue "$K" watcher --role viewer --lan >/dev/null
"$PKI" issue "$K" lapsed --role viewer --lan --not-after 2021-01-01 >/dev/null
"$PKI" init "$WORK/other" >/dev/null
"$PKI" issue "$WORK/other" mallory --role operator --lan >/dev/null
check "compass-pki check finds the expired identity, and only it" \
  bash -c "out=\$('$PKI' check '$K'); [[ \$out == *'lapsed: certificate expired'* && \$(wc -l <<<\"\$out\") == 1 ]]"
check "compass-pki check says a foreign CA signed mallory" \
  bash -c "cp -r '$WORK/other/mallory' '$K/mallory' && '$PKI' check '$K' mallory | grep -q 'signed by another CA'; rc=\$?; rm -rf '$K/mallory'; exit \$rc"

cat >"$WORK/compassd.toml" <<CFG
[dds]
security = "$K/bow"
[commands]
enabled = true
CFG
# Everything on the wire from here to the operator's reboot is captured (tshark, when installed).
if command -v tshark >/dev/null; then
  tshark -i va -w "$WORK/secured.pcap" -q >/dev/null 2>&1 &
  CAPTURE=$!
  for _ in $(seq 100); do [[ -s $WORK/secured.pcap ]] && break; sleep 0.05; done
fi
"$BIN/compassd" --simulate 1 --hostname shipa --config "$WORK/compassd.toml" >"$WORK/compassd.log" 2>&1 &
DAEMON=$!
uri() { echo "file://$1/cyclonedds.xml"; }

echo_attitude() {  # profile uri, timeout: prints what compass-echo got
  on_b env CYCLONEDDS_URI="$1" "$BIN/compass-echo" --topic attitude --json --count 3 --timeout "$2" 2>&1
}
check "a viewer on the other host reads attitude" \
  bash -c "$(declare -f on_b echo_attitude); CLIENT_NS=$CLIENT_NS BIN=$BIN; echo_attitude '$(uri "$K/watcher")' 20 | grep -q '\"device_id\":\"shipa/sim0\"'"

out=$(on_b env CYCLONEDDS_URI="$(uri "$K/watcher")" "$BIN/compass-ctl" -d shipa/sim0 --timeout 5 reboot 2>&1)
check "a viewer cannot command, and compass-ctl says why" bash -c "grep -q 'may not send commands' <<<'$out'"
out=$(on_b env CYCLONEDDS_URI="$(uri "$K/alice")" "$BIN/compass-ctl" -d shipa/sim0 --timeout 15 reboot 2>&1)
check "an operator's reboot is ACKed ($out)" bash -c "grep -q 'ACK' <<<'$out'"
# The capture holds the secured participants' traffic only (a stranger's own packets are in clear).
if [[ -n ${CAPTURE:-} ]]; then kill "$CAPTURE"; wait "$CAPTURE" 2>/dev/null; fi

plain="file://$SRC/deploy/cyclonedds/lan.xml"
out=$(echo_attitude "$plain" 8)
check "an unauthenticated participant receives no sample" bash -c "! grep -q shipa <<<'$out'"
out=$(on_b env CYCLONEDDS_URI="$plain" "$BIN/compass-ctl" -d shipa/sim0 --timeout 4 reboot 2>&1)
check "an unauthenticated command reaches no compassd" bash -c "grep -q 'no compassd found\|no reply' <<<'$out'"
out=$(echo_attitude "$(uri "$WORK/other/mallory")" 8)
check "an identity of another CA receives no sample" bash -c "! grep -q shipa <<<'$out'"
out=$(echo_attitude "$(uri "$K/lapsed")" 8)
check "an expired identity receives no sample" bash -c "! grep -q shipa <<<'$out'"

sleep 0.5
log=$(cat "$WORK/compassd.log")
check "compassd logs the operator's identity with the command and its result" \
  bash -c "grep -q 'command REBOOT .* from identity alice .*: ACK' <<<\"\$1\"" _ "$log"
check "compassd executed no command but alice's" bash -c "[[ \$(grep -c 'from identity\|from client_id' <<<\"\$1\") == 2 ]]" _ "$log"
check "no line of Cyclone's went around compassd's log (each carries compassd's prefix)" \
  bash -c "! grep -qE '^[0-9]+\.[0-9]+ \[[0-9]*\] ' <<<\"\$1\"" _ "$log"
check "compassd still running" kill -0 "$DAEMON"

# DATA submessages written by user (not builtin) writers, as tshark decodes them: entity ids whose
# kind byte lacks the builtin bits 0xc0.
user_data() {
  local n=0 id
  for id in $(tshark -r "$1" -Y 'rtps.sm.id == 0x15' -T fields -e rtps.sm.wrEntityId 2>/dev/null | tr ',' ' '); do
    (( (id & 0xc0) != 0xc0 )) && n=$((n + 1))
  done
  echo $n
}
if [[ -n ${CAPTURE:-} ]]; then
  kill "$DAEMON"; wait "$DAEMON" 2>/dev/null; DAEMON=
  check "the secured capture holds traffic" bash -c "(( \$(tshark -r '$WORK/secured.pcap' 2>/dev/null | wc -l) > 100 ))"
  # (Topic names do appear: the handshake carries each side's permissions document in clear.)
  check "the secured capture holds no device_id in clear" bash -c "! grep -aq 'shipa/sim0' '$WORK/secured.pcap'"
  check "the secured capture holds no DATA of a user writer (only builtin discovery)" \
    bash -c "[[ \$1 == 0 ]]" _ "$(user_data "$WORK/secured.pcap")"
  # The control: the same checks on an unsecured daemon's traffic must fail.
  tshark -i va -w "$WORK/plain.pcap" -q >/dev/null 2>&1 &
  CAPTURE=$!
  for _ in $(seq 100); do [[ -s $WORK/plain.pcap ]] && break; sleep 0.05; done
  CYCLONEDDS_URI=$plain "$BIN/compassd" --simulate 1 --hostname plainb >"$WORK/plain.log" 2>&1 &
  DAEMON=$!
  on_b env CYCLONEDDS_URI="$plain" "$BIN/compass-echo" --topic attitude --count 20 --timeout 20 >"$WORK/plain.echo" 2>&1
  echo "control: compass-echo exit $?, $(grep -c plainb "$WORK/plain.echo") samples"
  sleep 1  # the capture writes what it has seen
  kill "$CAPTURE"; wait "$CAPTURE" 2>/dev/null
  check "control: an unsecured daemon's capture shows its device_id in clear" grep -aq 'plainb/sim0' "$WORK/plain.pcap"
  check "control: and DATA of user writers" bash -c "(( \$1 > 0 ))" _ "$(user_data "$WORK/plain.pcap")"
else
  echo "skipped: capture checks (no tshark)"
fi
if [[ $fail != 0 ]]; then
  echo "--- compassd log"
  grep -v '^{' "$WORK/compassd.log" | tail -40
fi
exit $fail
