#pragma once
// The map builder's odometry state: the dead reckoner (preintegration.hpp), the gyro bias as
// piecewise-constant segments over the IMU stream (Ceres blocks), their priors from stationary
// spans, and the preintegrated links between epochs, cached at each segment's linearisation point.
//
// Contract: without a usable DVL + IMU stream (or with odometry off) dr is empty, nseg = 1 and
// nothing else is used. A recording's rig_odometry (external pose odometry, used only without a
// DVL chain) gives links of its own: X_OG(ta)^-1 X_OG(tb) with no bias terms, each with its
// increments' variances summed (pose_sigma); active() is true with either source. A link is integrated at b_lin of the segment holding its midpoint and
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
  // Pose odometry: (rotation rad, position m) 1-sigma of the whole link; the link has no bias terms.
  std::optional<std::pair<double, double>> pose_sigma;
};

// The recording's rig_odometry as a source of links between two stamps.
class PoseOdometry {
 public:
  // Samples with a finite pose and positive finite sigmas (the first's sigmas aside), in stamp
  // order; a stamp repeated keeps the first. max_gap_s: no link across a longer gap in the stream.
  PoseOdometry(const std::vector<RigOdometrySample>& samples, double max_gap_s);
  bool usable() const { return s_.size() >= 2; }
  // Whether the stream covers stamp t (within its span, no gap longer than max_gap_s around it).
  bool covers(Time t) const;
  // X_OG at t: the sample at t, else interpolated (slerp, linear) between its neighbours.
  std::optional<Pose3> pose_at(Time t) const;
  // The link from ta to tb (ta < tb): motion X_OG(ta)^-1 X_OG(tb) in the rig frame at ta, its
  // duration and length, and pose_sigma from the increments' variances between the two stamps (an
  // increment partly inside counts by the fraction of its time inside).
  std::optional<OdometryLink> link(Time ta, Time tb) const;

 private:
  std::size_t upper(Time t) const;  // first sample with stamp > t
  Time max_gap_;
  std::vector<RigOdometrySample> s_;
};

struct OdometryChain {
  std::optional<DeadReckoner> dr;
  std::optional<PoseOdometry> pose;  // only without dr
  bool active() const { return dr.has_value() || pose.has_value(); }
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
  // The link from epoch ea (at ta) to epoch eb (at tb), cached; nullopt without a source, beyond
  // max_link_s or where the streams break.
  const std::optional<OdometryLink>& link(int ea, int eb, Time ta, Time tb);
  // The link at the current bias estimate, to first order (the preintegration's bias Jacobians).
  Pose3 link_pose(const OdometryLink& l) const;
  // b_lin = the current estimate, cached links dropped.
  void relinearize();
};

// The chain for `rec`: dead reckoner (only with use_odometry, o.enabled and a DVL stream), else the
// pose odometry (use_odometry, o.enabled and rec.rig_odometry; max gap o.pose_max_gap_s), bias
// segments (o.bias_segment_s; one without a random walk), priors from the stationary spans plus a
// weak anchoring one, and b_lin / bias initialised from the nearest span. Sets report's
// stationary_spans and gyro_bias_from_stationary_start.
OdometryChain make_odometry_chain(const SurveyRecording& rec, const MapBuilderParams::Odometry& o, bool use_odometry,
                                  MapBuildReport* report);

}  // namespace netpen::mapping::internal
