#!/bin/sh
# wire_test.sh CONFIG_XML ECHO PEER: one DDS interop check, run inside tests/dds/in_netns.sh (a network
# namespace with only loopback). ECHO (fastdds_echo or cyclone_echo, independent decoders generated
# from ros2_types.idl) subscribes; PEER (dds_peer publish: netpen's dds module and encoder) publishes
# known values over loopback; the echo's lines must be exactly the expected ones. Every wait is
# bounded: the echo gives up after 30 s, the peer after 40 s.
set -u
config=$1 echo_bin=$2 peer=$3
out=$(mktemp)
trap 'rm -f "$out"' EXIT
export CYCLONEDDS_URI="file://$config"
"$echo_bin" 0 30 odometry pose tf tf_static image >"$out" 2>&1 &
echo_pid=$!
"$peer" publish 0 40 &
peer_pid=$!
wait "$echo_pid"
echo_rc=$?
kill "$peer_pid" 2>/dev/null
wait "$peer_pid" 2>/dev/null
cat "$out"
[ "$echo_rc" -eq 0 ] || { echo "FAIL: $(basename "$echo_bin") exited $echo_rc"; exit 1; }
fail=0
expect() {
  if grep -qxF "$1" "$out"; then echo "ok: $1"; else echo "FAIL: expected the line: $1"; fail=1; fi
}
# The values dds_peer.cpp publishes; the image checksum is FNV-1a over pixel (7x + 13y) mod 256 of a
# 64x48 image, computed independently (Python) as 29025945.
expect "odometry frame=map child=base_link stamp=12.345678901 p=1.5,-2.25,-3 q=0,0,0.382683432,0.923879533 cov0=0 cov7=0.007 cov14=0.014 cov21=0.021 cov28=0.028 cov35=0.035 cov1=0.001"
expect "pose frame=map p=1.5,-2.25,-3 q=0,0,0.382683432,0.923879533 cov0=0.0004 cov7=0.007 cov14=0.014 cov21=0.021 cov28=0.028 cov35=0.035 cov1=0.001"
expect "tf n=2 map>odom:0.1,0.2,0.3/0,0,0,1 odom>base_link:1.4,-2.45,-3.3/0,0,0,1"
expect "tf_static n=2 base_link>camera0:0.05,0,0/0,0,0,1 base_link>imu:0,0,0/0,0,0,1"
expect "image frame=camera0 64x48 encoding=mono8 step=64 bytes=3072 fnv1a=29025945"
exit $fail
