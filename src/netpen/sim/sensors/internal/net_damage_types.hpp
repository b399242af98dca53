#pragma once
// One net damage item in a net panel's plane coordinates (net_damage_kernel.hpp has the contract).
#include "netpen/core/net_frame.hpp"

namespace netpen::sim::internal {

struct PanelDamage {
  NetDamageKind kind = NetDamageKind::kHole;
  float s = 0, t = 0;          // centre (m)
  float r = 0;                 // hole / fouling: radius; torn twine: half length
  float ds = 1, dt = 0;        // tear direction in (s, t)
  float density = 1;           // fouling
  float s0 = 0, s1 = 0, t0 = 0, t1 = 0;  // bounding box (m), padded by one mesh
};

}  // namespace netpen::sim::internal
