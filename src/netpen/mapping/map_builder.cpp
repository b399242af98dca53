#include "netpen/mapping/map_builder.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <stdexcept>

#include <ceres/autodiff_cost_function.h>
#include <ceres/covariance.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/detail.hpp"

namespace netpen::mapping {

// ---- parameters ----------------------------------------------------------------------------------

MapBuilderParams parse_map_builder_params(const io::YamlNode& node) {
  MapBuilderParams p;
  const io::YamlNode tags = node.at("tags");
  p.default_tag_size_m = tags.get_double("default_size_m", io::Range::positive());
  if (auto sizes = tags.find("sizes_m")) p.tag_sizes_m = parse_tag_sizes(*sizes);  // YAML keys are the ids
  tags.expect_done();

  const io::YamlNode ref = node.at("reference_tag");
  p.reference_tag_id = ref.get_int("id", io::Range::closed(-1, 1e9));
  const Eigen::Vector3d pos = ref.get_vector3("position_m");
  const Eigen::Vector3d rpy = ref.get_vector3("rpy_deg", io::Range::closed(-360, 360));
  p.T_map_reference_tag =
      make_pose(rotation_from_rpy(deg_to_rad(rpy.x()), deg_to_rad(rpy.y()), deg_to_rad(rpy.z())), pos);
  ref.expect_done();

  const io::YamlNode obs = node.at("observations");
  p.corner_sigma_px = obs.get_double("corner_sigma_px", io::Range::positive());
  const std::string loss = obs.get_enum("robust_loss", {"none", "huber", "cauchy"});
  p.loss = loss == "huber" ? RobustLoss::kHuber : loss == "cauchy" ? RobustLoss::kCauchy : RobustLoss::kNone;
  p.loss_scale = obs.get_double("loss_scale", io::Range::positive());
  p.max_hamming = obs.get_int("max_hamming", io::Range::closed(0, 10));
  p.min_decision_margin = obs.get_double("min_decision_margin", io::Range::non_negative());
  p.min_tag_size_px = obs.get_double("min_tag_size_px", io::Range::non_negative());
  p.init_reject_px = obs.get_double("init_reject_px", io::Range::positive());
  p.reject_px = obs.get_double("reject_px", io::Range::positive());
  p.max_tilt_deg = obs.get_double("max_tilt_deg", io::Range::closed(0, 180));
  obs.expect_done();

  const io::YamlNode kf = node.at("keyframes");
  p.min_translation_m = kf.get_double("min_translation_m", io::Range::non_negative());
  p.min_rotation_deg = kf.get_double("min_rotation_deg", io::Range::non_negative());
  p.max_interval_s = kf.get_double("max_interval_s", io::Range::positive());
  kf.expect_done();

  const io::YamlNode depth = node.at("depth_prior");
  p.use_depth_prior = depth.get_bool("enabled");
  p.depth_sigma_m = depth.get_double("sigma_m", io::Range::positive());
  p.depth_sensor_in_rig_m = depth.get_vector3("sensor_in_rig_m");
  p.depth_max_gap_s = depth.get_double("max_gap_s", io::Range::positive());
  depth.expect_done();

  const io::YamlNode grav = node.at("gravity_prior");
  p.use_gravity_prior = grav.get_bool("enabled");
  p.gravity_sigma_deg = grav.get_double("sigma_deg", io::Range::positive());
  p.gravity_window_s = grav.get_double("window_s", io::Range::positive());
  p.gravity_max_deviation_m_s2 = grav.get_double("max_deviation_m_s2", io::Range::positive());
  p.gravity_m_s2 = grav.get_double("gravity_m_s2", io::Range::closed(9.7, 9.9));
  grav.expect_done();

  // Optional section; absent keys keep the documented defaults of MapBuilderParams::Odometry.
  if (const auto odo = node.find("odometry")) {
    MapBuilderParams::Odometry& o = p.odometry;
    o.enabled = odo->get_bool("enabled", o.enabled);
    o.gyro_noise_density = odo->get_double("gyro_noise_density", o.gyro_noise_density, io::Range::positive());
    o.gyro_bias_random_walk = odo->get_double("gyro_bias_random_walk", o.gyro_bias_random_walk, io::Range::non_negative());
    o.gyro_bias_sigma_rad_s = odo->get_double("gyro_bias_sigma_rad_s", o.gyro_bias_sigma_rad_s, io::Range::positive());
    o.stationary_min_s = odo->get_double("stationary_min_s", o.stationary_min_s, io::Range::positive());
    o.stationary_max_speed_m_s =
        odo->get_double("stationary_max_speed_m_s", o.stationary_max_speed_m_s, io::Range::positive());
    o.stationary_trim_s = odo->get_double("stationary_trim_s", o.stationary_trim_s, io::Range::non_negative());
    o.dvl_noise_density = odo->get_double("dvl_noise_density", o.dvl_noise_density, io::Range::positive());
    o.dvl_bias_m_s = odo->get_double("dvl_bias_m_s", o.dvl_bias_m_s, io::Range::non_negative());
    o.dvl_max_gap_s = odo->get_double("dvl_max_gap_s", o.dvl_max_gap_s, io::Range::positive());
    o.max_link_s = odo->get_double("max_link_s", o.max_link_s, io::Range::positive());
    o.relinearize_bias_rad_s =
        odo->get_double("relinearize_bias_rad_s", o.relinearize_bias_rad_s, io::Range::positive());
    o.max_relinearizations = odo->get_int("max_relinearizations", o.max_relinearizations, io::Range::closed(0, 20));
    o.bias_segment_s = odo->get_double("bias_segment_s", o.bias_segment_s, io::Range::non_negative());
    o.init_solve_every = odo->get_int("init_solve_every", o.init_solve_every, io::Range::closed(1, 1e9));
    o.init_solve_iterations = odo->get_int("init_solve_iterations", o.init_solve_iterations, io::Range::closed(1, 1000));
    o.max_residual_rms = odo->get_double("max_residual_rms", o.max_residual_rms, io::Range::positive());
    o.loop_closure_min_s = odo->get_double("loop_closure_min_s", o.loop_closure_min_s, io::Range::positive());
    o.max_rejected_fraction =
        odo->get_double("max_rejected_fraction", o.max_rejected_fraction, io::Range::closed(0, 1));
    odo->expect_done();
  }

  // Optional section; absent keys keep the documented defaults of MapBuilderParams::NetPrior.
  if (const auto net = node.find("net_prior")) {
    MapBuilderParams::NetPrior& n = p.net_prior;
    n.enabled = net->get_bool("enabled", n.enabled);
    n.position_sigma_m = net->get_double("position_sigma_m", n.position_sigma_m, io::Range::positive());
    n.normal_sigma_deg = net->get_double("normal_sigma_deg", n.normal_sigma_deg, io::Range{0.0, 90.0, true, false});
    n.max_distance_m = net->get_double("max_distance_m", n.max_distance_m, io::Range::positive());
    n.depth_margin_m = net->get_double("depth_margin_m", n.depth_margin_m, io::Range::non_negative());
    net->expect_done();
  }

  const io::YamlNode solver = node.at("solver");
  p.optimize_extrinsics = solver.get_bool("optimize_extrinsics");
  p.compute_covariance = solver.get_bool("compute_covariance");
  p.max_iterations = solver.get_int("max_iterations", io::Range::closed(1, 10000));
  p.num_threads = solver.get_int("num_threads", io::Range::closed(1, 64));
  solver.expect_done();
  node.expect_done();
  return p;
}

MapBuilderParams load_map_builder_params(const std::string& path) {
  const io::YamlNode root = io::YamlNode::load_file(path);
  const MapBuilderParams p = parse_map_builder_params(root.at("map_builder"));
  root.expect_done();
  return p;
}

MapBuilder::MapBuilder(MapBuilderParams params) : params_(std::move(params)) {
  if (!(params_.default_tag_size_m > 0) || !(params_.corner_sigma_px > 0) || !(params_.loss_scale > 0) ||
      !(params_.reject_px > 0) || !(params_.init_reject_px > 0) || params_.max_iterations < 1 ||
      params_.num_threads < 1 || !params_.T_map_reference_tag.matrix().allFinite()) {
    throw std::invalid_argument("MapBuilder: invalid parameters");
  }
  for (const auto& [id, s] : params_.tag_sizes_m) {
    if (!(s > 0)) throw std::invalid_argument("MapBuilder: tag " + std::to_string(id) + ": size must be > 0");
  }
}

// ---- building --------------------------------------------------------------------------------------

namespace {

struct Obs {
  int epoch = -1;
  detail::RigObs ro;  // ro.T_map_tag unused here
  double quality = 0.0;
  bool keep = true;
};

struct Epoch {
  Time stamp = 0;
  std::vector<int> obs;
  bool keyframe = false;
  bool known = false;
  std::array<double, 7> x{0, 0, 0, 1, 0, 0, 0};  // T_map_rig: q (x,y,z,w), p
  std::optional<Eigen::Vector3d> up_rig;  // unit specific force
  double up_sigma_rad = 0;
  std::optional<double> depth_m;
};

struct TagVar {
  bool known = false;
  double size_m = 0.0;
  std::array<double, 4> q{0, 0, 0, 1};
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::vector<int> obs;  // keyframe observations
  int seen = 0;
};

Pose3 pose_of(const std::array<double, 4>& q, const Eigen::Vector3d& p) { return make_pose(detail::from_qstore(q.data()), p); }
Pose3 pose_of(const std::array<double, 7>& x) {
  return make_pose(detail::from_qstore(x.data()), Eigen::Vector3d(x[4], x[5], x[6]));
}

double min_edge_px(const std::array<Eigen::Vector2d, 4>& c) {
  double m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) m = std::min(m, (c[(i + 1) % 4] - c[i]).norm());
  return m;
}

std::optional<double> interpolate_depth(const std::vector<DepthSample>& d, Time t, double max_gap_s) {
  if (d.empty()) return std::nullopt;
  const auto it = std::lower_bound(d.begin(), d.end(), t, [](const DepthSample& s, Time x) { return s.stamp < x; });
  const Time gap = from_seconds(max_gap_s);
  if (it != d.end() && it->stamp == t) return it->depth_m;
  if (it == d.begin() || it == d.end()) {
    const DepthSample& s = it == d.end() ? d.back() : *it;
    if (std::llabs(s.stamp - t) <= gap / 2) return s.depth_m;
    return std::nullopt;
  }
  const DepthSample& a = *(it - 1);
  const DepthSample& b = *it;
  if (b.stamp - a.stamp > gap) return std::nullopt;
  const double w = static_cast<double>(t - a.stamp) / static_cast<double>(b.stamp - a.stamp);
  return (1 - w) * a.depth_m + w * b.depth_m;
}

// Mean specific-force direction within +-window of t, and the standard error of that direction
// (rad) from the samples' own scatter: a vehicle that shakes (thruster chatter, waves) gives a mean
// that is far less certain than a still one, and a fixed sigma would then bend the map.
struct GravityFix {
  Eigen::Vector3d up;
  double sigma_rad = 0;
};
std::optional<GravityFix> gravity_direction(const std::vector<ImuSample>& imu, Time t, const MapBuilderParams& p) {
  const Time w = from_seconds(p.gravity_window_s);
  auto it = std::lower_bound(imu.begin(), imu.end(), t - w, [](const ImuSample& s, Time x) { return s.stamp < x; });
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double sum_sq = 0;
  int n = 0;
  for (; it != imu.end() && it->stamp <= t + w; ++it) {
    if (!it->accel_m_s2.allFinite()) continue;
    sum += it->accel_m_s2;
    sum_sq += it->accel_m_s2.squaredNorm();
    ++n;
  }
  if (n == 0) return std::nullopt;
  const Eigen::Vector3d f = sum / n;
  if (std::abs(f.norm() - p.gravity_m_s2) > p.gravity_max_deviation_m_s2) return std::nullopt;
  // Per-axis variance of the samples (mean over the 3 axes), its standard error over n samples,
  // as an angle at |f|; added in quadrature to the configured floor (sensor bias, misalignment).
  const double var = n > 1 ? std::max(0.0, (sum_sq / n - f.squaredNorm()) / 3.0) * n / (n - 1) : 0.0;
  const double se_rad = std::sqrt(var / n) / f.norm();
  // |f| - g measures the acceleration along gravity only; one of the same size across it tilts the
  // measured direction by about |dev| / g, so that is the prior's sigma too.
  const double accel_rad = std::abs(f.norm() - p.gravity_m_s2) / p.gravity_m_s2;
  return GravityFix{f.normalized(), std::sqrt(std::pow(deg_to_rad(p.gravity_sigma_deg), 2) + se_rad * se_rad +
                                              accel_rad * accel_rad)};
}

// Orientation with the given "up" specific-force direction in the rig and zero yaw.
Eigen::Matrix3d level_from_up(const std::optional<Eigen::Vector3d>& up) {
  if (!up) return Eigen::Matrix3d::Identity();
  // f_rig = R^T (0,0,-1): roll = atan2(-f_y, -f_z), pitch = asin(f_x) for ZYX Euler.
  const Eigen::Vector3d f = *up;
  const double roll = std::atan2(-f.y(), -f.z());
  const double pitch = std::asin(std::clamp(f.x(), -1.0, 1.0));
  return rotation_from_rpy(roll, pitch, 0.0);
}

// ---- dead reckoning ----

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Quaterniond exp_q(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, w / a));
}

