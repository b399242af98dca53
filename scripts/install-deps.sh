#!/usr/bin/env bash
# The one list of system packages netpen needs (Debian 12).
# Idempotent: when every package is already installed it only runs dpkg-query and exits.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev          # linear algebra, rotations
  libapriltag-dev        # AprilTag 3 detection
  libopencv-dev          # camera model, PnP, warps, image and video I/O
  libceres-dev           # map building and localization
  libpolyclipping-dev    # Clipper polygon offset
  libyaml-cpp-dev        # configuration
  nlohmann-json3-dev     # JSON outputs
  libcli11-dev           # command line
  libgtest-dev libgmock-dev googletest  # tests
  libbenchmark-dev       # benchmarks
  gnuplot-nox            # plots (pngcairo)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
