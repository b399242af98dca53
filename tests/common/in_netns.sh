#!/bin/sh
# in_netns.sh PROGRAM [ARGS...]: runs PROGRAM inside a new network namespace whose only interface is
# loopback (brought up here), so a test's sockets can reach nothing but 127.0.0.1 / ::1 of its own.
# Needs root (CI runs as root); exits 77, which ctest reports as skipped, where unshare is refused.
if ! unshare -n true 2>/dev/null; then
  echo "SKIP: 'unshare -n' is not permitted here (needs root): the loopback tests need a network namespace of their own"
  exit 77
fi
if ! command -v ip >/dev/null 2>&1; then
  echo "SKIP: 'ip' (iproute2) is missing: cannot bring loopback up in the test's network namespace"
  exit 77
fi
exec unshare -n sh -c 'ip link set lo up && exec "$@"' in_netns "$@"
