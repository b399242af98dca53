#!/bin/sh
# The fault table of docs/faults.md: one tank-line run (seed 1, 60 s) per fault, then a Markdown
# table from the runs' summary.json files.
#   scripts/fault-table.sh NETPEN MAP OUT_DIR [JOBS]
# NETPEN: the netpen binary; MAP: the tank-line tag map (e.g. the ctest fixture's
# build/release/tests/integration/tank-line-survey-map.yaml); JOBS: runs at once (default 2).
set -eu
NETPEN=$1
MAP=$2
OUT=$3
JOBS=${4:-2}
HERE=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$OUT"
cat > "$OUT/faults.txt" <<'LIST'
none
no_tags@20+10
camera_freeze@20+5
camera_loss@20+8
imu_dropout@20+2
depth_stuck@20+15
dvl_loss@20+10
thruster_dead@20,thruster=2
thruster_weak@20,thruster=2,scale=0.5
tag_moved@0,tag=4,offset_m=0.15
tag_spoof@20+10,tag=4,offset_m=0.15
camera_latency@20+10,extra_s=0.15
current_step@20,speed_m_s=0.3,direction_deg=90
brownout@20,scale=0.7
LIST
run_one() {
  spec=$1
  dir="$OUT/$(echo "$spec" | tr '@+,=' '____')"
  if [ "$spec" = none ]; then set -- ; else set -- --fault "$spec"; fi
  "$NETPEN" run --scenario "$HERE/config/scenarios/tank-line.yaml" --map "$MAP" --seed 1 --duration 60 \
    --no-plots --no-mcap --out "$dir" "$@" > "$dir.log" 2>&1 || echo "$spec: exit $?" >&2
}
# JOBS at a time.
n=0
while read -r spec; do
  run_one "$spec" &
  n=$((n + 1))
  if [ "$n" -ge "$JOBS" ]; then wait; n=0; fi
done < "$OUT/faults.txt"
wait
python3 - "$OUT" <<'PY'
import json, os, sys
out = sys.argv[1]
def fmt(v, unit=""):
    return "—" if v is None else f"{v:.3f}{unit}"
print("| fault | survived | outcome | peak position error | peak net-distance error | recovered after | MAE x / z (FollowNet) | min net distance | FSM reaction | onboard findings |")
print("|---|---|---|---|---|---|---|---|---|---|")
for spec in open(os.path.join(out, "faults.txt")).read().split():
    d = os.path.join(out, spec.translate(str.maketrans("@+,=", "____")))
    try:
        s = json.load(open(os.path.join(d, "summary.json")))
    except OSError:
        print(f"| `{spec}` | no summary (see {d}.log) | | | | | | |")
        continue
    if spec == "none":
        print(f"| (none) | — | {s['outcome']} | — | — | — | {s['mae_x_m']*1e3:.1f} / {s['mae_z_m']*1e3:.1f} mm | {s['min_net_distance_m']:.3f} m | — | — |")
        continue
    f = s["faults"][0]
    react = "; ".join(f"{t['t_s']:.2f} s {t['from']}→{t['to']}" for t in f["fsm_reaction"]) or "none"
    onboard = [e["what"][len("onboard: "):] for e in s["events"] if e["what"].startswith("onboard: ")]
    h = s["health"]
    extra = []
    if h["frames_frozen"]: extra.append(f"{h['frames_frozen']} frozen frames")
    if h["depth_rejected_stuck"]: extra.append(f"{h['depth_rejected_stuck']} stuck depth samples")
    if h["thrusters_failed"]: extra.append("failed: " + ", ".join(f"M{i}" for i in h["thrusters_failed"]))
    if s["ekf"]["pose_resets"]: extra.append(f"{s['ekf']['pose_resets']} EKF pose resets")
    if s["localizer"]["tags_rejected"] > 5: extra.append(f"{s['localizer']['tags_rejected']} tags rejected")
    first = onboard[0] if onboard else ""
    note = "; ".join(extra + ([first] if first and not extra else []))
    print(f"| `{spec}` | {'yes' if f['survived'] else 'NO'} | {s['outcome']} | {fmt(f['peak_position_error_m'], ' m')} | "
          f"{fmt(f['peak_net_distance_error_m'], ' m')} | {fmt(f['recovered_s'], ' s')} | "
          f"{s['mae_x_m']*1e3:.1f} / {s['mae_z_m']*1e3:.1f} mm | {s['min_net_distance_m']:.3f} m | {react} | {note or '—'} |")
PY
