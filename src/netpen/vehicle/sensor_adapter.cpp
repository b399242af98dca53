#include "netpen/vehicle/sensor_adapter.hpp"

#include <cmath>

namespace netpen::vehicle {

namespace {
constexpr double kG0 = 9.80665;  // the standard gravity ArduPilot's mG are counted in
}

SensorAdapter::SensorAdapter(const DepthParams& depth, const SensorLimits& limits)
    : depth_params_(depth), limits_(limits) {
  calibrated_ = !depth.calibrate_surface;
  surface_hpa_ = depth.surface_pressure_hpa;
}

std::optional<Time> SensorAdapter::stamp(std::int64_t vehicle_ns, std::int64_t* last_vehicle_ns, SensorCounters* c,
                                         const ClockSync& clock, Time now) const {
  if (!clock.synced()) {
    ++c->pre_sync;
    return std::nullopt;
  }
  if (vehicle_ns <= *last_vehicle_ns) {
    ++c->out_of_order;
    return std::nullopt;
  }
  const Time t = clock.to_companion(vehicle_ns);
  if (t > now + from_seconds(limits_.max_future_s)) {
    ++c->future;
    return std::nullopt;
  }
  return t;
}

std::optional<ImuSample> SensorAdapter::imu_from(double ax, double ay, double az, double gx, double gy, double gz,
                                                 std::int64_t vehicle_ns, const ClockSync& clock, Time now) {
  ImuSample s;
  s.accel_m_s2 = Eigen::Vector3d(ax, ay, az) * (1e-3 * kG0);
  s.gyro_rad_s = Eigen::Vector3d(gx, gy, gz) * 1e-3;
  // int16 fields are always finite; the check guards a future float source and costs nothing.
  if (!s.accel_m_s2.allFinite() || !s.gyro_rad_s.allFinite()) {
    ++imu_.non_finite;
    return std::nullopt;
  }
  if (s.accel_m_s2.cwiseAbs().maxCoeff() > limits_.max_accel_m_s2 || s.gyro_rad_s.cwiseAbs().maxCoeff() > limits_.max_gyro_rad_s) {
    ++imu_.out_of_range;
    return std::nullopt;
  }
  const auto t = stamp(vehicle_ns, &last_imu_ns_, &imu_, clock, now);
  if (!t) return std::nullopt;
  last_imu_ns_ = vehicle_ns;
  s.stamp = *t;
  ++imu_.accepted;
  return s;
}

std::optional<ImuSample> SensorAdapter::imu(const mavlink::ScaledImu2& m, const ClockSync& clock, Time now) {
  return imu_from(m.xacc, m.yacc, m.zacc, m.xgyro, m.ygyro, m.zgyro, static_cast<std::int64_t>(m.time_boot_ms) * 1'000'000,
                  clock, now);
}

std::optional<ImuSample> SensorAdapter::imu(const mavlink::RawImu& m, const ClockSync& clock, Time now) {
  return imu_from(m.xacc, m.yacc, m.zacc, m.xgyro, m.ygyro, m.zgyro, static_cast<std::int64_t>(m.time_usec) * 1'000, clock,
                  now);
}

std::optional<DepthSample> SensorAdapter::depth(const mavlink::ScaledPressure2& m, const ClockSync& clock, Time now) {
  const double p = m.press_abs;
  if (!std::isfinite(p)) {
    ++depth_.non_finite;
    return std::nullopt;
  }
  if (p < limits_.min_pressure_hpa || p > limits_.max_pressure_hpa) {
    ++depth_.out_of_range;
    return std::nullopt;
  }
  const std::int64_t vns = static_cast<std::int64_t>(m.time_boot_ms) * 1'000'000;
  const auto t = stamp(vns, &last_depth_ns_, &depth_, clock, now);
  if (!t) return std::nullopt;
  last_depth_ns_ = vns;
  if (!calibrated_) {
    ++depth_.calibrating;
    calib_sum_ += p;
    ++calib_n_;
    if (calib_n_ >= depth_params_.calibration_samples) {
      surface_hpa_ = calib_sum_ / calib_n_;
      calibrated_ = true;
    }
    return std::nullopt;
  }
  DepthSample d;
  d.stamp = *t;
  d.depth_m = (p - surface_hpa_) * 100.0 / (depth_params_.water_density_kg_m3 * depth_params_.gravity_m_s2);
  ++depth_.accepted;
  return d;
}

std::optional<AttitudeSample> SensorAdapter::attitude(const mavlink::Attitude& m, const ClockSync& clock, Time now) {
  if (!std::isfinite(m.roll) || !std::isfinite(m.pitch) || !std::isfinite(m.yaw)) {
    ++attitude_.non_finite;
    return std::nullopt;
  }
  const double lim = 3.2;  // the message's range is [-pi, pi]
  if (std::abs(m.roll) > lim || std::abs(m.pitch) > lim || std::abs(m.yaw) > lim) {
    ++attitude_.out_of_range;
    return std::nullopt;
  }
  const std::int64_t vns = static_cast<std::int64_t>(m.time_boot_ms) * 1'000'000;
  const auto t = stamp(vns, &last_attitude_ns_, &attitude_, clock, now);
  if (!t) return std::nullopt;
  last_attitude_ns_ = vns;
  ++attitude_.accepted;
  last_attitude_ = AttitudeSample{*t, m.roll, m.pitch, m.yaw};
  return last_attitude_;
}

}  // namespace netpen::vehicle
