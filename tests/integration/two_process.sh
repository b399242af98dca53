#!/bin/sh
# two_process.sh NETPEN MAP OUT: the onboard stack and the simulated vehicle as two processes on
# loopback, over the vehicle's real protocols: MAVLink over TCP (sim-vehicle listens on 5760 as ArduSub
# SITL does), the camera as RTP H.264 over UDP 5600 (through GStreamer), the DVL endpoint on TCP 16171.
# Run by in_netns.sh inside a network namespace with only loopback. Two flights, in real time:
#  1. tank-line to Done; scored by `netpen score-flight` against the simulated truth, and held to the
#     paper's real-tank NFC result (x 8.1 mm, z 15.7 mm, yaw 0.120 rad);
#  2. injected faults: the camera stream off for 6 s, then the MAVLink link silent both ways for 15 s.
#     netpen must log the camera loss, go Hold -> Surface -> Stopped on the heartbeat loss at the link
#     file's times, and the vehicle's own failsafe must disarm it.
# Every wait is bounded (netpen vehicle by timeout, sim-vehicle by its --duration, then SIGTERM, which
# it answers by writing its outputs and exiting); the processes are killed on exit.
set -u
NETPEN=$1 MAP=$2 OUT=$3
rm -rf "$OUT" && mkdir -p "$OUT"
pids=""
cleanup() { for p in $pids; do kill "$p" 2>/dev/null; done; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$OUT"/*/events.csv; do echo "== $f"; cat "$f"; done; exit 1; }
json() { node -e "const j=require(process.argv[1]); const v=process.argv[2].split('.').reduce((o,k)=>o==null?o:o[k],j); console.log(v)" "$1" "$2"; }

# ---- 1. the flight -------------------------------------------------------------------------------
"$NETPEN" sim-vehicle --scenario tank-line --seed 1 --duration 110 --out "$OUT/sim" > "$OUT/sim.log" 2>&1 &
pids="$pids $!"; sim=$!
sleep 1
timeout 140 "$NETPEN" vehicle --scenario tank-line --map "$MAP" --mavlink tcp:127.0.0.1:5760 --camera udp:5600 \
  --dvl tcp:127.0.0.1:16171 --arm --duration 100 --out "$OUT/veh" > "$OUT/veh.log" 2>&1
rc=$?
kill -TERM "$sim" 2>/dev/null; wait "$sim" 2>/dev/null
cat "$OUT/veh.log" | grep -v "WARN" | tail -3
[ $rc -eq 0 ] || fail "netpen vehicle exited $rc"
[ "$(json "$OUT/veh/summary.json" fsm_final_state)" = "Done" ] || fail "the mission did not reach Done"
"$NETPEN" score-flight --truth "$OUT/sim" --onboard "$OUT/veh" --out "$OUT/score.json" || fail "score-flight failed"
node -e "
const s=require('$OUT/score.json'), v=require('$OUT/veh/summary.json');
const ok = s.mae_x_m < 0.0081 && s.mae_z_m < 0.0157 && s.mae_yaw_rad < 0.120 && s.localization_rmse_m < 0.02;
console.log('two-process tank-line: MAE x %s mm, z %s mm, yaw %s rad, localization RMSE %s mm, %d scored; clock offset: estimated %s ms +- %s ms, true %s ms',
  (s.mae_x_m*1e3).toFixed(2), (s.mae_z_m*1e3).toFixed(2), s.mae_yaw_rad.toFixed(4), (s.localization_rmse_m*1e3).toFixed(2),
  s.errors.samples, (-v.clock.offset_ns*1e-6).toFixed(3), (v.clock.uncertainty_ns*1e-6).toFixed(3), (s.offset_ns*1e-6).toFixed(3));
process.exit(ok ? 0 : 1);" || fail "the two-process flight is worse than the paper's real tank"

# ---- 2. faults: camera off, then the link silent -------------------------------------------------
# A link file with short failsafe times, so the whole timeline fits in the test.
sed -e 's/^\(    hold_s:\) [0-9.]*/\1 3.0/' -e 's/^\(    surface_s:\) [0-9.]*/\1 4.0/' \
  "$(dirname "$0")/../../config/vehicle_links/ardusub-bluerov2.yaml" > "$OUT/link-fast.yaml"
"$NETPEN" sim-vehicle --scenario tank-line --seed 2 --duration 60 --out "$OUT/sim-faults" \
  --fault-camera-off 14 6 --fault-mavlink-silent 26 15 > "$OUT/sim-faults.log" 2>&1 &
pids="$pids $!"; sim=$!
sleep 1
timeout 80 "$NETPEN" vehicle --scenario tank-line --map "$MAP" --link "$OUT/link-fast.yaml" --mavlink tcp:127.0.0.1:5760 \
  --camera udp:5600 --arm --duration 50 --out "$OUT/veh-faults" > "$OUT/veh-faults.log" 2>&1
rc=$?
kill -TERM "$sim" 2>/dev/null; wait "$sim" 2>/dev/null
[ $rc -eq 0 ] || fail "netpen vehicle (faults) exited $rc"
E="$OUT/veh-faults/events.csv"
echo "== netpen vehicle's timeline (faults)"; grep -E "camera|failsafe|heartbeat|mission,|disarm|armed" "$E" | head -30
echo "== sim-vehicle's timeline (faults)"; grep -E "fault|failsafe|disarm|armed" "$OUT/sim-faults/events.csv" | head -20
grep -q "camera_lost" "$E" || fail "no camera loss logged"
grep -q "failsafe_hold" "$E" || fail "no Hold on the heartbeat loss"
grep -q "failsafe_surface" "$E" || fail "no Surface after Hold"
grep -q "failsafe_stopped" "$E" || fail "netpen did not stop commanding"
grep -qi "disarm" "$OUT/sim-faults/events.csv" || fail "the vehicle's own failsafe did not disarm it"
echo "two-process checks passed"
