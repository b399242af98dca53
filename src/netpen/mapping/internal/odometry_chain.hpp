#pragma once
// The map builder's odometry state: the dead reckoner (preintegration.hpp), the gyro bias as
// piecewise-constant segments over the IMU stream (Ceres blocks), their priors from stationary
// spans, and the preintegrated links between epochs, cached at each segment's linearisation point.
//
// Contract: without a usable DVL + IMU stream (or with odometry off) dr is empty, nseg = 1 and
// nothing else is used. A link is integrated at b_lin of the segment holding its midpoint and
// corrected to the current bias estimate to first order (link_pose); relinearize() moves b_lin to
// the estimate and drops the cache.
#include <array>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"
#include "netpen/mapping/internal/preintegration.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/mapping/recording.hpp"

namespace netpen::mapping::internal {

struct BiasPrior {
  int seg;
  Eigen::Vector3d mean;
  double sigma;
};

// Dead reckoning between two epochs, integrated at its segment's linearisation point b0.
struct OdometryLink {
  DeadReckoning d;
  int seg = 0;
  Eigen::Vector3d b0 = Eigen::Vector3d::Zero();
};

struct OdometryChain {
  std::optional<DeadReckoner> dr;
  std::vector<BiasPrior> bias_priors;
  Time seg_t0 = 0;
  double total_s = 0.0;  // of the IMU stream
  double seg_len_s = 1.0;
  int nseg = 1;
  double max_link_s = 0.0;
  std::vector<std::array<double, 3>> bias;  // per segment: the Ceres parameter blocks
  std::vector<Eigen::Vector3d> b_lin;       // per segment: the links' linearisation point
  std::map<std::pair<int, int>, std::optional<OdometryLink>> link_cache;  // (epoch a, epoch b)

  int seg_of(Time t) const;
  Eigen::Vector3d bias_of(int k) const;
  // The link from epoch ea (at ta) to epoch eb (at tb), cached; nullopt without dead reckoning,
  // beyond max_link_s or where the streams break.
  const std::optional<OdometryLink>& link(int ea, int eb, Time ta, Time tb);
  // The link at the current bias estimate, to first order (the preintegration's bias Jacobians).
  Pose3 link_pose(const OdometryLink& l) const;
  // b_lin = the current estimate, cached links dropped.
  void relinearize();
};

// The chain for `rec`: dead reckoner (only with use_odometry, o.enabled and a DVL stream), bias
// segments (o.bias_segment_s; one without a random walk), priors from the stationary spans plus a
// weak anchoring one, and b_lin / bias initialised from the nearest span. Sets report's
// stationary_spans and gyro_bias_from_stationary_start.
OdometryChain make_odometry_chain(const SurveyRecording& rec, const MapBuilderParams::Odometry& o, bool use_odometry,
                                  MapBuildReport* report);

}  // namespace netpen::mapping::internal