// Relative motion of the rig between two stamps, in the frame of the first, with the bias
// Jacobians of IMU preintegration (J_r ~ I per 200 Hz step, whose rotation is tiny).
struct DeadReckoning {
  Eigen::Quaterniond dR = Eigen::Quaterniond::Identity();
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J_R = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_p = Eigen::Matrix3d::Zero();
  double duration_s = 0;
  double distance_m = 0;
};

class DeadReckoner {
 public:
  DeadReckoner(const std::vector<ImuSample>& imu, const std::vector<DvlSample>& dvl, double max_gap_s)
      : max_gap_(from_seconds(max_gap_s)) {
    for (const ImuSample& s : imu) {
      if (s.gyro_rad_s.allFinite()) imu_.push_back(s);
    }
    for (const DvlSample& s : dvl) {
      if (s.valid && s.velocity_m_s.allFinite()) dvl_.push_back(s);
    }
  }
  bool usable() const { return imu_.size() >= 2 && dvl_.size() >= 2; }

  // Gyro-bias estimates from stationary spans: runs of valid DVL samples all below max_speed,
  // anywhere in the recording (a pilot holds still at depth before setting off; at the surface the
  // waves rock the vehicle). Motion starts before the DVL shows it and a settling vehicle still
  // turns slowly, so trim_s is dropped from both ends (not from the start of a span that begins
  // with the recording: the vehicle was at rest before it). Spans shorter than min_s after the trim
  // are not used. A vehicle that holds its position can still rock (waves, tether): a span is only
  // taken as stationary if the gyro's scatter about its mean is within twice its white noise.
  struct StationarySpan {
    Time t0 = 0, t1 = 0;
    Eigen::Vector3d mean_gyro = Eigen::Vector3d::Zero();
    double length_s() const { return to_seconds(t1 - t0); }
  };
  std::vector<StationarySpan> stationary_spans(double max_speed, double min_s, double trim_s,
                                               double gyro_noise_density,
                                               const std::vector<DvlSample>& all_dvl) const {
    std::vector<StationarySpan> out;
    if (all_dvl.empty() || imu_.empty()) return out;
    const Time trim = from_seconds(trim_s);
    auto consider = [&](Time start, Time end, bool at_recording_start) {
      start = at_recording_start ? std::max(start, imu_.front().stamp) : start + trim;
      end -= trim;
      if (to_seconds(end - start) < min_s) return;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      auto it = std::lower_bound(imu_.begin(), imu_.end(), start,
                                 [](const ImuSample& s, Time x) { return s.stamp < x; });
      for (auto i = it; i != imu_.end() && i->stamp <= end; ++i, ++n) sum += i->gyro_rad_s;
      if (n < 2) return;
      const Eigen::Vector3d mean = sum / n;
      double scatter = 0;
      for (auto i = it; i != imu_.end() && i->stamp <= end; ++i) scatter += (i->gyro_rad_s - mean).squaredNorm();
      const double rate_hz = (n - 1) / to_seconds(end - start);
      const double white_var = 3.0 * gyro_noise_density * gyro_noise_density * rate_hz;  // 3 axes
      if (scatter / (n - 1) > 4.0 * white_var) return;
      out.push_back(StationarySpan{start, end, mean});
    };
    bool in_span = false;
    bool from_start = false;
    Time span_start = 0, span_end = 0;
    for (std::size_t k = 0; k < all_dvl.size(); ++k) {
      const DvlSample& s = all_dvl[k];
      const bool still = s.valid && s.velocity_m_s.allFinite() && s.velocity_m_s.norm() < max_speed;
      if (still) {
        if (!in_span) {
          in_span = true;
          from_start = k == 0;
          span_start = s.stamp;
        }
        span_end = s.stamp;
      } else if (in_span) {
        in_span = false;
        consider(span_start, span_end, from_start);
      }
    }
    if (in_span) consider(span_start, span_end, from_start);
    return out;
  }

