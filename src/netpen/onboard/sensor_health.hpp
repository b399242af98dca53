#pragma once
// The onboard stack's own fault detection (docs/faults.md): each monitor sees only the stack's
// inputs and its own commands, never the simulator's fault schedule.
//   ThrusterHealthMonitor  commanded vs measured shaft speed (ESC telemetry) per thruster over a
//                          window: a thruster that spins far below what its command asks, window
//                          after window, is marked failed (latched), and the navigator reallocates
//   DepthStuckDetector     the same raw depth, bit for bit, for N samples in a row (while the
//                          estimate moves vertically faster than a threshold): depth is not fused
//   FrameFreezeDetector    an image identical to the previous one (a 64-bit hash of its pixels):
//                          a camera that re-sends its last frame is treated as sending none
// The IMU watchdog is a stamp comparison in the navigator (health.imu_timeout_s).
//
// `health:` section of the onboard profile (every key optional; defaults below):
//   imu_timeout_s: 0.25              IMU silent longer than this -> the FSM's localization-lost guard
//                                    (Hold, resume when it is back); 0 = off
//   reject_frozen_frames: true       FrameFreezeDetector on
//   depth_stuck_samples: 25          N identical raw depth values in a row (0.5 s at 50 Hz); 0 = off
//   depth_stuck_min_vertical_speed_m_s: 0.0   and the estimate's |v_z| at least this over the run
//                                    (set it for a quantised sensor that can repeat at rest)
//   thrusters: {enabled: true, rpm_at_max_thrust: 3500, window_s: 0.5, min_expected_rpm: 600,
//               failed_ratio: 0.3, confirm_windows: 2, reallocate: true}
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "netpen/core/msgs.hpp"
#include "netpen/core/esc_telemetry.hpp"
#include "netpen/model/t200.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::onboard {

struct ThrusterHealthParams {
  bool enabled = true;               // off: ESC telemetry is ignored
  double rpm_at_max_thrust = 3500;   // the believed shaft speed at the T200's full thrust (either side)
  double window_s = 0.5;             // telemetry is compared in windows of this length
  double min_expected_rpm = 600;     // a window is judged only if the mean |expected rpm| reaches this
  double failed_ratio = 0.3;         // mean |measured| / mean |expected| below this is a strike
  int confirm_windows = 2;           // this many strikes in a row mark the thruster failed
  bool reallocate = true;            // false: flag only, keep allocating to it (for comparisons)
};

struct HealthParams {
  double imu_timeout_s = 0.25;
  bool reject_frozen_frames = true;
  int depth_stuck_samples = 25;
  double depth_stuck_min_vertical_speed_m_s = 0.0;
  ThrusterHealthParams thrusters;
};

HealthParams parse_health_params(const io::YamlNode& node);
void validate(const HealthParams& p);  // throws std::invalid_argument

// The shaft speed a thrust needs, thrust ~ rpm^2: sign(f) rpm_max sqrt(|f| / f_max(side)).
double rpm_for_thrust(double thrust_N, const model::T200& t200, double rpm_at_max_thrust);

class ThrusterHealthMonitor {
 public:
  ThrusterHealthMonitor(const ThrusterHealthParams& params, const model::T200Params& t200);

  // The commands sent from `stamp` on (held until the next call). The expected thrust follows them
  // through the believed T200 spin-up lag (T200Params::time_constant_s), as the real rotor does,
  // so a command that chatters faster than the rotor can follow is not mistaken for a failure.
  void set_commands(Time stamp, const ThrusterCommands& commands);
  // One telemetry sample; returns the thrusters (0-based) newly marked failed by it.
  std::vector<int> add_telemetry(const EscTelemetry& m);
  // The operator's declaration (--thruster-failed N): failed from now on.
  void mark_failed(int index);

  const std::array<bool, kThrusterCount>& failed() const { return failed_; }
  std::int64_t samples() const { return samples_; }
  std::int64_t rejected() const { return rejected_; }  // non-finite or out of order
  // Last judged window's measured / expected ratio per thruster (NaN: not judged).
  const std::array<double, kThrusterCount>& last_ratio() const { return last_ratio_; }

 private:
  ThrusterHealthParams params_;
  model::T200 t200_;
  void advance(Time t);  // the expected (lagged) thrust to t

  ThrusterCommands commands_{};
  std::array<double, kThrusterCount> expected_thrust_N_{};
  Time filter_stamp_ = -1;
  std::array<bool, kThrusterCount> failed_{};
  std::array<int, kThrusterCount> strikes_{};
  std::array<double, kThrusterCount> sum_expected_{}, sum_measured_{};
  std::array<double, kThrusterCount> last_ratio_{};
  int window_count_ = 0;
  Time window_start_ = -1, last_stamp_ = -1;
  std::int64_t samples_ = 0, rejected_ = 0;
};

class DepthStuckDetector {
 public:
  DepthStuckDetector(int samples, double min_vertical_speed_m_s)
      : samples_(samples), min_speed_(min_vertical_speed_m_s) {}
  // True when this sample repeats the previous raw value for the samples-th time in a row (or
  // more) and the estimate's |v_z| reached min_vertical_speed_m_s during the run.
  bool stuck(const DepthSample& m, double estimated_vz_m_s);

 private:
  int samples_;
  double min_speed_;
  bool have_ = false;
  double last_ = 0.0;
  int run_ = 0;
  double max_speed_ = 0.0;
};

class FrameFreezeDetector {
 public:
  // True when the image's pixels hash to the previous image's (same size).
  bool frozen(const ImageU8& image);

 private:
  bool have_ = false;
  std::uint64_t last_hash_ = 0;
  int last_w_ = 0, last_h_ = 0;
};

// FNV-1a over the pixels, 8 bytes at a time.
std::uint64_t image_hash(const ImageU8& image);

}  // namespace netpen::onboard
