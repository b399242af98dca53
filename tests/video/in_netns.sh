#!/bin/sh
# in_netns.sh PROGRAM [ARGS...]: runs PROGRAM inside a new network namespace whose only interface is
# loopback (brought up here), so the RTP stream of the test reaches nothing but its own 127.0.0.1.
# The same as tests/mavlink/in_netns.sh. Needs root (CI runs as root); exits 77, which ctest reports
# as skipped, where unshare is refused.
if ! unshare -n true 2>/dev/null; then
  echo "SKIP: 'unshare -n' is not permitted here (needs root): the camera stream test needs a network namespace of its own"
  exit 77
fi
if ! command -v ip >/dev/null 2>&1; then
  echo "SKIP: 'ip' (iproute2) is missing: cannot bring loopback up in the test's network namespace"
  exit 77
fi
exec unshare -n sh -c 'ip link set lo up && exec "$@"' in_netns "$@"
