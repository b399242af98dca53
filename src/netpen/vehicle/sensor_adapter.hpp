#pragma once
// vehicle::SensorAdapter: ArduSub's sensor messages -> the onboard stack's sensor messages.
//   SCALED_IMU2 (or RAW_IMU, which ArduPilot fills with the same units): accelerations in mG and
//     rates in mrad/s, in the autopilot's body frame (FRD, board orientation applied) ->
//     ImuSample{accel = mG * 1e-3 * g0, gyro = mrad/s * 1e-3}. The installation's `imu` mount says
//     where that frame sits on the body (identity on a standard BlueROV2).
//   SCALED_PRESSURE2 (the Bar30 on I2C bus 2): press_abs in hPa ->
//     DepthSample{depth = (p - p_surface) / (rho g)}, positive down; p_surface configured, or the mean
//     of the first calibration_samples accepted readings (the vehicle must be at the surface then).
//   ATTITUDE: kept as the latest (logged; the EKF estimates its own attitude).
// Stamps: the message's time_boot_ms / time_usec through ClockSync onto the companion clock.
// Rejected and counted by cause, never passed on: before the clock is synced; non-finite values;
// out of the configured range; a boot time not after the previous one of that sensor
// (out of order or repeated); stamped later than now + max_future_s. The pressure samples used to
// calibrate the surface give no depth.
#include <cstdint>
#include <optional>

#include "netpen/core/msgs.hpp"
#include "netpen/mavlink/messages.hpp"
#include "netpen/vehicle/clock_sync.hpp"
#include "netpen/vehicle/link_config.hpp"

namespace netpen::vehicle {

struct SensorCounters {
  std::uint64_t accepted = 0;
  std::uint64_t pre_sync = 0;
  std::uint64_t non_finite = 0;
  std::uint64_t out_of_range = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t future = 0;
  std::uint64_t calibrating = 0;  // pressure readings spent on the surface calibration (not rejected, no depth)
  std::uint64_t rejected() const { return pre_sync + non_finite + out_of_range + out_of_order + future; }
};

struct AttitudeSample {
  Time stamp = 0;
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
};

class SensorAdapter {
 public:
  SensorAdapter(const DepthParams& depth, const SensorLimits& limits);

  std::optional<ImuSample> imu(const mavlink::ScaledImu2& m, const ClockSync& clock, Time now);
  std::optional<ImuSample> imu(const mavlink::RawImu& m, const ClockSync& clock, Time now);
  std::optional<DepthSample> depth(const mavlink::ScaledPressure2& m, const ClockSync& clock, Time now);
  std::optional<AttitudeSample> attitude(const mavlink::Attitude& m, const ClockSync& clock, Time now);

  const SensorCounters& imu_counters() const { return imu_; }
  const SensorCounters& depth_counters() const { return depth_; }
  const SensorCounters& attitude_counters() const { return attitude_; }
  bool surface_calibrated() const { return calibrated_; }
  double surface_pressure_hpa() const { return surface_hpa_; }
  int calibration_samples_used() const { return calib_n_; }
  const std::optional<AttitudeSample>& last_attitude() const { return last_attitude_; }

 private:
  // Checks sync, order and the future bound; returns the companion stamp or nullopt (counted).
  std::optional<Time> stamp(std::int64_t vehicle_ns, std::int64_t* last_vehicle_ns, SensorCounters* c,
                            const ClockSync& clock, Time now) const;
  std::optional<ImuSample> imu_from(double ax_mg, double ay_mg, double az_mg, double gx, double gy, double gz,
                                    std::int64_t vehicle_ns, const ClockSync& clock, Time now);

  DepthParams depth_params_;
  SensorLimits limits_;
  SensorCounters imu_, depth_, attitude_;
  std::int64_t last_imu_ns_ = -1, last_depth_ns_ = -1, last_attitude_ns_ = -1;
  bool calibrated_ = false;
  double surface_hpa_ = 0.0;
  double calib_sum_ = 0.0;
  int calib_n_ = 0;
  std::optional<AttitudeSample> last_attitude_;
};

}  // namespace netpen::vehicle
