#!/usr/bin/env bash
# The .debs on a fresh Debian 12: a minbase chroot made with debootstrap from this machine's
# configured Debian mirror, the three packages installed with apt (no recommends: no systemd, so
# the maintainer scripts take the useradd path), then inside it, DDS in a network namespace of its
# own: compassd --check-config on the conffile, compassd --simulate 1 seen by compass-echo,
# systemd-analyze verify on the installed unit, the downstream examples built against /usr.
#   tools/package-test.sh [BUILD_DIR]   (root; the .debs from `cmake --build BUILD_DIR --target package`)
# The bootstrapped root and apt's downloads are cached in $COMPASS_PACKAGE_TEST_CACHE
# (default /var/cache/compassd-package-test), outside the clone; delete it to start cold.
# lintian first (no errors allowed). Exit 77 (CTest: skipped) when it cannot run here: not root,
# or no debootstrap/unshare.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
cache=${COMPASS_PACKAGE_TEST_CACHE:-/var/cache/compassd-package-test}
suite=bookworm
# In the root before any package of ours: the build tools the downstream examples need.
base_packages=cmake,make,gcc,g++,pkg-config
start=$(date +%s)
step() { echo "== [$(($(date +%s) - start)) s] $*"; }

if [ "$(id -u)" -ne 0 ]; then echo "package-test: needs root (debootstrap, chroot, mounts)"; exit 77; fi
for tool in debootstrap unshare chroot; do
  command -v "$tool" >/dev/null || { echo "package-test: $tool not installed (tools/deps.sh)"; exit 77; }
done
debs=()
for name in compassd compass-tools libcompass-dev; do
  deb=$(ls -t "$build"/${name}_*.deb 2>/dev/null | head -n 1 || true)
  [ -n "$deb" ] || { echo "package-test: no $build/${name}_*.deb: cmake --build $build --target package" >&2; exit 1; }
  debs+=("$deb")
done

if command -v lintian >/dev/null; then
  step "lintian ${debs[*]##*/}"
  lintian --fail-on error --suppress-tags no-manual-page,initial-upload-closes-no-bugs "${debs[@]}" 2>&1 |
    grep -v "^running with root privileges" | sed 's/^/   /' || true
  lintian --fail-on error "${debs[@]}" >/dev/null 2>&1 || { echo "package-test: lintian reports errors" >&2; exit 1; }
fi

# The Debian mirror this machine's apt uses for $suite (one-line or deb822 sources).
mirror() {
  local f
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    awk -v s="$suite" '$1 == "deb" { u = ""; for (i = 2; i <= NF; i++) { if ($i ~ /^\[/) { while ($i !~ /\]$/) i++; continue }
      if (u == "") { u = $i; continue } if ($i == s) { print u; exit } break } }' "$f"
  done
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk -v s="$suite" 'BEGIN { RS = ""; FS = "\n" } { u = ""; ok = 0
      for (i = 1; i <= NF; i++) { if ($i ~ /^URIs:/) { split($i, a, /[ \t]+/); u = a[2] }
        if ($i ~ /^Suites:/) { n = split($i, b, /[ \t]+/); for (j = 2; j <= n; j++) if (b[j] == s) ok = 1 } }
      if (ok && u != "") { print u; exit } }' "$f"
  done
}
mirror_url=$(mirror | head -n 1)
[ -n "$mirror_url" ] || { echo "package-test: no Debian mirror for $suite in /etc/apt/sources.list*" >&2; exit 1; }

root=$(mktemp -d /var/tmp/compassd-package-test-XXXXXX)
cleanup() { rm -rf --one-file-system "$root"; }
trap cleanup EXIT
mkdir -p "$cache/archives/partial"
base_tar=$cache/$suite-minbase-$(echo "$base_packages" | md5sum | cut -c1-8).tar
if [ ! -f "$base_tar" ]; then
  step "debootstrap $suite (minbase + $base_packages) from $mirror_url into the cache"
  debootstrap --variant=minbase --include="$base_packages" --cache-dir="$cache/archives" "$suite" "$root" \
    "$mirror_url" >"$cache/debootstrap.log" 2>&1 || { tail -n 30 "$cache/debootstrap.log" >&2; exit 1; }
  chroot "$root" apt-get -o APT::Sandbox::User=root update -qq
  tar -C "$root" --one-file-system -cf "$base_tar.tmp" . && mv "$base_tar.tmp" "$base_tar"
else
  step "unpacking the cached root $base_tar"
  tar -C "$root" -xf "$base_tar"
fi

