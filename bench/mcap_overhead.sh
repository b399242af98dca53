#!/bin/sh
# bench/mcap_overhead.sh [NETPEN] [-- EXTRA RUN OPTIONS]: what writing run.mcap costs a tank-line run
# (issue 18's acceptance: <= 5 % of the real-time factor, measured side by side).
# Runs `netpen run --scenario tank-line --seed 1 --duration $DURATION` with run.mcap (default options, or
# EXTRA, e.g. --mcap-compression lz4) and with --no-mcap, alternated, $REPS pairs, pinned to one core
# (taskset -c $CPU, when taskset exists) so that a pair sees the same machine. The map is the world's
# true one (--true-map): the log's cost does not depend on which map the localizer has.
# Prints each run's real-time factor (wall and CPU) and rest_cpu (the CPU ms per simulated second that
# no timed stage claims: the log is in it), the means, and the ratios with / without.
# Environment: REPS (3), DURATION (60), CPU (1), OUT (a temporary folder, removed).
set -eu
netpen=${1:-build/release/netpen}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
reps=${REPS:-3} duration=${DURATION:-60} cpu=${CPU:-1}
out=${OUT:-$(mktemp -d)}
mkdir -p "$out"
[ -z "${OUT:-}" ] && trap 'rm -rf "$out"' EXIT
pin=""
command -v taskset >/dev/null 2>&1 && pin="taskset -c $cpu"
results=$out/results.txt
: >"$results"
i=1
while [ "$i" -le "$reps" ]; do
  for mode in mcap none; do
    dir=$out/$mode-$i
    if [ "$mode" = mcap ]; then opts="$*"; else opts="--no-mcap"; fi
    # shellcheck disable=SC2086
    $pin "$netpen" run --scenario tank-line --seed 1 --duration "$duration" --true-map --no-plots --out "$dir" $opts \
      >"$dir.log" 2>&1 || { cat "$dir.log"; exit 1; }
    /usr/bin/python3 - "$mode" "$dir" >>"$results" <<'PY'
import json, os, sys
mode, d = sys.argv[1], sys.argv[2]
t = json.load(open(os.path.join(d, "summary.json")))["timing"]
size = os.path.getsize(os.path.join(d, "run.mcap")) if os.path.exists(os.path.join(d, "run.mcap")) else 0
print(mode, t["realtime_factor"], t["realtime_factor_cpu"], t["components"]["rest_cpu"]["cpu_ms_per_sim_s"], size)
PY
    tail -n 1 "$results"
  done
  i=$((i + 1))
done
/usr/bin/python3 - "$results" "$*" <<'PY'
import sys
rows = [l.split() for l in open(sys.argv[1])]
extra = sys.argv[2] or "(default options)"
def col(mode, k):
    return [float(r[k]) for r in rows if r[0] == mode]
def mean(v):
    return sum(v) / len(v)
print(f"\nrun.mcap {extra} vs --no-mcap, {len(col('mcap', 1))} pairs:")
print("| | realtime_factor (wall) | realtime_factor_cpu | rest_cpu (CPU ms per simulated s) | run.mcap MB |")
print("|---|---|---|---|---|")
for mode, name in (("mcap", "run.mcap"), ("none", "--no-mcap")):
    cells = []
    for k in (1, 2, 3):
        v = col(mode, k)
        cells.append(", ".join(f"{x:.2f}" if k < 3 else f"{x:.1f}" for x in v) + f" (mean {mean(v):.2f})")
    mb = mean(col(mode, 4)) / 1e6
    print(f"| {name} | " + " | ".join(cells) + f" | {mb:.1f} |")
w = mean(col("mcap", 1)) / mean(col("none", 1))
c = mean(col("mcap", 2)) / mean(col("none", 2))
print(f"\nratio with / without: wall real-time factor {w:.3f} ({100 * (w - 1):+.1f} %), CPU real-time factor {c:.3f} ({100 * (c - 1):+.1f} %)")
print(f"the log's own CPU: rest_cpu {mean(col('mcap', 3)) - mean(col('none', 3)):.1f} CPU ms per simulated second")
PY
