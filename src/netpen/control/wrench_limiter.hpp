#pragma once
// control::WrenchLimiter: limits a demanded body wrench to what the thrusters can deliver.
//
// The rule is the vehicle's own allocator (model::ThrustAllocator, policy from the vehicle YAML):
// the limited wrench is the wrench the allocator actually achieves for the demand, i.e. with the
// default policy heave Z first, then yaw N, then surge/sway scaled together (direction kept), each
// within the asymmetric T200 thrust range. Inside the envelope the demand passes unchanged. So what
// the controller reports as its output is exactly what the plant receives, and `saturated` means the
// allocator had to cut the demand. (Box limits and "unlimited" exist for analysis and tests.)
#include <limits>
#include <memory>

#include "netpen/core/msgs.hpp"

namespace netpen::model {
class ThrustAllocator;
}

namespace netpen::control {

class WrenchLimiter {
 public:
  // No limit: the output equals the demand (analysis and tests only).
  static WrenchLimiter unlimited();
  // Independent symmetric per-axis limits |tau_j| <= max_abs_j (+inf allowed); each axis is clamped.
  // Throws std::invalid_argument for a NaN or non-positive limit.
  static WrenchLimiter box(const Vector4d& max_abs);
  // The allocator rule above; the allocator is copied.
  static WrenchLimiter from_allocator(const model::ThrustAllocator& allocator);

  // Returns the limited wrench (== tau_B exactly when nothing limits it).
  Wrench4 limit(const Wrench4& tau_B) const;
  bool is_unlimited() const { return kind_ == Kind::kUnlimited; }

 private:
  enum class Kind { kUnlimited, kBox, kAllocator };
  Kind kind_ = Kind::kUnlimited;
  Vector4d max_abs_ = Vector4d::Constant(std::numeric_limits<double>::infinity());
  std::shared_ptr<const model::ThrustAllocator> allocator_;
};

}  // namespace netpen::control