  std::optional<DeadReckoning> integrate(Time t0, Time t1, const Eigen::Vector3d& bias) const {
    if (!(t1 > t0) || imu_.empty() || t0 < imu_.front().stamp - max_gap_ || t1 > imu_.back().stamp + max_gap_) {
      return std::nullopt;
    }
    DeadReckoning d;
    // Gyro: zero-order hold of the latest sample at or before the segment start.
    auto it = std::upper_bound(imu_.begin(), imu_.end(), t0, [](Time x, const ImuSample& s) { return x < s.stamp; });
    std::size_t i = it == imu_.begin() ? 0 : static_cast<std::size_t>(it - imu_.begin()) - 1;
    auto jt = std::lower_bound(dvl_.begin(), dvl_.end(), t0, [](const DvlSample& s, Time x) { return s.stamp < x; });
    std::size_t j = jt == dvl_.begin() ? 0 : static_cast<std::size_t>(jt - dvl_.begin()) - 1;
    const std::size_t n = imu_.size();
    Time s = t0;
    while (s < t1) {
      while (i + 1 < n && imu_[i + 1].stamp <= s) ++i;
      const Time e = i + 1 < n ? std::min(t1, imu_[i + 1].stamp) : t1;
      // The held sample must be close to the whole segment (an IMU dropout breaks the link).
      if (e - imu_[i].stamp > max_gap_ || imu_[i].stamp - s > max_gap_) return std::nullopt;
      const double dt = to_seconds(e - s);
      const Time mid = s + (e - s) / 2;
      // DVL: linear interpolation between the valid samples around the midpoint.
      while (j + 1 < dvl_.size() && dvl_[j + 1].stamp <= mid) ++j;
      if (j + 1 >= dvl_.size() || dvl_[j].stamp > mid) {
        // Outside the valid samples: hold the nearest one if it is close enough.
        const DvlSample& nd = dvl_[j];
        if (std::llabs(nd.stamp - mid) > max_gap_ / 2) return std::nullopt;
        step(d, imu_[i].gyro_rad_s - bias, nd.velocity_m_s, dt);
      } else {
        const DvlSample& da = dvl_[j];
        const DvlSample& db = dvl_[j + 1];
        if (db.stamp - da.stamp > max_gap_) return std::nullopt;
        const double w = static_cast<double>(mid - da.stamp) / static_cast<double>(db.stamp - da.stamp);
        step(d, imu_[i].gyro_rad_s - bias, (1 - w) * da.velocity_m_s + w * db.velocity_m_s, dt);
      }
      s = e;
    }
    d.duration_s = to_seconds(t1 - t0);
    return d;
  }

 private:
  static void step(DeadReckoning& d, const Eigen::Vector3d& w, const Eigen::Vector3d& v, double dt) {
    const Eigen::Quaterniond half = d.dR * exp_q(0.5 * dt * w);
    d.dp += half * v * dt;
    d.J_p -= d.dR.toRotationMatrix() * skew(v) * d.J_R * dt;
    const Eigen::Quaterniond inc = exp_q(dt * w);
    d.J_R = inc.toRotationMatrix().transpose() * d.J_R - Eigen::Matrix3d::Identity() * dt;
    d.dR = (d.dR * inc).normalized();
    d.distance_m += v.norm() * dt;
  }

  Time max_gap_;
  std::vector<ImuSample> imu_;
  std::vector<DvlSample> dvl_;
};

// 1-sigma (per axis) of a dead-reckoned link: gyro angle random walk and bias random walk for the
// rotation; DVL white noise, a systematic velocity error and the heading error acting over the
// distance travelled (a heading error growing along the path displaces the end by ~ theta d / sqrt 3).
// extra_bias_rad_s: bias uncertainty not estimated in the graph (initialisation ranking only).
std::pair<double, double> link_sigmas(const MapBuilderParams::Odometry& o, double T, double d,
                                      double extra_bias_rad_s = 0.0) {
  const double var_rot = o.gyro_noise_density * o.gyro_noise_density * T +
                         o.gyro_bias_random_walk * o.gyro_bias_random_walk * T * T * T / 3.0 +
                         extra_bias_rad_s * extra_bias_rad_s * T * T;
  const double var_pos = o.dvl_noise_density * o.dvl_noise_density * T + std::pow(o.dvl_bias_m_s * T, 2) +
                         var_rot * d * d / 3.0;
  return {std::sqrt(var_rot), std::sqrt(var_pos)};
}

}  // namespace

TagMap MapBuilder::build(const SurveyRecording& rec, MapBuildReport* report_out) const {
  MapBuildReport report;
  TagMap map = build_once(rec, &report, true);
  // Robust fallback: an odometry solution that disagrees with the tags (a folded chain) is worse
  // than none. Keep only what vision alone connects to the anchor, and say so.
  // Two signs: residuals beyond their noise, or a chain so far off that the consistency gate had to
  // drop a large share of the observations (the contradicting views never reach the residuals).
  const int usable = report.observations - report.observations_invalid;
  if (report.odometry_links > 0 &&
      (report.odometry_residual_rms > params_.odometry.max_residual_rms ||
       report.observations_rejected_init > params_.odometry.max_rejected_fraction * usable)) {
    MapBuildReport fallback;
    map = build_once(rec, &fallback, false);
    fallback.odometry_rejected = true;
    fallback.odometry_residual_rms = report.odometry_residual_rms;
    fallback.gyro_bias_rad_s = report.gyro_bias_rad_s;
    fallback.gyro_bias_segments = report.gyro_bias_segments;
    fallback.stationary_spans = report.stationary_spans;
    fallback.gyro_bias_from_stationary_start = report.gyro_bias_from_stationary_start;
    report = std::move(fallback);
  }
  if (report_out) *report_out = std::move(report);
  return map;
}

