#!/bin/sh
# malformed_test.sh CONFIG_XML PEER: inside tests/dds/in_netns.sh. A raw DDS peer in another process
# (dds_peer garbage) sends truncated, oversized-string and non-CDR payloads interleaved with good
# Odometry on /netpen/estimate; netpen's Subscriber (dds_peer listen) must count the bad ones as
# malformed, deliver the good ones and exit normally. Bounded: the listener gives up after 30 s.
set -u
config=$1 peer=$2
export CYCLONEDDS_URI="file://$config"
"$peer" garbage 0 40 &
garbage_pid=$!
"$peer" listen 0 30 20
rc=$?
kill "$garbage_pid" 2>/dev/null
wait "$garbage_pid" 2>/dev/null
[ "$rc" -eq 0 ] && echo "ok: malformed samples counted, good ones delivered" || echo "FAIL: listener exited $rc"
exit $rc
