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
  libzstd-dev            # MCAP chunk compression
  libbz2-dev liblz4-dev  # ROS 1 bag chunks (bz2; lz4 = roslz4's LZ4 frame format), docs/bags.md
  # TEST-ONLY, never linked: the independent ROS 1 bag reader/writer the bag tests compare netpen with
  # (tests/bag/compare_rosbag.py, run by /usr/bin/python3). They pull ROS 1's Python and C++ runtime in.
  python3-rosbag python3-roslz4 python3-sensor-msgs
  cyclonedds-dev         # ROS 2 topics over DDS (src/netpen/dds; Cyclone DDS 0.10, as rmw_cyclonedds_cpp)
  cyclonedds-tools       # tests: idlc, the independent Cyclone subscriber's decoders (tests/dds)
  # TEST-ONLY: eProsima Fast DDS, the default ROS 2 middleware's stack, as the independent subscriber of
  # the DDS interop tests (tests/dds/interop; skipped when missing). netpen itself does not link it.
  libfastrtps-dev fastddsgen fastdds-tools
  libtinyxml2-dev        # tests: MAVLink XML definitions
  iproute2               # tests: loopback up inside the link tests' network namespaces (ip)
  chromium               # TEST-ONLY: headless browser that opens `netpen report`'s page offline (tests/apps/test_report.cpp)
  clang libclang-rt-14-dev  # the libFuzzer targets (make fuzz-smoke; libFuzzer itself is in libclang-rt)
  # The camera stream through OpenCV's GStreamer backend (libopencv-dev does not pull these in):
  gstreamer1.0-plugins-base   # appsrc, appsink, videoconvert
  gstreamer1.0-plugins-good   # udpsrc/udpsink, rtpjitterbuffer, rtph264pay/depay, rtspsrc, v4l2src
  gstreamer1.0-plugins-ugly   # x264enc: the simulated vehicle's H.264 encoder
  gstreamer1.0-libav          # avdec_h264: the H.264 decoder
)
# Node.js and npm run the independent interface checks (tests/interop). A machine that already has
# them (any version >= 18) keeps its own; otherwise Debian's are installed.
if ! command -v npm >/dev/null 2>&1 || ! command -v node >/dev/null 2>&1; then
  PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -ne 0 ]; then
  echo "install-deps: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# npm packages for the interop tests, pinned by tests/interop/package-lock.json. `npm ci` runs only
# when the lock file changed since the last install (a stamp holds its checksum).
interop="$(cd "$(dirname "$0")/.." && pwd)/tests/interop"
stamp="$interop/node_modules/.netpen-lock-sha256"
want="$(sha256sum "$interop/package-lock.json" | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "install-deps: npm ci in tests/interop" >&2
  (cd "$interop" && npm ci --no-audit --no-fund --loglevel=error)
  echo "$want" >"$stamp"
fi
