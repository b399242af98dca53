#!/bin/sh
# run_test.sh CONFIG_XML ECHO NETPEN: `netpen run --ros2` end to end, inside tests/dds/in_netns.sh.
# ECHO (an independent subscriber: fastdds_echo or cyclone_echo) subscribes first; netpen flies 4 s of
# tank-line on the true tag map (no survey) and publishes. Checks: the frames of Odometry, tf and
# tf_static (REP-105: map -> odom -> base_link, base_link -> the installation's frames), the localizer
# pose in map, the camera image's size and encoding (the 640x480 mono8 calibration), and that the
# Odometry's pose is the one netpen wrote to estimate.tum at that stamp (ENU), to 1e-6 m.
# Bounded: the echo gives up after 60 s, the run is 4 simulated seconds.
set -u
config=$1 echo_bin=$2 netpen=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out=$tmp/echo.txt
# The echo reads its (Cyclone) configuration from CYCLONEDDS_URI; netpen gets it by --dds-config.
CYCLONEDDS_URI="file://$config" "$echo_bin" 0 60 odometry pose tf tf_static image >"$out" 2>&1 &
echo_pid=$!
"$netpen" run --scenario tank-line --true-map --duration 4 --ros2 --dds-config "$config" --ros2-image-hz 5 \
  --no-plots --no-mcap --out "$tmp/run" >"$tmp/run.txt" 2>&1
run_rc=$?
wait "$echo_pid"
echo_rc=$?
cat "$tmp/run.txt" "$out"
[ "$run_rc" -eq 0 ] || { echo "FAIL: netpen run --ros2 exited $run_rc"; exit 1; }
[ "$echo_rc" -eq 0 ] || { echo "FAIL: $(basename "$echo_bin") exited $echo_rc"; exit 1; }
fail=0
has() {
  if grep -qE "$1" "$out"; then echo "ok: /$1/"; else echo "FAIL: no line matches /$1/"; fail=1; fi
}
has '^odometry frame=map child=base_link stamp=[0-9]+\.[0-9]{9} p=[-0-9.e]+,[-0-9.e]+,[-0-9.e]+ q=.* cov0=[0-9.e-]+ '
has '^pose frame=map p='
has '^tf n=2 map>odom:[^ ]+ odom>base_link:[^ ]+$'
has '^tf_static n=4 base_link>camera0:[^ ]+ base_link>depth:[^ ]+ base_link>dvl:[^ ]+ base_link>imu:[^ ]+$'
has '^image frame=camera0 640x480 encoding=mono8 step=640 bytes=307200 fnv1a=[0-9a-f]{8}$'
# The Odometry's pose against estimate.tum's row at its stamp (both ENU map frame).
if awk -v tum="$tmp/run/estimate.tum" '
  /^odometry/ {
    for (i = 1; i <= NF; ++i) { split($i, kv, "="); v[kv[1]] = kv[2] }
    split(v["p"], p, ","); t = v["stamp"] + 0
    while ((getline line < tum) > 0) {
      if (line ~ /^#/) continue
      split(line, r, " ")
      if (r[1] + 0 > t - 1e-7 && r[1] + 0 < t + 1e-7) {
        d = 0; for (k = 1; k <= 3; ++k) { e = p[k] - r[k + 1]; if (e < 0) e = -e; if (e > d) d = e }
        printf "odometry at t=%.6f vs estimate.tum: max |dp| = %.3g m\n", t, d
        exit (d < 1e-6 ? 0 : 1)
      }
    }
    print "no estimate.tum row at t=" t; exit 1
  }' "$out"; then echo "ok: Odometry pose = estimate.tum"; else echo "FAIL: Odometry pose differs from estimate.tum"; fail=1; fi
exit $fail
