#include "netpen/mapping/internal/robust_loss.hpp"

namespace netpen::mapping::internal {

ceres::LossFunction* make_loss(RobustLossKind kind, double scale) {
  switch (kind) {
    case RobustLossKind::kHuber:
      return new ceres::HuberLoss(scale);
    case RobustLossKind::kCauchy:
      return new ceres::CauchyLoss(scale);
    case RobustLossKind::kNone:
      break;
  }
  return nullptr;
}

}  // namespace netpen::mapping::internal
