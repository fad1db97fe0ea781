#!/bin/sh
# Runs a DDS test inside its own network namespace with only `lo` up (../shared/DESIGN.md
# section 3): nothing it sends can leave the machine, and tests running in parallel cannot see
# each other over UDP. Shared memory still crosses namespaces, so each test uses its own domain
# id; stale Fast DDS shared-memory files are removed before and after: `fastdds shm clean` for the
# transport segments (it deletes only those no live process holds), and data-sharing segments
# that no process has mapped (safe next to other DDS users on the machine).
# Usage: dds_netns.sh <program> [args...]
set -e
clean() {
  fastdds shm clean >/dev/null 2>&1 || true
  mapped=$(cat /proc/[0-9]*/maps 2>/dev/null | grep -o '/dev/shm/[^ ]*' | sort -u)
  for f in /dev/shm/fast_datasharing_*; do
    [ -e "$f" ] || continue
    printf '%s\n' "$mapped" | grep -qxF "$f" || rm -f "$f"
  done
}
clean
# Multicast on lo, inside the namespace only, so that profiles with multicast discovery (the
# network profile) can be tested without anything leaving it.
inner='ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo && exec "$0" "$@"'
if [ "$(id -u)" -eq 0 ]; then
  set -- unshare -n sh -c "$inner" "$@"
else
  set -- unshare -rn sh -c "$inner" "$@"
fi
rc=0
"$@" || rc=$?
clean
exit $rc
