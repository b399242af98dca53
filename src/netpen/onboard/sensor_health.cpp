#include "netpen/onboard/sensor_health.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "netpen/io/yaml_node.hpp"

namespace netpen::onboard {

HealthParams parse_health_params(const io::YamlNode& node) {
  HealthParams p;
  p.imu_timeout_s = node.get_double("imu_timeout_s", p.imu_timeout_s, io::Range::closed(0.0, 60.0));
  p.reject_frozen_frames = node.get_bool("reject_frozen_frames", p.reject_frozen_frames);
  p.depth_stuck_samples = node.get_int("depth_stuck_samples", p.depth_stuck_samples, io::Range::closed(0, 1e6));
  if (p.depth_stuck_samples == 1) node.fail("depth_stuck_samples", "must be 0 (off) or at least 2");
  p.depth_stuck_min_vertical_speed_m_s = node.get_double(
      "depth_stuck_min_vertical_speed_m_s", p.depth_stuck_min_vertical_speed_m_s, io::Range::closed(0.0, 10.0));
  if (const auto t = node.find("thrusters")) {
    ThrusterHealthParams& q = p.thrusters;
    q.enabled = t->get_bool("enabled", q.enabled);
    q.rpm_at_max_thrust = t->get_double("rpm_at_max_thrust", q.rpm_at_max_thrust, io::Range{0.0, 1e5, true, false});
    q.window_s = t->get_double("window_s", q.window_s, io::Range{0.0, 60.0, true, false});
    q.min_expected_rpm = t->get_double("min_expected_rpm", q.min_expected_rpm, io::Range::positive());
    q.failed_ratio = t->get_double("failed_ratio", q.failed_ratio, io::Range{0.0, 1.0, true, true});
    q.confirm_windows = t->get_int("confirm_windows", q.confirm_windows, io::Range::closed(1, 1000));
    q.reallocate = t->get_bool("reallocate", q.reallocate);
    t->expect_done();
  }
  node.expect_done();
  return p;
}

void validate(const HealthParams& p) {
  const auto bad = [](const char* what) { throw std::invalid_argument(std::string("HealthParams: ") + what); };
  if (!(p.imu_timeout_s >= 0.0) || !std::isfinite(p.imu_timeout_s)) bad("imu_timeout_s must be finite and >= 0");
  if (p.depth_stuck_samples < 0 || p.depth_stuck_samples == 1) bad("depth_stuck_samples must be 0 or >= 2");
  if (!(p.depth_stuck_min_vertical_speed_m_s >= 0.0)) bad("depth_stuck_min_vertical_speed_m_s must be >= 0");
  const ThrusterHealthParams& t = p.thrusters;
  if (!(t.rpm_at_max_thrust > 0.0) || !(t.window_s > 0.0) || !(t.min_expected_rpm > 0.0) ||
      !(t.failed_ratio > 0.0 && t.failed_ratio < 1.0) || t.confirm_windows < 1) {
    bad("thrusters: rpm_at_max_thrust, window_s, min_expected_rpm > 0, failed_ratio in (0, 1), confirm_windows >= 1");
  }
}

double rpm_for_thrust(double thrust_N, const model::T200& t200, double rpm_at_max_thrust) {
  const double f_max = thrust_N >= 0.0 ? t200.max_forward_thrust_N() : -t200.max_reverse_thrust_N();
  if (!(f_max > 0.0)) return 0.0;
  return std::copysign(rpm_at_max_thrust * std::sqrt(std::abs(thrust_N) / f_max), thrust_N);
}

// ---- ThrusterHealthMonitor ---------------------------------------------------------------------

ThrusterHealthMonitor::ThrusterHealthMonitor(const ThrusterHealthParams& params, const model::T200Params& t200)
    : params_(params), t200_(t200) {
  last_ratio_.fill(std::nan(""));
}

void ThrusterHealthMonitor::advance(Time t) {
  if (filter_stamp_ >= 0 && t > filter_stamp_) {
    const double tau = t200_.params().time_constant_s;
    const double a = tau > 0.0 ? 1.0 - std::exp(-to_seconds(t - filter_stamp_) / tau) : 1.0;
    for (std::size_t i = 0; i < commands_.size(); ++i) {
      const double c = std::isfinite(commands_[i]) ? commands_[i] : 0.0;
      expected_thrust_N_[i] += a * (t200_.thrust_from_command_N(c) - expected_thrust_N_[i]);
    }
  }
  if (t > filter_stamp_) filter_stamp_ = t;
}

void ThrusterHealthMonitor::set_commands(Time stamp, const ThrusterCommands& commands) {
  advance(stamp);
  commands_ = commands;
}

void ThrusterHealthMonitor::mark_failed(int index) {
  if (index < 0 || index >= kThrusterCount) throw std::out_of_range("ThrusterHealthMonitor::mark_failed: no thruster " + std::to_string(index + 1));
  failed_[static_cast<std::size_t>(index)] = true;
}

std::vector<int> ThrusterHealthMonitor::add_telemetry(const EscTelemetry& m) {
  std::vector<int> newly;
  if (!params_.enabled) return newly;
  bool finite = true;
  for (double r : m.rpm) finite = finite && std::isfinite(r);
  if (!finite || m.stamp < last_stamp_) {
    ++rejected_;
    return newly;
  }
  ++samples_;
  last_stamp_ = m.stamp;
  advance(m.stamp);
  if (window_start_ < 0) window_start_ = m.stamp;
  for (std::size_t i = 0; i < m.rpm.size(); ++i) {
    sum_expected_[i] += std::abs(rpm_for_thrust(expected_thrust_N_[i], t200_, params_.rpm_at_max_thrust));
    sum_measured_[i] += std::abs(m.rpm[i]);
  }
  ++window_count_;
  if (to_seconds(m.stamp - window_start_) + 1e-9 < params_.window_s) return newly;
  // Judge the window: only thrusters asked to spin fast enough for the comparison to mean something.
  for (std::size_t i = 0; i < sum_expected_.size(); ++i) {
    const double expected = sum_expected_[i] / window_count_;
    const double measured = sum_measured_[i] / window_count_;
    if (expected >= params_.min_expected_rpm) {
      last_ratio_[i] = measured / expected;
      strikes_[i] = last_ratio_[i] < params_.failed_ratio ? strikes_[i] + 1 : 0;
      if (!failed_[i] && strikes_[i] >= params_.confirm_windows) {
        failed_[i] = true;
        newly.push_back(static_cast<int>(i));
      }
    } else {
      last_ratio_[i] = std::nan("");  // not judged; strikes neither added nor cleared
    }
    sum_expected_[i] = sum_measured_[i] = 0.0;
  }
  window_count_ = 0;
  window_start_ = m.stamp;
  return newly;
}

// ---- DepthStuckDetector ------------------------------------------------------------------------

bool DepthStuckDetector::stuck(const DepthSample& m, double estimated_vz_m_s) {
  if (samples_ <= 0) return false;
  if (have_ && std::memcmp(&m.depth_m, &last_, sizeof(double)) == 0) {
    ++run_;
  } else {
    run_ = 1;
    max_speed_ = 0.0;
  }
  have_ = true;
  last_ = m.depth_m;
  if (std::isfinite(estimated_vz_m_s)) max_speed_ = std::max(max_speed_, std::abs(estimated_vz_m_s));
  return run_ >= samples_ && max_speed_ >= min_speed_;
}

// ---- FrameFreezeDetector -----------------------------------------------------------------------

std::uint64_t image_hash(const ImageU8& image) {
  std::uint64_t h = 1469598103934665603ull;
  const std::uint8_t* p = image.pixels.data();
  const std::size_t n = image.pixels.size();
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * 1099511628211ull;
  }
  for (; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

bool FrameFreezeDetector::frozen(const ImageU8& image) {
  const std::uint64_t h = image_hash(image);
  const bool same = have_ && h == last_hash_ && image.width == last_w_ && image.height == last_h_ && !image.pixels.empty();
  have_ = true;
  last_hash_ = h;
  last_w_ = image.width;
  last_h_ = image.height;
  return same;
}

}  // namespace netpen::onboard
