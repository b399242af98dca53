#!/bin/sh
# in_netns.sh PROGRAM [ARGS...]: tests/common/in_netns.sh for the DDS tests. Runs PROGRAM inside a new
# network namespace whose only interface is loopback (brought up here, multicast routed to it for a
# peer that still tries multicast, e.g. Fast DDS's defaults), so DDS discovery and data can reach
# nothing but 127.0.0.1. Needs root (CI runs as root); exits 77, which ctest reports as skipped,
# where unshare is refused.
if ! unshare -n true 2>/dev/null; then
  echo "SKIP: 'unshare -n' is not permitted here (needs root): the DDS tests need a network namespace of their own"
  exit 77
fi
if ! command -v ip >/dev/null 2>&1; then
  echo "SKIP: 'ip' (iproute2) is missing: cannot bring loopback up in the test's network namespace"
  exit 77
fi
exec unshare -n sh -c 'ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo && exec "$@"' in_netns "$@"
