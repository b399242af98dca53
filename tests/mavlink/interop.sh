#!/bin/sh
# interop.sh DIRECTION TOOL INTEROP_DIR WORK_DIR: one direction of the node-mavlink check.
#   netpen-to-node: netpen packs (TOOL write), node-mavlink decodes and compares
#   node-to-netpen: node-mavlink packs, netpen parses and compares (TOOL check)
# Exits 77 (ctest: skipped) when Node.js or the pinned node_modules are absent.
set -eu
direction=$1 tool=$2 interop=$3 work=$4
if ! command -v node >/dev/null 2>&1; then
  echo "SKIP: node (Node.js) not found; scripts/install-deps.sh installs it"; exit 77
fi
if [ ! -f "$interop/node_modules/node-mavlink/package.json" ]; then
  echo "SKIP: $interop/node_modules/node-mavlink missing; run scripts/install-deps.sh (npm ci in tests/interop)"; exit 77
fi
mkdir -p "$work"
case "$direction" in
  netpen-to-node)
    "$tool" write "$work/netpen.bin" "$work/netpen.json"
    node "$interop/mavlink_check.mjs" check "$work/netpen.bin" "$work/netpen.json" ;;
  node-to-netpen)
    node "$interop/mavlink_check.mjs" write "$work/node.bin" "$work/node.json"
    "$tool" check "$work/node.bin" "$work/node.json" ;;
  *) echo "interop.sh: unknown direction '$direction'" >&2; exit 2 ;;
esac
