#!/usr/bin/env bash
# The module graph drawn from the code's own #include lines (not from CMake): an arrow A -> B for
# every module A under src/netpen that includes a "netpen/B/..." header.
#   scripts/include-graph.sh [SRC_DIR]            print the graph as Graphviz DOT (render with `dot -Tpng`)
#   scripts/include-graph.sh --check [SRC_DIR]    fail if an onboard module has an arrow to sim (world
#                                                 truth), mission (the SIL runner) or simvehicle (the ArduSub
#                                                 stand-in), printing the offending lines
set -euo pipefail
check=0
if [[ "${1:-}" == "--check" ]]; then check=1; shift; fi
if [[ "${1:-}" == "--help" || "${1:-}" == "-h" ]]; then sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
src="${1:-$(cd "$(dirname "$0")/.." && pwd)/src/netpen}"
[[ -d "$src" ]] || { echo "include-graph: $src: no such folder" >&2; exit 2; }
onboard="core io mcap ros2msg bag dds net mavlink video dvl model vision inspect findings mapping tagslam estimation planning control onboard rosbridge replay vehicle"
forbidden="sim mission simvehicle"

edges=$(cd "$src" && grep -rHoE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"netpen/[a-z_0-9]+/' --include='*.hpp' --include='*.cpp' . |
  sed -E 's#^\./([a-z_0-9]+)/[^:]*:.*"netpen/([a-z_0-9]+)/#\1 \2#' | awk '$1 != $2' | sort -u)

if (( check )); then
  bad=0
  for m in $onboard; do
    for f in $forbidden; do
      if grep -qx "$m $f" <<<"$edges"; then
        echo "include-graph: onboard module '$m' includes '$f':" >&2
        (cd "$src" && grep -rnE "#[[:space:]]*include[[:space:]]*\"netpen/$f/" "$m" >&2) || true
        bad=1
      fi
    done
  done
  n=$(grep -c . <<<"$edges" || true)
  if (( bad )); then exit 1; fi
  echo "include-graph: $n arrows between modules; none from an onboard module ($onboard) to $forbidden"
  exit 0
fi

echo "digraph netpen_modules {"
echo "  rankdir=BT; node [shape=box, fontname=Helvetica];"
for m in $onboard; do [[ -d "$src/$m" ]] && echo "  $m [style=filled, fillcolor=\"#d8ecff\"];"; done
while read -r a b; do [[ -n "$a" ]] && echo "  $a -> $b;"; done <<<"$edges"
echo "}"
