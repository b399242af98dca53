#pragma once
// vehicle::LinkConfig: what `netpen vehicle` believes about the autopilot it flies through, and how
// it talks to it. One `vehicle_link:` file (config/vehicle_links/NAME.yaml), named by the onboard
// profile's `vehicle_link:` key (onboard/profile.hpp reads only the path) or by `--link FILE`;
// docs/vehicle.md documents every key. Loaded here, in the vehicle module, so that the onboard stack
// knows nothing of MAVLink.
//
// The `firmware:` section is a BELIEF about ArduSub's MANUAL-mode chain (ArduSub/joystick.cpp,
// mode_manual.cpp, AP_Motors6DOF.cpp), used to invert it (wrench_mapper.hpp):
//   MANUAL_CONTROL x, y, r in [-1000, 1000], z in [0, 1000] (500 neutral)
//   -> RC inputs normalised to [-1, 1]: forward = gain x / 1000, lateral = gain y / 1000,
//      throttle = gain throttle_gain (z - 500) / 500, yaw = gain r / 1000 (x yaw_scale in the mixer)
//   -> motor i: out_i = clamp(direction_i (yaw_i yaw + throttle_i throttle + forward_i fwd_i + lateral_i lateral), -1, 1)
//      (fwd_i: the forward input limited to +-max(0, 1 - fv_coupling_k |throttle|) on the motors whose
//      forward_coupling_direction has the forward demand's sign: MOT_FV_CPLNG_K on the "rear" pair)
//   -> PWM_i = pwm.neutral_us + pwm.half_range_us out_i, clamped to [pwm.min_us, pwm.max_us]
//   -> thrust through the onboard profile's nominal T200 curve (model::T200) and geometry.
// RC_CHANNELS_OVERRIDE skips the joystick gain: channel = neutral + half_range * input.
//
// Throws io::ConfigError "file:line: key: what is wrong" on any invalid, missing or unknown key.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "netpen/core/msgs.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::vehicle {

enum class ControlMode { kWrench, kRcOverride };
enum class ImuMessage { kScaledImu2, kRawImu };
enum class HoldAction { kNeutral, kAltHold };        // Hold: neutral sticks, and optionally ArduSub ALT_HOLD
enum class SurfaceAction { kSurfaceMode, kHeave };   // Surface: ArduSub SURFACE mode, or upward heave in MANUAL
enum class AbortDisarm { kAfterAscent, kImmediately };

// One motor of the believed mixer (ArduSub add_motor_raw_6dof factors, MOT_n_DIRECTION).
struct MotorFactors {
  double yaw = 0.0, throttle = 0.0, forward = 0.0, lateral = 0.0;
  double direction = 1.0;  // +1 normal, -1 reversed
  // ArduSub's forward/vertical decoupling limits the forward input on this motor when the forward
  // demand has this sign (+1 / -1; 0 = never): {-1,-1,+1,+1,0,0} for the vectored frame.
  int forward_coupling_direction = 0;
};

struct FirmwareBelief {
  std::array<MotorFactors, kThrusterCount> motors{};
  double joystick_gain = 0.5;         // JS_GAIN_DEFAULT (the pilot gain the vehicle boots with)
  double throttle_gain = 1.0;         // JS_THR_GAIN
  double yaw_scale = 1.0;             // ACRO_YAW_P / its default: MANUAL scales the yaw input by it
  double fv_coupling_k = 1.0;         // MOT_FV_CPLNG_K
  double pwm_neutral_us = 1500.0;     // ESC neutral and RC trim
  double pwm_half_range_us = 400.0;   // PWM = neutral + half_range * out
  double pwm_min_us = 1100.0, pwm_max_us = 1900.0;

  // The ArduSub SUB_FRAME_VECTORED mixer (the BlueROV2 standard frame).
  static FirmwareBelief ardusub_vectored();
};

// Stream rates requested with MAV_CMD_SET_MESSAGE_INTERVAL (Hz; 0 = leave the vehicle's rate alone).
struct StreamRates {
  double imu_hz = 50.0, pressure_hz = 20.0, attitude_hz = 20.0, sys_status_hz = 2.0, servo_output_hz = 10.0,
         system_time_hz = 1.0;
};

struct FailsafeTimings {
  double heartbeat_timeout_s = 3.0;  // no vehicle heartbeat (or no GCS heartbeat sent) for this long -> Hold
  double hold_s = 5.0;               // Hold, then Surface
  double surface_s = 30.0;           // Surface, then stop commanding
  double camera_timeout_s = 2.0;     // no camera frame for this long: counted, logged (the FSM holds on loc_lost)
  HoldAction hold_action = HoldAction::kAltHold;
  SurfaceAction surface_action = SurfaceAction::kSurfaceMode;
  double surface_heave = 0.3;        // kHeave: the upward throttle input, (0, 1]
  AbortDisarm abort_disarm = AbortDisarm::kAfterAscent;
};

struct CommandTimings {
  double timeout_s = 1.0;  // wait for COMMAND_ACK this long per attempt
  int retries = 3;         // resends after the first attempt (confirmation 1, 2, ...)
};

struct TimesyncParams {
  double period_s = 1.0;        // one TIMESYNC request per period
  double startup_period_s = 0.1;  // faster until the first answer
  double window_s = 20.0;       // offset = the smallest-RTT answer of this window
  double max_rtt_s = 0.5;       // answers with a longer round trip are discarded (counted)
};

struct DepthParams {
  double water_density_kg_m3 = 997.0;
  double gravity_m_s2 = 9.80665;
  bool calibrate_surface = false;      // surface pressure = the mean of the first calibration_samples
  double surface_pressure_hpa = 1013.25;
  int calibration_samples = 20;
};

struct SensorLimits {
  double max_accel_m_s2 = 160.0;   // 16 g: the ICM-20602's range
  double max_gyro_rad_s = 35.0;    // 2000 deg/s
  double min_pressure_hpa = 300.0, max_pressure_hpa = 40000.0;  // the Bar30's range is 0..30 bar
  double max_future_s = 0.1;       // a sample stamped later than now + this (after the clock map) is rejected
};

struct LinkConfig {
  std::filesystem::path path;
  ControlMode control_mode = ControlMode::kWrench;
  FirmwareBelief firmware = FirmwareBelief::ardusub_vectored();
  std::uint8_t vehicle_sysid = 1, vehicle_compid = 1;  // the autopilot
  std::uint8_t gcs_sysid = 255, gcs_compid = 190;      // netpen (ArduSub accepts MANUAL_CONTROL from SYSID_MYGCS)
  double command_rate_hz = 50.0;   // MANUAL_CONTROL / RC_CHANNELS_OVERRIDE at most this often
  ImuMessage imu_message = ImuMessage::kScaledImu2;
  StreamRates streams;
  FailsafeTimings failsafe;
  CommandTimings commands;
  TimesyncParams timesync;
  double camera_latency_s = 0.08;  // capture = arrival - latency when the stream gives no time
  DepthParams depth;
  SensorLimits limits;
};

LinkConfig parse_link_config(const io::YamlNode& root, const std::filesystem::path& path);
LinkConfig load_link_config(const std::filesystem::path& path);

const char* to_string(ControlMode mode);

}  // namespace netpen::vehicle
