#pragma once
// The robust losses of the mapping problems (the public RobustLoss enums cast to this one).
//
// Contract: make_loss returns a new Ceres loss (the caller or a Problem owns it), nullptr for kNone.
#include <ceres/loss_function.h>

namespace netpen::mapping::internal {

enum class RobustLossKind { kNone, kHuber, kCauchy };
ceres::LossFunction* make_loss(RobustLossKind kind, double scale);

}  // namespace netpen::mapping::internal