# Everything below in a mount namespace of its own: the mounts vanish with it.
in_root() {  # [--no-network] COMMAND...: run in the chroot with /proc, /dev/pts and apt's cache mounted
  local net=() lo=no
  if [ "$1" = --no-network ]; then net=(--net); lo=yes; shift; fi
  unshare --mount --propagation private "${net[@]}" /bin/sh -c '
    root=$1; cache=$2; lo=$3; shift 3
    [ "$lo" = no ] || ip link set lo up
    mount -t proc proc "$root/proc"
    mount -t devpts -o newinstance,ptmxmode=0666,mode=0620 devpts "$root/dev/pts"
    mount --bind "$root/dev/pts/ptmx" "$root/dev/ptmx"
    mount --bind "$cache/archives" "$root/var/cache/apt/archives"
    exec chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 \
      DEBIAN_FRONTEND=noninteractive "$@"' sh "$root" "$cache" "$lo" "$@"
}
[ -e "$root/dev/ptmx" ] || touch "$root/dev/ptmx"
# apt's download cache is a bind mount owned by root: no _apt sandbox user for it.
echo 'APT::Sandbox::User "root";' >"$root/etc/apt/apt.conf.d/99compassd-package-test"
for n in null zero random urandom tty; do [ -e "$root/dev/$n" ] || { echo "package-test: the root has no /dev/$n" >&2; exit 1; }; done

step "apt-get install ${debs[*]##*/}"
mkdir -p "$root/tmp/debs"
cp "${debs[@]}" "$root/tmp/debs/"
in_root_debs=()
for deb in "${debs[@]}"; do in_root_debs+=("/tmp/debs/${deb##*/}"); done
install_debs() { in_root apt-get install -y -q --no-install-recommends "${in_root_debs[@]}"; }
if ! install_debs >"$root/tmp/apt.log" 2>&1; then
  in_root apt-get update -qq && install_debs >"$root/tmp/apt.log" 2>&1 || { cat "$root/tmp/apt.log" >&2; exit 1; }
fi
grep -E "^(Setting up|Unpacking) (compassd|compass-tools|libcompass-dev)" "$root/tmp/apt.log" | sed 's/^/   /'

step "the maintainer scripts' work"
fail=0
check() {  # WHAT COMMAND...
  local what=$1; shift
  if "$@" >/dev/null 2>&1; then echo "   ok: $what"; else echo "   FAILED: $what" >&2; fail=1; fi
}
check "system user compassd, shell nologin" in_root sh -c 'getent passwd compassd | grep -q ":/usr/sbin/nologin$"'
check "compassd in dialout" in_root sh -c 'id -nG compassd | tr " " "\n" | grep -qx dialout'
check "no systemd in the root (useradd path)" test ! -e "$root/usr/bin/systemd-sysusers"
check "unit enabled (multi-user.target.wants)" test -L "$root/etc/systemd/system/multi-user.target.wants/compassd.service"
check "/etc/compassd/compassd.toml a conffile" \
  in_root sh -c 'dpkg-query -W -f="\${Conffiles}" compassd | grep -q " /etc/compassd/compassd.toml "'

step "compassd --check-config /etc/compassd/compassd.toml"
in_root compassd --check-config /etc/compassd/compassd.toml || fail=1

step "compassd --simulate 1 and compass-echo, DDS in a network namespace"
out=$(in_root --no-network /bin/sh -c '
  export CYCLONEDDS_URI=file:///usr/share/compassd/cyclonedds/loopback.xml
  compassd --simulate 1 --hostname pkgtest --log-level warn >/tmp/compassd.log 2>&1 &
  pid=$!
  compass-echo --topic attitude --device pkgtest/sim0 --count 5 --timeout 30; rc=$?
  kill $pid; wait $pid
  [ $rc -eq 0 ] || cat /tmp/compassd.log >&2
  exit $rc') || fail=1
printf '%s\n' "$out" | head -n 5 | sed 's/^/   /'
[ "$(printf '%s\n' "$out" | grep -c pkgtest/sim0)" -ge 5 ] || { echo "   FAILED: fewer than 5 samples" >&2; fail=1; }

step "systemd-analyze verify /lib/systemd/system/compassd.service"
in_root apt-get install -y -q --no-install-recommends systemd >"$root/tmp/apt-systemd.log" 2>&1 ||
  { cat "$root/tmp/apt-systemd.log" >&2; exit 1; }
verify=$(in_root systemd-analyze verify /lib/systemd/system/compassd.service 2>&1) || fail=1
printf '%s\n' "$verify" | sed 's/^/   /'
if printf '%s\n' "$verify" | grep -q "compassd.service:"; then echo "   FAILED: systemd-analyze warns about the unit" >&2; fail=1; fi

step "downstream examples against the installed libcompass-dev"
mkdir -p "$root/tmp/downstream"
cp -r "$here/tests/downstream/." "$root/tmp/downstream/"
in_root --no-network bash /tmp/downstream/build_and_run.sh /tmp /usr || fail=1

step "done: $([ $fail -eq 0 ] && echo ok || echo FAILED)"
exit $fail
