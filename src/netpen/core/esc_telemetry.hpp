#pragma once
// ESC telemetry: each thruster's measured shaft speed (rpm, signed like its command; M1..M6 in
// ArduSub's vectored-frame numbering). The BlueROV2 Basic ESCs report none; BLHeli_32 / AM32 ESCs
// with DShot telemetry do. Read by onboard::ThrusterHealthMonitor.
#include <array>

#include "netpen/core/msgs.hpp"
#include "netpen/core/time.hpp"

namespace netpen {

struct EscTelemetry {
  Time stamp = 0;
  std::array<double, kThrusterCount> rpm{};
};

}  // namespace netpen
