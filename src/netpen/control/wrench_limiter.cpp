#include "netpen/control/wrench_limiter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "netpen/model/thruster_allocation.hpp"

namespace netpen::control {

WrenchLimiter WrenchLimiter::unlimited() { return WrenchLimiter{}; }

WrenchLimiter WrenchLimiter::box(const Vector4d& max_abs) {
  for (int j = 0; j < 4; ++j) {
    if (std::isnan(max_abs[j]) || max_abs[j] <= 0.0) throw std::invalid_argument("WrenchLimiter::box: limits must be > 0");
  }
  WrenchLimiter w;
  w.kind_ = Kind::kBox;
  w.max_abs_ = max_abs;
  return w;
}

WrenchLimiter WrenchLimiter::from_allocator(const model::ThrustAllocator& allocator) {
  WrenchLimiter w;
  w.kind_ = Kind::kAllocator;
  w.allocator_ = std::make_shared<const model::ThrustAllocator>(allocator);
  return w;
}

Wrench4 WrenchLimiter::limit(const Wrench4& tau_B) const {
  switch (kind_) {
    case Kind::kUnlimited:
      return tau_B;
    case Kind::kBox:
      return tau_B.cwiseMax(-max_abs_).cwiseMin(max_abs_);
    case Kind::kAllocator: {
      const model::Allocation a = allocator_->allocate_detailed(tau_B);
      // Inside the envelope keep the demand bit-exact (the achieved wrench differs by rounding only).
      return a.saturated ? a.achieved : tau_B;
    }
  }
  return tau_B;
}

}  // namespace netpen::control
