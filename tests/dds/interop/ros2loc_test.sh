#!/bin/sh
# ros2loc_test.sh CONFIG_XML NETPEN FEED: `netpen ros2-localize` end to end, inside tests/dds/in_netns.sh.
# FEED (ros2loc_feed) writes the world's true tag map, then publishes 8 s of rendered camera images,
# CameraInfo, Imu and FluidPressure of a known trajectory and checks the node's /netpen/estimate against
# it; netpen ros2-localize runs in its own process between them and is stopped with SIGINT. Checks: the
# feed's verdict, the node's clean exit, and its exit summary: every image counted, the 3 16UC1 images
# counted as bad encoding, the 2 garbage samples as malformed, poses for nearly every frame.
# Bounded: the node stops by itself after 60 s (--duration), the feed waits at most 20 s for it.
set -u
config=$1 netpen=$2 feed=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export CYCLONEDDS_URI="file://$config"
"$feed" map "$tmp/map.yaml" || { echo "FAIL: ros2loc_feed map"; exit 1; }
"$netpen" ros2-localize --profile tank --map "$tmp/map.yaml" --pressure-topic /pressure --water-density 997 \
  --duration 60 --summary-json "$tmp/summary.json" >"$tmp/node.txt" 2>&1 &
node_pid=$!
"$feed" run 8 >"$tmp/feed.txt" 2>&1
feed_rc=$?
# The feed's last samples may still be in flight when it exits (on a loaded machine one IMU sample
# of 800 was counted missing once): let them land before the node is stopped.
sleep 1
kill -INT "$node_pid"
wait "$node_pid"
node_rc=$?
cat "$tmp/feed.txt" "$tmp/node.txt"
[ -f "$tmp/summary.json" ] && cat "$tmp/summary.json"
fail=0
[ "$feed_rc" -eq 0 ] || { echo "FAIL: ros2loc_feed exited $feed_rc"; fail=1; }
[ "$node_rc" -eq 0 ] || { echo "FAIL: netpen ros2-localize exited $node_rc"; fail=1; }
/usr/bin/python3 - "$tmp/summary.json" <<'PY' || fail=1
import json, sys
s = json.load(open(sys.argv[1]))
img = s["inputs"]["/camera/image_raw"]
checks = [
    ("end", s["end"] == "interrupted"),
    ("images = 80 + 3 bad", s["images"] == 83),
    ("bad_encoding = 3", s["bad_encoding"] == 3),
    ("malformed image samples = 2", img["malformed"] == 2 and img["received"] == 85),
    ("frames = 80", s["frames"] == 80),
    ("poses >= 72", s["poses"] >= 72),
    ("imu = 800", s["imu"] == 800),
    ("depth = 80", s["depth"] == 80),
    ("no late or wrong-size messages", s["late"] == 0 and s["wrong_size"] == 0),
]
bad = [n for n, ok in checks if not ok]
for n, ok in checks:
    print(("ok: " if ok else "FAIL: ") + n)
sys.exit(1 if bad else 0)
PY
exit $fail
