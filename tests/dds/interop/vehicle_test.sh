#!/bin/sh
# vehicle_test.sh CONFIG_XML ECHO NETPEN MAP: `netpen vehicle --ros2` flying `netpen sim-vehicle` over
# MAVLink/TCP and the camera over RTP on loopback, inside tests/dds/in_netns.sh, with ECHO (an
# independent subscriber) on the DDS side: Odometry map/base_link, tf map -> odom -> base_link,
# tf_static of the installation and a 640x480 mono8 camera image must arrive. Bounded: vehicle 15 s
# (timeout 60), sim-vehicle 40 s then SIGTERM, the echo 60 s.
set -u
config=$1 echo_bin=$2 netpen=$3 map=$4
tmp=$(mktemp -d)
pids=""
trap 'for p in $pids; do kill "$p" 2>/dev/null; done; rm -rf "$tmp"' EXIT
out=$tmp/echo.txt
CYCLONEDDS_URI="file://$config" "$echo_bin" 0 60 odometry tf tf_static image >"$out" 2>&1 &
echo_pid=$!
pids="$pids $echo_pid"
"$netpen" sim-vehicle --scenario tank-line --seed 1 --duration 40 --out "$tmp/sim" >"$tmp/sim.log" 2>&1 &
sim=$!
pids="$pids $sim"
sleep 1
timeout 60 "$netpen" vehicle --scenario tank-line --map "$map" --mavlink tcp:127.0.0.1:5760 --camera udp:5600 --arm \
  --duration 15 --ros2 --dds-config "$config" --out "$tmp/veh" >"$tmp/veh.log" 2>&1
veh_rc=$?
kill -TERM "$sim" 2>/dev/null; wait "$sim" 2>/dev/null
wait "$echo_pid"
echo_rc=$?
grep -v WARN "$tmp/veh.log" | tail -3
cat "$out"
[ "$veh_rc" -eq 0 ] || { echo "FAIL: netpen vehicle --ros2 exited $veh_rc"; exit 1; }
[ "$echo_rc" -eq 0 ] || { echo "FAIL: $(basename "$echo_bin") exited $echo_rc"; exit 1; }
fail=0
has() {
  if grep -qE "$1" "$out"; then echo "ok: /$1/"; else echo "FAIL: no line matches /$1/"; fail=1; fi
}
has '^odometry frame=map child=base_link stamp=[0-9]+\.[0-9]{9} '
has '^tf n=2 map>odom:[^ ]+ odom>base_link:[^ ]+$'
has '^tf_static n=4 base_link>camera0:[^ ]+ base_link>depth:[^ ]+ base_link>dvl:[^ ]+ base_link>imu:[^ ]+$'
has '^image frame=camera0 640x480 encoding=mono8 step=640 bytes=307200 fnv1a=[0-9a-f]{8}$'
exit $fail