TagMap MapBuilder::build_once(const SurveyRecording& rec, MapBuildReport* report_out, bool use_odometry) const {
  // The recording's setup facts fill in what the parameters leave open: sizes of tags the config
  // does not list, and the gauge when the config names no reference tag.
  MapBuilderParams P = params_;
  if (P.reference_tag_id < 0 && rec.reference_tag) {
    P.reference_tag_id = rec.reference_tag->id;
    P.T_map_reference_tag = rec.reference_tag->T_map_tag;
  }
  MapBuildReport report;
  report.reference_tag_id = P.reference_tag_id;
  if (rec.cameras.empty()) throw std::runtime_error("map builder: the recording has no cameras");
  const std::size_t ncam = rec.cameras.size();
  std::map<int, double> sizes(rec.tag_sizes_m.begin(), rec.tag_sizes_m.end());
  for (const auto& [id, sz] : P.tag_sizes_m) sizes[id] = sz;
  auto size_of = [&](int id) {
    const auto it = sizes.find(id);
    return it == sizes.end() ? P.default_tag_size_m : it->second;
  };

  // 1-2. Epochs and gated observations.
  std::vector<std::size_t> order(rec.frames.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return rec.frames[a].capture_stamp < rec.frames[b].capture_stamp; });
  std::vector<Epoch> epochs;
  std::vector<Obs> obs;
  std::map<int, TagVar> tags;
  report.frames = static_cast<int>(rec.frames.size());
  for (std::size_t fi : order) {
    const DetectionFrame& f = rec.frames[fi];
    if (epochs.empty() || epochs.back().stamp != f.capture_stamp) {
      epochs.emplace_back();
      epochs.back().stamp = f.capture_stamp;
    }
    const int e = static_cast<int>(epochs.size()) - 1;
    for (const TagObservation& t : f.tags) {
      ++report.observations;
      if (f.camera_index < 0 || f.camera_index >= static_cast<int>(ncam) || t.id < 0 || t.hamming > P.max_hamming ||
          !(t.decision_margin >= P.min_decision_margin)) {
        ++report.observations_invalid;
        continue;
      }
      Obs o;
      o.epoch = e;
      o.ro.camera = f.camera_index;
      o.ro.size_m = size_of(t.id);
      const vision::CameraModel& cam = rec.cameras[static_cast<std::size_t>(f.camera_index)];
      if (!detail::prepare_rig_obs(cam, t, P.corner_sigma_px, &o.ro)) {
        ++report.observations_invalid;
        continue;
      }
      const double edge = min_edge_px(o.ro.ideal_px);
      if (edge < P.min_tag_size_px) {
        ++report.observations_invalid;
        continue;
      }
      o.quality = edge * std::min(o.ro.cand.ambiguity_ratio, 10.0);
      epochs[static_cast<std::size_t>(e)].obs.push_back(static_cast<int>(obs.size()));
      ++tags[t.id].seen;
      obs.push_back(o);
    }
  }
  // Drop epochs without usable observations.
  {
    std::vector<Epoch> kept;
    std::vector<int> remap(epochs.size(), -1);
    for (std::size_t e = 0; e < epochs.size(); ++e) {
      if (epochs[e].obs.empty()) continue;
      remap[e] = static_cast<int>(kept.size());
      kept.push_back(std::move(epochs[e]));
    }
    for (auto& o : obs) o.epoch = remap[static_cast<std::size_t>(o.epoch)];
    epochs = std::move(kept);
  }
  report.epochs = static_cast<int>(epochs.size());
  if (epochs.empty()) throw std::runtime_error("map builder: the recording has no usable tag observations");
  if (P.reference_tag_id >= 0 && !tags.count(P.reference_tag_id)) {
    throw std::runtime_error("map builder: reference tag " + std::to_string(P.reference_tag_id) +
                             " is never observed in the recording");
  }

  // 3. Keyframes.
  {
    std::set<int> seen;
    std::set<std::pair<int, int>> pairs;
    int last = -1;
    for (std::size_t e = 0; e < epochs.size(); ++e) {
      Epoch& ep = epochs[e];
      std::vector<int> ids;
      for (int oi : ep.obs) ids.push_back(obs[static_cast<std::size_t>(oi)].ro.id);
      std::sort(ids.begin(), ids.end());
      bool kf = last < 0;
      for (int id : ids) kf = kf || !seen.count(id);
      for (std::size_t a = 0; a < ids.size() && !kf; ++a) {
        for (std::size_t b = a + 1; b < ids.size() && !kf; ++b) kf = !pairs.count({ids[a], ids[b]});
      }
      if (!kf && to_seconds(ep.stamp - epochs[static_cast<std::size_t>(last)].stamp) > P.max_interval_s) kf = true;
      if (!kf) {
        // Motion through a tag seen by the same camera in both: T_kf_e = T_cam_tag(kf) * T_cam_tag(e)^-1.
        bool common = false;
        for (int oi : ep.obs) {
          const Obs& o = obs[static_cast<std::size_t>(oi)];
          for (int oj : epochs[static_cast<std::size_t>(last)].obs) {
            const Obs& k = obs[static_cast<std::size_t>(oj)];
            if (k.ro.id != o.ro.id || k.ro.camera != o.ro.camera) continue;
            common = true;
            const Pose3 d = k.ro.cand.T_cam_tag[0] * o.ro.cand.T_cam_tag[0].inverse();
            if (d.translation().norm() > P.min_translation_m ||
                Eigen::AngleAxisd(d.linear()).angle() > deg_to_rad(P.min_rotation_deg)) {
              kf = true;
            }
            break;
          }
          if (common) break;
        }
        if (!common) kf = true;
      }
      if (!kf) continue;
      ep.keyframe = true;
      last = static_cast<int>(e);
      for (std::size_t a = 0; a < ids.size(); ++a) {
        seen.insert(ids[a]);
        for (std::size_t b = a + 1; b < ids.size(); ++b) pairs.insert({ids[a], ids[b]});
      }
    }
  }
  std::vector<int> kfs;
  for (std::size_t e = 0; e < epochs.size(); ++e) {
    if (!epochs[e].keyframe) continue;
    kfs.push_back(static_cast<int>(e));
    Epoch& ep = epochs[e];
    if (const auto g = gravity_direction(rec.imu, ep.stamp, P)) {
      ep.up_rig = g->up;
      ep.up_sigma_rad = g->sigma_rad;
    }
    if (P.use_depth_prior) ep.depth_m = interpolate_depth(rec.depth, ep.stamp, P.depth_max_gap_s);
    for (int oi : ep.obs) {
      const Obs& o = obs[static_cast<std::size_t>(oi)];
      auto& tv = tags[o.ro.id];
      tv.size_m = o.ro.size_m;
      tv.obs.push_back(oi);
    }
  }
  report.keyframes = static_cast<int>(kfs.size());

  // Odometry: only with a DVL stream (and the IMU). The gyro bias is piecewise constant over
  // segments tied by its random walk; stationary spans give priors on their segments.
  const MapBuilderParams::Odometry& OP = P.odometry;
  std::optional<DeadReckoner> dr;
  if (use_odometry && OP.enabled && !rec.dvl.empty()) {
    dr.emplace(rec.imu, rec.dvl, OP.dvl_max_gap_s);
    if (!dr->usable()) dr.reset();
  }
  struct BiasPrior {
    int seg;
    Eigen::Vector3d mean;
    double sigma;
  };
  std::vector<BiasPrior> bias_priors;
  Time seg_t0 = 0;
  double total_s = 0.0;  // of the IMU stream
  double seg_len_s = 1.0;
  int nseg = 1;
  if (dr) {
    seg_t0 = rec.imu.front().stamp;
    total_s = std::max(to_seconds(rec.imu.back().stamp - seg_t0), 1e-3);
    if (OP.bias_segment_s > 0 && OP.gyro_bias_random_walk > 0) {
      nseg = std::max(1, static_cast<int>(std::ceil(total_s / OP.bias_segment_s - 1e-9)));
    }
    seg_len_s = total_s / nseg;
  }
  auto seg_of = [&](Time t) {
    const int k = static_cast<int>(std::floor(to_seconds(t - seg_t0) / seg_len_s));
    return std::clamp(k, 0, nseg - 1);
  };
  std::vector<std::array<double, 3>> bias(static_cast<std::size_t>(nseg), std::array<double, 3>{0, 0, 0});
  std::vector<Eigen::Vector3d> b_lin(static_cast<std::size_t>(nseg), Eigen::Vector3d::Zero());
  if (dr) {
    const auto spans = dr->stationary_spans(OP.stationary_max_speed_m_s, OP.stationary_min_s, OP.stationary_trim_s,
                                            OP.gyro_noise_density, rec.dvl);
    for (const auto& sp : spans) {
      // The estimate's white noise, plus how far the bias wanders from the span: over the whole
      // survey with one constant bias, within its segment with piecewise-constant ones.
      const double wander_var = std::pow(OP.gyro_bias_random_walk, 2) * (nseg == 1 ? total_s : seg_len_s / 3.0);
      bias_priors.push_back(BiasPrior{seg_of(sp.t0 + (sp.t1 - sp.t0) / 2), sp.mean_gyro,
                                      std::sqrt(std::pow(OP.gyro_noise_density, 2) / sp.length_s() + wander_var)});
    }
    report.stationary_spans = static_cast<int>(spans.size());
    report.gyro_bias_from_stationary_start = !spans.empty();
    // A weak prior anchors the chain of segments when no span does (and costs nothing when one does).
    bias_priors.push_back(BiasPrior{0, spans.empty() ? Eigen::Vector3d::Zero() : spans.front().mean_gyro,
                                    OP.gyro_bias_sigma_rad_s});
    // Linearisation point and initial value: the nearest span's estimate.
    for (int k = 0; k < nseg; ++k) {
      const Time mid = seg_t0 + from_seconds((k + 0.5) * seg_len_s);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& sp : spans) {
        const double d = std::abs(to_seconds(sp.t0 + (sp.t1 - sp.t0) / 2 - mid));
        if (d < best) best = d, b_lin[static_cast<std::size_t>(k)] = sp.mean_gyro;
      }
      for (int i = 0; i < 3; ++i) bias[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] = b_lin[static_cast<std::size_t>(k)][i];
    }
  }
  auto bias_of = [&](int k) {
    const auto& b = bias[static_cast<std::size_t>(k)];
    return Eigen::Vector3d(b[0], b[1], b[2]);
  };
  // Dead reckoning between two epochs, integrated at its segment's linearisation point (cached
  // until that moves).
  struct Link {
    DeadReckoning d;
    int seg = 0;
    Eigen::Vector3d b0 = Eigen::Vector3d::Zero();
  };
  std::map<std::pair<int, int>, std::optional<Link>> link_cache;
  auto link_between = [&](int ea, int eb) -> const std::optional<Link>& {
    auto it = link_cache.find({ea, eb});
    if (it != link_cache.end()) return it->second;
    std::optional<Link> l;
    const Time ta = epochs[static_cast<std::size_t>(ea)].stamp, tb = epochs[static_cast<std::size_t>(eb)].stamp;
    if (dr && to_seconds(tb - ta) <= OP.max_link_s) {
      const int k = seg_of(ta + (tb - ta) / 2);
      if (auto d = dr->integrate(ta, tb, b_lin[static_cast<std::size_t>(k)])) l = Link{*d, k, b_lin[static_cast<std::size_t>(k)]};
    }
    return link_cache.emplace(std::make_pair(ea, eb), std::move(l)).first->second;
  };
  // The link at the current bias estimate, to first order (the preintegration's bias Jacobians).
  auto link_pose = [&](const Link& l) {
    const Eigen::Vector3d db = bias_of(l.seg) - l.b0;
    return make_pose((l.d.dR * exp_q(l.d.J_R * db)).toRotationMatrix(), l.d.dp + l.d.J_p * db);
  };

  std::vector<Pose3> T_rig_cam(ncam), T_cam_rig(ncam);
  for (std::size_t c = 0; c < ncam; ++c) {
    T_rig_cam[c] = rec.cameras[c].T_rig_camera();
    T_cam_rig[c] = T_rig_cam[c].inverse();
  }
  auto obs_rms = [&](const Obs& o, const Pose3& T_map_rig, const Pose3& T_map_tag) {
    detail::RigObs ro = o.ro;
    ro.T_map_tag = T_map_tag;
    const Pose3 T_cam_tag = T_cam_rig[static_cast<std::size_t>(o.ro.camera)] * T_map_rig.inverse() * T_map_tag;
    return detail::corners_rms_px(detail::Pinhole::of(rec.cameras[static_cast<std::size_t>(o.ro.camera)]), T_cam_tag,
                                  o.ro.size_m, o.ro.ideal_px);
  };

  std::vector<std::array<double, 4>> cam_q(ncam);
  std::vector<Eigen::Vector3d> cam_p(ncam);
  for (std::size_t c = 0; c < ncam; ++c) {
    cam_q[c] = detail::to_qstore(T_rig_cam[c].linear());
    cam_p[c] = T_rig_cam[c].translation();
  }
  auto make_residual = [&](const Obs& o) {
    detail::TagCornersResidual r;
    for (int i = 0; i < 4; ++i) r.p_tag[i] = tag_corner_in_tag(i, o.ro.size_m);
    r.u_meas = o.ro.ideal_px;
    r.W = o.ro.W;
    const detail::Pinhole ph = detail::Pinhole::of(rec.cameras[static_cast<std::size_t>(o.ro.camera)]);
    r.fx = ph.fx;
    r.fy = ph.fy;
    r.cx = ph.cx;
    r.cy = ph.cy;
    return r;
  };
  auto residual_rms_px = [&](const Obs& o) {
    const Epoch& ep = epochs[static_cast<std::size_t>(o.epoch)];
    const TagVar& tv = tags.at(o.ro.id);
    const auto c = static_cast<std::size_t>(o.ro.camera);
    const detail::TagCornersResidual r = make_residual(o);
    double res[8];
    if (!r(ep.x.data(), tv.q.data(), tv.p.data(), cam_q[c].data(), cam_p[c].data(), res)) {
      return std::numeric_limits<double>::infinity();
    }
    double s = 0;
    for (double v : res) s += v * v;
    return std::sqrt(s / 4.0) * P.corner_sigma_px;
  };

  int anchor_epoch = -1;
  const bool use_net_prior = P.net_prior.enabled && rec.net && rec.net->polygon_W_m.size() >= 2;
  // One Ceres problem over the placed keyframes and tags: the observations that use_obs admits,
  // depth and gravity priors, odometry links between consecutive keyframes of the graph (whatever
  // their gap in time: an epoch only exists where tags are seen) with their segments' biases, the
  // bias priors and the random walk between segments; solved in place.
  struct GraphSolve {
    ceres::Solver::Summary summary;
    int used = 0, depth_priors = 0, gravity_priors = 0, odometry_links = 0, net_priors = 0;
  };
  auto solve_graph = [&](const std::function<bool(const Obs&)>& use_obs, int max_iterations,
                         std::unique_ptr<ceres::Problem>* problem_out,
                         std::vector<ceres::ResidualBlockId>* odometry_out) {
    GraphSolve gs;
    ceres::Problem::Options popt;
    popt.manifold_ownership = ceres::TAKE_OWNERSHIP;
    popt.loss_function_ownership = ceres::TAKE_OWNERSHIP;
    auto problem = std::make_unique<ceres::Problem>(popt);
    auto ordering = std::make_unique<ceres::ParameterBlockOrdering>();
    ceres::LossFunction* loss = detail::make_loss(static_cast<detail::RobustLossKind>(P.loss), P.loss_scale);
    std::set<int> tags_in, epochs_in;
    std::vector<bool> cam_in(ncam, false);
    for (int e : kfs) {
      Epoch& ep = epochs[static_cast<std::size_t>(e)];
      for (int oi : ep.obs) {
        const Obs& o = obs[static_cast<std::size_t>(oi)];
        if (!use_obs(o)) continue;
        TagVar& tv = tags[o.ro.id];
        const auto c = static_cast<std::size_t>(o.ro.camera);
        if (!problem->HasParameterBlock(ep.x.data())) problem->AddParameterBlock(ep.x.data(), 7, new detail::PoseManifold);
        for (auto* q : {tv.q.data(), cam_q[c].data()}) {
          if (!problem->HasParameterBlock(q)) problem->AddParameterBlock(q, 4, new detail::RightQuaternionManifold);
        }
        problem->AddResidualBlock(
            new ceres::AutoDiffCostFunction<detail::TagCornersResidual, 8, 7, 4, 3, 4, 3>(
                new detail::TagCornersResidual(make_residual(o))),
            loss, ep.x.data(), tv.q.data(), tv.p.data(), cam_q[c].data(), cam_p[c].data());
        tags_in.insert(o.ro.id);
        epochs_in.insert(e);
        cam_in[c] = true;
        ++gs.used;
      }
    }
    if (gs.used == 0) {
      if (loss) delete loss;
      throw std::runtime_error("map builder: no consistent observations are left to build a map from");
    }
    for (int e : epochs_in) {
      Epoch& ep = epochs[static_cast<std::size_t>(e)];
      ordering->AddElementToGroup(ep.x.data(), 0);
      if (P.use_gravity_prior && ep.up_rig) {
        auto* g = new detail::GravityResidual;
        g->f_meas_unit = *ep.up_rig;
        // Two unit axes orthogonal to the measured direction.
        Eigen::Vector3d a = ep.up_rig->unitOrthogonal();
        Eigen::Vector3d b = ep.up_rig->cross(a);
        g->P.row(0) = a.transpose() / ep.up_sigma_rad;
        g->P.row(1) = b.transpose() / ep.up_sigma_rad;
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<detail::GravityResidual, 2, 7>(g), nullptr,
                                  ep.x.data());
        ++gs.gravity_priors;
      }
      if (P.use_depth_prior && ep.depth_m) {
        auto* d = new detail::DepthResidual;
        d->depth_m = *ep.depth_m;
        d->lever_rig_m = P.depth_sensor_in_rig_m;
        d->inv_sigma = 1.0 / P.depth_sigma_m;
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<detail::DepthResidual, 1, 7>(d), nullptr,
                                  ep.x.data());
        ++gs.depth_priors;
      }
    }
    if (odometry_out) odometry_out->clear();
    if (dr) {
      // Beyond the white noise and the in-link random walk, a piecewise-constant bias misses how far
      // the true bias wanders from its segment's mean (~ rw^2 L / 3).
      const double wander = nseg > 1 ? OP.gyro_bias_random_walk * std::sqrt(seg_len_s / 3.0) : 0.0;
      int prev = -1;
      for (int e : epochs_in) {
        if (prev >= 0) {
          Epoch& ea = epochs[static_cast<std::size_t>(prev)];
          Epoch& eb = epochs[static_cast<std::size_t>(e)];
          if (const std::optional<Link>& l = link_between(prev, e)) {
            auto* r = new detail::OdometryResidual;
            r->dR = l->d.dR;
            r->dp = l->d.dp;
            r->J_R = l->d.J_R;
            r->J_p = l->d.J_p;
            r->b0 = l->b0;
            const auto [s_rot, s_pos] = link_sigmas(OP, l->d.duration_s, l->d.distance_m, wander);
            r->inv_sigma_rot = 1.0 / s_rot;
            r->inv_sigma_pos = 1.0 / s_pos;
            const ceres::ResidualBlockId id = problem->AddResidualBlock(
                new ceres::AutoDiffCostFunction<detail::OdometryResidual, 6, 7, 7, 3>(r), nullptr, ea.x.data(),
                eb.x.data(), bias[static_cast<std::size_t>(l->seg)].data());
            if (odometry_out) odometry_out->push_back(id);
            ++gs.odometry_links;
          }
        }
        prev = e;
      }
      if (gs.odometry_links > 0) {
        for (int k = 0; k < nseg; ++k) {
          if (!problem->HasParameterBlock(bias[static_cast<std::size_t>(k)].data())) {
            problem->AddParameterBlock(bias[static_cast<std::size_t>(k)].data(), 3);
          }
        }
        for (const BiasPrior& bp : bias_priors) {
          auto* r = new detail::BiasPriorResidual;
          r->mean = bp.mean;
          r->inv_sigma = 1.0 / bp.sigma;
          problem->AddResidualBlock(new ceres::AutoDiffCostFunction<detail::BiasPriorResidual, 3, 3>(r), nullptr,
                                    bias[static_cast<std::size_t>(bp.seg)].data());
        }
        // Averages of a random walk over adjacent segments of length L differ by ~ rw sqrt(2 L / 3).
        const double s_rw = OP.gyro_bias_random_walk * std::sqrt(2.0 * seg_len_s / 3.0);
        for (int k = 0; k + 1 < nseg; ++k) {
          auto* r = new detail::BiasRandomWalkResidual;
          r->inv_sigma = 1.0 / s_rw;
          problem->AddResidualBlock(new ceres::AutoDiffCostFunction<detail::BiasRandomWalkResidual, 3, 3, 3>(r),
                                    nullptr, bias[static_cast<std::size_t>(k)].data(),
                                    bias[static_cast<std::size_t>(k + 1)].data());
        }
      }
    }
    for (int id : tags_in) {
      ordering->AddElementToGroup(tags[id].q.data(), 1);
      ordering->AddElementToGroup(tags[id].p.data(), 1);
    }
    if (use_net_prior) {
      // Each tag is associated with the panel nearest its current estimate at every solve, so a
      // tag first placed a little off settles onto its own panel as the chain improves.
      const NetSpec& net = *rec.net;
      const std::set<int> on_net(rec.net_tag_ids.begin(), rec.net_tag_ids.end());
      const double inv_sp = 1.0 / P.net_prior.position_sigma_m;
      const double inv_sr = 1.0 / std::sin(deg_to_rad(P.net_prior.normal_sigma_deg));
      for (int id : tags_in) {
        if (id == P.reference_tag_id) continue;  // held at its surveyed pose anyway
        if (!on_net.empty() && !on_net.count(id)) continue;
        TagVar& tv = tags[id];
        if (tv.p.z() < net.top_depth_m - P.net_prior.depth_margin_m ||
            tv.p.z() > net.bottom_depth_m + P.net_prior.depth_margin_m) {
          continue;
        }
        Eigen::Vector2d n0;
        double d0 = 0.0, dist = 0.0;
        if (!detail::nearest_net_panel(net.polygon_W_m, tv.p.head<2>(), &n0, &d0, &dist) ||
            dist > P.net_prior.max_distance_m) {
          continue;
        }
        // The side the tag faces, from its estimate; a tag seen edge-on to the panel is not on it.
        const Eigen::Vector3d z_tag = detail::from_qstore(tv.q.data()).col(2);
        const double c = z_tag.head<2>().dot(n0);
        if (std::abs(c) < 0.5) continue;
        const double sgn = c > 0.0 ? 1.0 : -1.0;
        auto* r = new detail::NetPlaneResidual;
        r->n = Eigen::Vector3d(sgn * n0.x(), sgn * n0.y(), 0.0);
        r->d_m = sgn * d0 + rec.net_tag_offset_m;
        r->inv_sigma_pos = inv_sp;
        r->inv_sigma_rot = inv_sr;
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<detail::NetPlaneResidual, 4, 4, 3>(r), nullptr,
                                  tv.q.data(), tv.p.data());
        ++gs.net_priors;
      }
    }
    for (std::size_t c = 0; c < ncam; ++c) {
      if (!cam_in[c]) continue;
      ordering->AddElementToGroup(cam_q[c].data(), 1);
      ordering->AddElementToGroup(cam_p[c].data(), 1);
      if (!(P.optimize_extrinsics && c > 0)) {
        problem->SetParameterBlockConstant(cam_q[c].data());
        problem->SetParameterBlockConstant(cam_p[c].data());
      }
    }
    if (P.reference_tag_id >= 0) {
      if (!tags_in.count(P.reference_tag_id)) {
        throw std::runtime_error("map builder: no consistent observation of the reference tag " +
                                 std::to_string(P.reference_tag_id));
      }
      problem->SetParameterBlockConstant(tags[P.reference_tag_id].q.data());
      problem->SetParameterBlockConstant(tags[P.reference_tag_id].p.data());
    } else {
      if (!epochs_in.count(anchor_epoch)) {
        throw std::runtime_error("map builder: the anchoring first keyframe has no consistent observation");
      }
      problem->SetParameterBlockConstant(epochs[static_cast<std::size_t>(anchor_epoch)].x.data());
    }
    ceres::Solver::Options so;
    if (gs.odometry_links > 0) {
      // Rig poses linked to each other are no independent set: no Schur elimination of them.
      so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    } else {
      so.linear_solver_type = (tags_in.size() + ncam) * 6 <= 3000 ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
      so.linear_solver_ordering = std::move(ordering);
    }
    so.max_num_iterations = max_iterations;
    so.num_threads = P.num_threads;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.function_tolerance = 1e-9;
    so.parameter_tolerance = 1e-10;
    ceres::Solve(so, problem.get(), &gs.summary);
    if (!gs.summary.IsSolutionUsable()) {
      throw std::runtime_error("map builder: Ceres failed: " + gs.summary.message);
    }
    if (problem_out) *problem_out = std::move(problem);
    return gs;
  };

  // 4. Initialisation, best observations first.
  using Edge = std::pair<double, int>;  // quality, observation
  std::priority_queue<Edge> pq;
  auto push_epoch = [&](int e) {
    for (int oi : epochs[static_cast<std::size_t>(e)].obs) {
      if (!tags[obs[static_cast<std::size_t>(oi)].ro.id].known) pq.push({obs[static_cast<std::size_t>(oi)].quality, oi});
    }
  };
  auto push_tag = [&](int id) {
    for (int oi : tags[id].obs) {
      if (!epochs[static_cast<std::size_t>(obs[static_cast<std::size_t>(oi)].epoch)].known) {
        pq.push({obs[static_cast<std::size_t>(oi)].quality, oi});
      }
    }
  };
  auto set_tag = [&](int id, const Pose3& T) {
    TagVar& tv = tags[id];
    tv.known = true;
    tv.q = detail::to_qstore(T.linear());
    tv.p = T.translation();
  };
  auto set_epoch = [&](int e, const Pose3& T) {
    Epoch& ep = epochs[static_cast<std::size_t>(e)];
    ep.known = true;
    const auto q = detail::to_qstore(T.linear());
    std::copy(q.begin(), q.end(), ep.x.begin());
    for (int i = 0; i < 3; ++i) ep.x[4 + static_cast<std::size_t>(i)] = T.translation()[i];
    ++report.keyframes_initialized;
  };
  if (P.reference_tag_id >= 0) {
    set_tag(P.reference_tag_id, P.T_map_reference_tag);
    push_tag(P.reference_tag_id);
  } else {
    anchor_epoch = kfs.front();
    const Epoch& ep = epochs[static_cast<std::size_t>(anchor_epoch)];
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
    const Eigen::Matrix3d R0 = level_from_up(P.use_gravity_prior ? ep.up_rig : std::nullopt);
    if (ep.depth_m) p0.z() = *ep.depth_m - (R0 * P.depth_sensor_in_rig_m).z();
    set_epoch(anchor_epoch, make_pose(R0, p0));
    push_epoch(anchor_epoch);
  }
  // Looser than any plausible depth-sensor error plus the initial pose error, tighter than the
  // distance between tag rows.
  constexpr double kInitMaxDepthError_m = 0.1;
  detail::RigSolveOptions ropt;
  ropt.loss = static_cast<detail::RobustLossKind>(P.loss);
  ropt.loss_scale = P.loss_scale;
  ropt.sigma_px = P.corner_sigma_px;
  ropt.consensus_px = P.init_reject_px * 2.0;
  ropt.reject_px = P.init_reject_px;
  ropt.max_iterations = 10;
  ropt.compute_covariance = false;
  // The rig-pose options for one keyframe: its IMU gravity hint, if it has one, gates the tilt.
  auto rig_options_for = [&](const Epoch& ep) {
    detail::RigSolveOptions o = ropt;
    o.up_rig = ep.up_rig.value_or(Eigen::Vector3d(0, 0, -1));
    o.max_tilt_rad = ep.up_rig ? deg_to_rad(P.max_tilt_deg) : kPi;
    return o;
  };
  auto run_queue = [&]() {
  while (!pq.empty()) {
    const int oi = pq.top().second;
    pq.pop();
    const Obs& o = obs[static_cast<std::size_t>(oi)];
    Epoch& ep = epochs[static_cast<std::size_t>(o.epoch)];
    TagVar& tv = tags[o.ro.id];
    if (ep.known == tv.known) continue;
    if (ep.known) {
      // Place the tag; of its two IPPE solutions take the one that best explains every observation
      // of this tag from keyframes already placed (the planar flip, decided by more views).
      const Pose3 T_map_cam = pose_of(ep.x) * T_rig_cam[static_cast<std::size_t>(o.ro.camera)];
      int best = 0;
      double best_err = std::numeric_limits<double>::infinity();
      for (int s = 0; s < o.ro.cand.count; ++s) {
        const Pose3 T = T_map_cam * o.ro.cand.T_cam_tag[s];
        double err = 0;
        for (int oj : tv.obs) {
          const Obs& k = obs[static_cast<std::size_t>(oj)];
          const Epoch& ek = epochs[static_cast<std::size_t>(k.epoch)];
          if (!ek.known) continue;
          err += std::min(obs_rms(k, pose_of(ek.x), T), P.init_reject_px * 4.0);
        }
        if (err < best_err) best_err = err, best = s;
      }
      set_tag(o.ro.id, T_map_cam * o.ro.cand.T_cam_tag[best]);
      push_tag(o.ro.id);
    } else {
      // Place the keyframe from every placed tag it sees, robustly, with IMU gravity for flips.
      std::vector<detail::RigObs> ros;
      for (int oj : ep.obs) {
        const Obs& k = obs[static_cast<std::size_t>(oj)];
        const TagVar& tk = tags[k.ro.id];
        if (!tk.known) continue;
        detail::RigObs r = k.ro;
        r.T_map_tag = pose_of(tk.q, tk.p);
        ros.push_back(r);
      }
      // With odometry, a keyframe that sees a single placed tag waits for the dead-reckoning chain:
      // one small tag's planar flip, taken wrongly, would turn everything chained after it.
      // (The first keyframe of all, placed from the reference tag, has no chain to wait for.)
      if (dr && ros.size() < 2 && report.keyframes_initialized > 0) continue;
      const detail::RigSolveResult r = detail::solve_rig_pose(ros, rec.cameras, rig_options_for(ep));
      if (!r.ok) continue;  // retried when another of its tags is placed
      // The depth sensor vetoes a placement far from its reading (a misread id seen alone).
      if (ep.depth_m && std::abs(r.T_map_rig.translation().z() + (r.T_map_rig.linear() * P.depth_sensor_in_rig_m).z() -
                                 *ep.depth_m) > kInitMaxDepthError_m) {
        continue;
      }
      set_epoch(o.epoch, r.T_map_rig);
      push_epoch(o.epoch);
    }
  }
  };
  run_queue();
  // 4a. Through the odometry chain: what co-visibility does not reach (tags never in view together)
  // is reached by dead reckoning from the nearest placed keyframe, forwards or backwards in time.
  // Of the unplaced keyframes that see an unplaced tag, those whose dead-reckoning sigma is within a
  // factor 2 of the smallest compete on observation quality (best observations first); the winner
  // is placed, its tags follow from it through the queue, and the chain is walked again.
  // Incrementally: every init_solve_every placements the graph placed so far is solved, so the
  // chain goes on from re-estimated poses and biases (a chain run on a wrong bias for the whole
  // survey bends so far that the batch lands in a folded minimum).
  int placed_since_solve = 0;
  auto solve_placed = [&]() {
    solve_graph(
        [&](const Obs& o) {
          const Epoch& ep = epochs[static_cast<std::size_t>(o.epoch)];
          const TagVar& tv = tags[o.ro.id];
          return ep.known && tv.known && obs_rms(o, pose_of(ep.x), pose_of(tv.q, tv.p)) < P.init_reject_px;
        },
        OP.init_solve_iterations, nullptr, nullptr);
    ++report.incremental_solves;
    placed_since_solve = 0;
  };
  const double wander_init = nseg > 1 ? OP.gyro_bias_random_walk * std::sqrt(seg_len_s / 3.0) : 0.0;
  // Dead-reckoning sigma grows along a chain, so only keyframes within a few links of a placed one
  // can be within the factor 2: each front (a placed keyframe next to an unplaced one) is walked
  // only that far, which keeps this step linear in the survey rather than quadratic.
  const std::size_t K = kfs.size();
  auto known_at = [&](std::size_t i) { return epochs[static_cast<std::size_t>(kfs[i])].known; };
  while (dr && K > 0) {
    const double extra_bias = std::hypot(
        report.gyro_bias_from_stationary_start ? bias_priors.front().sigma : OP.gyro_bias_sigma_rad_s, wander_init);
    struct Cand {
      std::size_t i;
      Pose3 T;
      double sigma;
      double quality;
    };
    // Fronts: (placed keyframe, direction).
    std::vector<std::pair<std::size_t, int>> fronts;
    for (std::size_t i = 0; i < K; ++i) {
      if (!known_at(i)) continue;
      if (i + 1 < K && !known_at(i + 1)) fronts.emplace_back(i, +1);
      if (i > 0 && !known_at(i - 1)) fronts.emplace_back(i, -1);
    }
    // One step of the chain from keyframe i towards i + dir, or nullopt without a link.
    auto step = [&](std::size_t i, int dir, const Pose3& T) -> std::optional<std::pair<Pose3, const Link*>> {
      const std::size_t j = dir > 0 ? i + 1 : i - 1;
      const std::optional<Link>& l = dir > 0 ? link_between(kfs[i], kfs[j]) : link_between(kfs[j], kfs[i]);
      if (!l) return std::nullopt;
      return std::make_pair(dir > 0 ? T * link_pose(*l) : T * link_pose(*l).inverse(), &*l);
    };
    double min_sigma = std::numeric_limits<double>::infinity();
    for (const auto& [i0, dir] : fronts) {
      if (const auto st = step(i0, dir, pose_of(epochs[static_cast<std::size_t>(kfs[i0])].x))) {
        min_sigma = std::min(min_sigma, link_sigmas(OP, st->second->d.duration_s, st->second->d.distance_m, extra_bias).second);
      }
    }
    if (!std::isfinite(min_sigma)) break;
    std::vector<Cand> cands;
    for (const auto& [i0, dir] : fronts) {
      Pose3 T = pose_of(epochs[static_cast<std::size_t>(kfs[i0])].x);
      double T_s = 0, d_m = 0;
      for (std::size_t i = i0;;) {
        if ((dir < 0 && i == 0) || (dir > 0 && i + 1 >= K)) break;
        const std::size_t j = dir > 0 ? i + 1 : i - 1;
        if (known_at(j)) break;
        const auto st = step(i, dir, T);
        if (!st) break;
        T = st->first;
        T_s += st->second->d.duration_s;
        d_m += st->second->d.distance_m;
        const double sigma = link_sigmas(OP, T_s, d_m, extra_bias).second;
        if (sigma > 2.0 * min_sigma) break;
        double q = -1;
        for (int oi : epochs[static_cast<std::size_t>(kfs[j])].obs) {
          const Obs& o = obs[static_cast<std::size_t>(oi)];
          if (!tags[o.ro.id].known) q = std::max(q, o.quality);
        }
        // A keyframe whose tags are all placed but that vision could not place (one ambiguous tag)
        // is placed by dead reckoning too, after any that bring new tags.
        cands.push_back(Cand{j, T, sigma, std::max(q, 0.0)});
        i = j;
      }
    }
    if (cands.empty()) break;
    const Cand* best = nullptr;
    for (const Cand& c : cands) {
      if (!best || c.quality > best->quality || (c.quality == best->quality && c.sigma < best->sigma)) best = &c;
    }
    const int e = kfs[best->i];
    // A loop closure: the keyframe sees a placed tag that no placed keyframe near it in time has
    // seen (the chain comes back to it). The chain's pose has drifted by then, and the gate below
    // would drop the tag's observations as inconsistent: place the keyframe from vision instead
    // (the chain's pose decides the planar flip) and solve, which spreads the closure's error.
    bool closure = false;
    Pose3 T_place = best->T;
    {
      const Epoch& ep = epochs[static_cast<std::size_t>(e)];
      std::vector<detail::RigObs> ros;
      for (int oj : ep.obs) {
        const Obs& k = obs[static_cast<std::size_t>(oj)];
        const TagVar& tk = tags[k.ro.id];
        if (!tk.known) continue;
        bool recent = false;
        for (int ol : tk.obs) {
          const Epoch& el = epochs[static_cast<std::size_t>(obs[static_cast<std::size_t>(ol)].epoch)];
          if (el.known && std::abs(to_seconds(el.stamp - ep.stamp)) < OP.loop_closure_min_s) {
            recent = true;
            break;
          }
        }
        if (recent) continue;
        detail::RigObs r = k.ro;
        r.T_map_tag = pose_of(tk.q, tk.p);
        ros.push_back(r);
      }
      if (!ros.empty()) {
        detail::RigSolveOptions o = rig_options_for(ep);
        o.previous = best->T;
        o.prev_max_rotation_rad = kPi;  // the chain may have drifted far; only the flip is asked
        const detail::RigSolveResult r = detail::solve_rig_pose(ros, rec.cameras, o);
        const bool depth_ok =
            !ep.depth_m || std::abs(r.T_map_rig.translation().z() +
                                    (r.T_map_rig.linear() * P.depth_sensor_in_rig_m).z() - *ep.depth_m) <
                               kInitMaxDepthError_m;
        if (r.ok && depth_ok) {
          T_place = r.T_map_rig;
          closure = true;
        }
      }
    }
    set_epoch(e, T_place);
    if (closure) {
      ++report.loop_closures;
    } else {
      ++report.keyframes_initialized_by_odometry;
    }
    push_epoch(e);
    run_queue();
    if (closure || ++placed_since_solve >= OP.init_solve_every) solve_placed();
  }

  // 4b. Re-placement by consensus, twice: each tag from whichever of its observations (either IPPE
  // solution) the most placed keyframes agree with, then each keyframe again from the updated tags.
  // This undoes an early placement from a misread id or a wrong flip before the gate below.
  auto place_tag_by_consensus = [&](int id) {
    TagVar& tv = tags[id];
    if (!tv.known || id == P.reference_tag_id) return;
    std::vector<Pose3> cands;
    for (int oi : tv.obs) {
      const Obs& o = obs[static_cast<std::size_t>(oi)];
      const Epoch& ep = epochs[static_cast<std::size_t>(o.epoch)];
      if (!ep.known) continue;
      const Pose3 T_map_cam = pose_of(ep.x) * T_rig_cam[static_cast<std::size_t>(o.ro.camera)];
      for (int s2 = 0; s2 < o.ro.cand.count; ++s2) cands.push_back(T_map_cam * o.ro.cand.T_cam_tag[s2]);
    }
    int best_support = -1;
    double best_err = 0;
    Pose3 best = pose_of(tv.q, tv.p);
    cands.push_back(best);
    for (const Pose3& T : cands) {
      int support = 0;
      double err = 0;
      for (int oi : tv.obs) {
        const Obs& o = obs[static_cast<std::size_t>(oi)];
        const Epoch& ep = epochs[static_cast<std::size_t>(o.epoch)];
        if (!ep.known) continue;
        const double e = obs_rms(o, pose_of(ep.x), T);
        if (e < P.init_reject_px) ++support;
        err += std::min(e, P.init_reject_px);
      }
      if (support > best_support || (support == best_support && err < best_err)) {
        best_support = support;
        best_err = err;
        best = T;
      }
    }
    set_tag(id, best);
  };
  for (int pass = 0; pass < 3; ++pass) {
    for (auto& [id, tv] : tags) place_tag_by_consensus(id);
    for (int e : kfs) {
      Epoch& ep = epochs[static_cast<std::size_t>(e)];
      if (!ep.known || e == anchor_epoch) continue;
      std::vector<detail::RigObs> ros;
      for (int oj : ep.obs) {
        const Obs& k = obs[static_cast<std::size_t>(oj)];
        const TagVar& tk = tags[k.ro.id];
        if (!tk.known) continue;
        detail::RigObs r = k.ro;
        r.T_map_tag = pose_of(tk.q, tk.p);
        ros.push_back(r);
      }
      if (dr && ros.size() < 2) continue;  // as above: the chain holds it
      detail::RigSolveOptions o = rig_options_for(ep);
      o.previous = pose_of(ep.x);
      const detail::RigSolveResult r = detail::solve_rig_pose(ros, rec.cameras, o);
      const bool depth_ok =
          !ep.depth_m || std::abs(r.T_map_rig.translation().z() + (r.T_map_rig.linear() * P.depth_sensor_in_rig_m).z() -
                                  *ep.depth_m) < kInitMaxDepthError_m;
      if (r.ok && depth_ok) {
        const auto q = detail::to_qstore(r.T_map_rig.linear());
        std::copy(q.begin(), q.end(), ep.x.begin());
        for (int i = 0; i < 3; ++i) ep.x[4 + static_cast<std::size_t>(i)] = r.T_map_rig.translation()[i];
      }
    }
  }

  // 5. Consistency gate before the graph.
  for (int e : kfs) {
    Epoch& ep = epochs[static_cast<std::size_t>(e)];
    for (int oi : ep.obs) {
      Obs& o = obs[static_cast<std::size_t>(oi)];
      const TagVar& tv = tags[o.ro.id];
      if (!ep.known || !tv.known) {
        o.keep = false;
        continue;
      }
      if (!(obs_rms(o, pose_of(ep.x), pose_of(tv.q, tv.p)) < P.init_reject_px)) {
        o.keep = false;
        ++report.observations_rejected_init;
      }
    }
  }
  for (auto& [id, tv] : tags) {
    if (!tv.known) ++report.tags_unreached;
  }

  // 6-7. Batch solve, gate, solve again (relinearising the odometry at the solved bias).
  std::unique_ptr<ceres::Problem> problem;
  std::vector<ceres::ResidualBlockId> odometry_blocks;
  // The initialisation chained on links corrected to first order: integrate them again at its bias.
  if (dr) {
    for (int k = 0; k < nseg; ++k) b_lin[static_cast<std::size_t>(k)] = bias_of(k);
    link_cache.clear();
  }
  // At most 3 solves for the post-solve gate (as without odometry), plus the relinearisations.
  for (int gate_solves = 0;;) {
    ++gate_solves;
    const GraphSolve gs = solve_graph([](const Obs& o) { return o.keep; }, P.max_iterations, &problem, &odometry_blocks);
    report.solver_iterations += static_cast<int>(gs.summary.iterations.size());
    report.final_cost = gs.summary.final_cost;
    report.summary = gs.summary.BriefReport();
    report.observations_used = gs.used;
    report.depth_priors = gs.depth_priors;
    report.gravity_priors = gs.gravity_priors;
    report.net_priors = gs.net_priors;
    report.odometry_links = gs.odometry_links;

    int dropped = 0;
    for (int e : kfs) {
      for (int oi : epochs[static_cast<std::size_t>(e)].obs) {
        Obs& o = obs[static_cast<std::size_t>(oi)];
        if (o.keep && !(residual_rms_px(o) < P.reject_px)) {
          o.keep = false;
          ++dropped;
        }
      }
    }
    report.observations_rejected_solve += dropped;
    // The links are first order in the bias about b_lin: integrate them again while it moves.
    bool relinearize = false;
    if (gs.odometry_links > 0 && report.relinearizations < OP.max_relinearizations) {
      double moved = 0;
      for (int k = 0; k < nseg; ++k) moved = std::max(moved, (bias_of(k) - b_lin[static_cast<std::size_t>(k)]).norm());
      if (moved > OP.relinearize_bias_rad_s) {
        for (int k = 0; k < nseg; ++k) b_lin[static_cast<std::size_t>(k)] = bias_of(k);
        link_cache.clear();
        ++report.relinearizations;
        relinearize = true;
      }
    }
    if (!(dropped > 0 && gate_solves < 3) && !relinearize) break;
  }
  // Consistency of the odometry with the tags: whitened residual RMS per component.
  if (!odometry_blocks.empty()) {
    ceres::Problem::EvaluateOptions eo;
    eo.residual_blocks = odometry_blocks;
    eo.apply_loss_function = false;
    std::vector<double> res;
    double cost = 0;
    problem->Evaluate(eo, &cost, &res, nullptr, nullptr);
    double sq = 0;
    for (double r : res) sq += r * r;
    report.odometry_residual_rms = res.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(res.size()));
  }

  // 8. Map, covariance, report.
  TagMap map;
  map.bodies.push_back(MapBody{"map", true, {}});
  std::map<int, std::pair<double, int>> rms;  // id -> (sum sq, corners)
  for (int e : kfs) {
    for (int oi : epochs[static_cast<std::size_t>(e)].obs) {
      const Obs& o = obs[static_cast<std::size_t>(oi)];
      if (!o.keep) continue;
      const double r = residual_rms_px(o);
      rms[o.ro.id].first += r * r * 4;
      rms[o.ro.id].second += 4;
    }
  }
  std::unique_ptr<ceres::Covariance> cov;
  std::set<int> cov_ok;
  if (P.compute_covariance) {
    ceres::Covariance::Options copt;
    copt.num_threads = P.num_threads;
    copt.apply_loss_function = true;
    cov = std::make_unique<ceres::Covariance>(copt);
    std::vector<std::pair<const double*, const double*>> blocks;
    for (const auto& [id, r] : rms) {
      if (id == P.reference_tag_id) continue;
      blocks.emplace_back(tags[id].q.data(), tags[id].q.data());
      blocks.emplace_back(tags[id].p.data(), tags[id].p.data());
    }
    if (!blocks.empty() && cov->Compute(blocks, problem.get())) {
      for (const auto& [id, r] : rms) cov_ok.insert(id);
    }
  }
  double total_sq = 0;
  int total_n = 0;
  for (const auto& [id, tv] : tags) {
    TagReport tr;
    tr.id = id;
    tr.observations_seen = tv.seen;
    const auto it = rms.find(id);
    if (it != rms.end()) {
      tr.observations_used = it->second.second / 4;
      tr.reprojection_rms_px = std::sqrt(it->second.first / it->second.second);
      total_sq += it->second.first;
      total_n += it->second.second;
      MapTag mt;
      mt.id = id;
      mt.size_m = tv.size_m;
      mt.T_map_tag = pose_of(tv.q, tv.p);
      mt.observations = tr.observations_used;
      mt.reprojection_rms_px = tr.reprojection_rms_px;
      if (id == P.reference_tag_id) {
        mt.rotation_sigma_rad.setZero();
        mt.position_sigma_m.setZero();
      } else if (cov_ok.count(id)) {
        Eigen::Matrix<double, 3, 3, Eigen::RowMajor> cq, cp;
        cov->GetCovarianceBlockInTangentSpace(tv.q.data(), tv.q.data(), cq.data());
        cov->GetCovarianceBlockInTangentSpace(tv.p.data(), tv.p.data(), cp.data());
        mt.rotation_sigma_rad = cq.diagonal().cwiseMax(0.0).cwiseSqrt();
        mt.position_sigma_m = cp.diagonal().cwiseMax(0.0).cwiseSqrt();
      }
      map.bodies.front().tags.push_back(mt);
    }
    report.tags.push_back(tr);
  }
  report.reprojection_rms_px = total_n ? std::sqrt(total_sq / total_n) : 0.0;
  for (std::size_t c = 0; c < ncam; ++c) report.camera_extrinsics.push_back(pose_of(cam_q[c], cam_p[c]));
  if (report.odometry_links > 0) {
    // Time-weighted mean over the segments (all of equal length).
    report.gyro_bias_rad_s.setZero();
    for (int k = 0; k < nseg; ++k) {
      report.gyro_bias_rad_s += bias_of(k) / nseg;
      report.gyro_bias_segments.emplace_back(seg_t0 + from_seconds(k * seg_len_s), bias_of(k));
    }
  }
  for (int e : kfs) {
    const Epoch& ep = epochs[static_cast<std::size_t>(e)];
    if (ep.known) report.keyframe_poses.emplace_back(ep.stamp, pose_of(ep.x));
  }
  if (report_out) *report_out = std::move(report);
  return map;
}

}  // namespace netpen::mapping
