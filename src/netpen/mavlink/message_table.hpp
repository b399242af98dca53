#pragma once
// The messages netpen implements: one row per message, fields in XML order (minimal.xml, common.xml of
// the MAVLink definitions that ArduSub's ardupilotmega dialect includes). Sorted by id. The wire layout
// and CRC_EXTRA derive from these rows (definitions.hpp); tests/mavlink checks every row against the
// XML files and against an independent implementation.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "netpen/mavlink/definitions.hpp"

namespace netpen::mavlink {

namespace fields {
inline constexpr FieldDef kHeartbeat[] = {
    {"type", FieldType::kUint8, 0, false},
    {"autopilot", FieldType::kUint8, 0, false},
    {"base_mode", FieldType::kUint8, 0, false},
    {"custom_mode", FieldType::kUint32, 0, false},
    {"system_status", FieldType::kUint8, 0, false},
    {"mavlink_version", FieldType::kUint8MavlinkVersion, 0, false},
};
inline constexpr FieldDef kSysStatus[] = {
    {"onboard_control_sensors_present", FieldType::kUint32, 0, false},
    {"onboard_control_sensors_enabled", FieldType::kUint32, 0, false},
    {"onboard_control_sensors_health", FieldType::kUint32, 0, false},
    {"load", FieldType::kUint16, 0, false},
    {"voltage_battery", FieldType::kUint16, 0, false},
    {"current_battery", FieldType::kInt16, 0, false},
    {"battery_remaining", FieldType::kInt8, 0, false},
    {"drop_rate_comm", FieldType::kUint16, 0, false},
    {"errors_comm", FieldType::kUint16, 0, false},
    {"errors_count1", FieldType::kUint16, 0, false},
    {"errors_count2", FieldType::kUint16, 0, false},
    {"errors_count3", FieldType::kUint16, 0, false},
    {"errors_count4", FieldType::kUint16, 0, false},
    {"onboard_control_sensors_present_extended", FieldType::kUint32, 0, true},
    {"onboard_control_sensors_enabled_extended", FieldType::kUint32, 0, true},
    {"onboard_control_sensors_health_extended", FieldType::kUint32, 0, true},
};
inline constexpr FieldDef kSystemTime[] = {
    {"time_unix_usec", FieldType::kUint64, 0, false},
    {"time_boot_ms", FieldType::kUint32, 0, false},
};
inline constexpr FieldDef kRawImu[] = {
    {"time_usec", FieldType::kUint64, 0, false},
    {"xacc", FieldType::kInt16, 0, false},
    {"yacc", FieldType::kInt16, 0, false},
    {"zacc", FieldType::kInt16, 0, false},
    {"xgyro", FieldType::kInt16, 0, false},
    {"ygyro", FieldType::kInt16, 0, false},
    {"zgyro", FieldType::kInt16, 0, false},
    {"xmag", FieldType::kInt16, 0, false},
    {"ymag", FieldType::kInt16, 0, false},
    {"zmag", FieldType::kInt16, 0, false},
    {"id", FieldType::kUint8, 0, true},
    {"temperature", FieldType::kInt16, 0, true},
};
inline constexpr FieldDef kScaledPressure[] = {
    {"time_boot_ms", FieldType::kUint32, 0, false},
    {"press_abs", FieldType::kFloat, 0, false},
    {"press_diff", FieldType::kFloat, 0, false},
    {"temperature", FieldType::kInt16, 0, false},
    {"temperature_press_diff", FieldType::kInt16, 0, true},
};
inline constexpr FieldDef kAttitude[] = {
    {"time_boot_ms", FieldType::kUint32, 0, false},
    {"roll", FieldType::kFloat, 0, false},
    {"pitch", FieldType::kFloat, 0, false},
    {"yaw", FieldType::kFloat, 0, false},
    {"rollspeed", FieldType::kFloat, 0, false},
    {"pitchspeed", FieldType::kFloat, 0, false},
    {"yawspeed", FieldType::kFloat, 0, false},
};
inline constexpr FieldDef kServoOutputRaw[] = {
    {"time_usec", FieldType::kUint32, 0, false},
    {"port", FieldType::kUint8, 0, false},
    {"servo1_raw", FieldType::kUint16, 0, false},
    {"servo2_raw", FieldType::kUint16, 0, false},
    {"servo3_raw", FieldType::kUint16, 0, false},
    {"servo4_raw", FieldType::kUint16, 0, false},
    {"servo5_raw", FieldType::kUint16, 0, false},
    {"servo6_raw", FieldType::kUint16, 0, false},
    {"servo7_raw", FieldType::kUint16, 0, false},
    {"servo8_raw", FieldType::kUint16, 0, false},
    {"servo9_raw", FieldType::kUint16, 0, true},
    {"servo10_raw", FieldType::kUint16, 0, true},
    {"servo11_raw", FieldType::kUint16, 0, true},
    {"servo12_raw", FieldType::kUint16, 0, true},
    {"servo13_raw", FieldType::kUint16, 0, true},
    {"servo14_raw", FieldType::kUint16, 0, true},
    {"servo15_raw", FieldType::kUint16, 0, true},
    {"servo16_raw", FieldType::kUint16, 0, true},
};
inline constexpr FieldDef kManualControl[] = {
    {"target", FieldType::kUint8, 0, false},
    {"x", FieldType::kInt16, 0, false},
    {"y", FieldType::kInt16, 0, false},
    {"z", FieldType::kInt16, 0, false},
    {"r", FieldType::kInt16, 0, false},
    {"buttons", FieldType::kUint16, 0, false},
    {"buttons2", FieldType::kUint16, 0, true},
    {"enabled_extensions", FieldType::kUint8, 0, true},
    {"s", FieldType::kInt16, 0, true},
    {"t", FieldType::kInt16, 0, true},
    {"aux1", FieldType::kInt16, 0, true},
    {"aux2", FieldType::kInt16, 0, true},
    {"aux3", FieldType::kInt16, 0, true},
    {"aux4", FieldType::kInt16, 0, true},
    {"aux5", FieldType::kInt16, 0, true},
    {"aux6", FieldType::kInt16, 0, true},
};
inline constexpr FieldDef kRcChannelsOverride[] = {
    {"target_system", FieldType::kUint8, 0, false},
    {"target_component", FieldType::kUint8, 0, false},
    {"chan1_raw", FieldType::kUint16, 0, false},
    {"chan2_raw", FieldType::kUint16, 0, false},
    {"chan3_raw", FieldType::kUint16, 0, false},
    {"chan4_raw", FieldType::kUint16, 0, false},
    {"chan5_raw", FieldType::kUint16, 0, false},
    {"chan6_raw", FieldType::kUint16, 0, false},
    {"chan7_raw", FieldType::kUint16, 0, false},
    {"chan8_raw", FieldType::kUint16, 0, false},
    {"chan9_raw", FieldType::kUint16, 0, true},
    {"chan10_raw", FieldType::kUint16, 0, true},
    {"chan11_raw", FieldType::kUint16, 0, true},
    {"chan12_raw", FieldType::kUint16, 0, true},
    {"chan13_raw", FieldType::kUint16, 0, true},
    {"chan14_raw", FieldType::kUint16, 0, true},
    {"chan15_raw", FieldType::kUint16, 0, true},
    {"chan16_raw", FieldType::kUint16, 0, true},
    {"chan17_raw", FieldType::kUint16, 0, true},
    {"chan18_raw", FieldType::kUint16, 0, true},
};
inline constexpr FieldDef kCommandInt[] = {
    {"target_system", FieldType::kUint8, 0, false},
    {"target_component", FieldType::kUint8, 0, false},
    {"frame", FieldType::kUint8, 0, false},
    {"command", FieldType::kUint16, 0, false},
    {"current", FieldType::kUint8, 0, false},
    {"autocontinue", FieldType::kUint8, 0, false},
    {"param1", FieldType::kFloat, 0, false},
    {"param2", FieldType::kFloat, 0, false},
    {"param3", FieldType::kFloat, 0, false},
    {"param4", FieldType::kFloat, 0, false},
    {"x", FieldType::kInt32, 0, false},
    {"y", FieldType::kInt32, 0, false},
    {"z", FieldType::kFloat, 0, false},
};
inline constexpr FieldDef kCommandLong[] = {
    {"target_system", FieldType::kUint8, 0, false},
    {"target_component", FieldType::kUint8, 0, false},
    {"command", FieldType::kUint16, 0, false},
    {"confirmation", FieldType::kUint8, 0, false},
    {"param1", FieldType::kFloat, 0, false},
    {"param2", FieldType::kFloat, 0, false},
    {"param3", FieldType::kFloat, 0, false},
    {"param4", FieldType::kFloat, 0, false},
    {"param5", FieldType::kFloat, 0, false},
    {"param6", FieldType::kFloat, 0, false},
    {"param7", FieldType::kFloat, 0, false},
};
inline constexpr FieldDef kCommandAck[] = {
    {"command", FieldType::kUint16, 0, false},
    {"result", FieldType::kUint8, 0, false},
    {"progress", FieldType::kUint8, 0, true},
    {"result_param2", FieldType::kInt32, 0, true},
    {"target_system", FieldType::kUint8, 0, true},
    {"target_component", FieldType::kUint8, 0, true},
};
inline constexpr FieldDef kVisionPositionEstimate[] = {
    {"usec", FieldType::kUint64, 0, false},
    {"x", FieldType::kFloat, 0, false},
    {"y", FieldType::kFloat, 0, false},
    {"z", FieldType::kFloat, 0, false},
    {"roll", FieldType::kFloat, 0, false},
    {"pitch", FieldType::kFloat, 0, false},
    {"yaw", FieldType::kFloat, 0, false},
    {"covariance", FieldType::kFloat, 21, true},
    {"reset_counter", FieldType::kUint8, 0, true},
};
inline constexpr FieldDef kTimesync[] = {
    {"tc1", FieldType::kInt64, 0, false},
    {"ts1", FieldType::kInt64, 0, false},
    {"target_system", FieldType::kUint8, 0, true},
    {"target_component", FieldType::kUint8, 0, true},
};
inline constexpr FieldDef kScaledImu2[] = {
    {"time_boot_ms", FieldType::kUint32, 0, false},
    {"xacc", FieldType::kInt16, 0, false},
    {"yacc", FieldType::kInt16, 0, false},
    {"zacc", FieldType::kInt16, 0, false},
    {"xgyro", FieldType::kInt16, 0, false},
    {"ygyro", FieldType::kInt16, 0, false},
    {"zgyro", FieldType::kInt16, 0, false},
    {"xmag", FieldType::kInt16, 0, false},
    {"ymag", FieldType::kInt16, 0, false},
    {"zmag", FieldType::kInt16, 0, false},
    {"temperature", FieldType::kInt16, 0, true},
};
inline constexpr FieldDef kScaledPressure2[] = {
    {"time_boot_ms", FieldType::kUint32, 0, false},
    {"press_abs", FieldType::kFloat, 0, false},
    {"press_diff", FieldType::kFloat, 0, false},
    {"temperature", FieldType::kInt16, 0, false},
    {"temperature_press_diff", FieldType::kInt16, 0, true},
};
inline constexpr FieldDef kStatusText[] = {
    {"severity", FieldType::kUint8, 0, false},
    {"text", FieldType::kChar, 50, false},
    {"id", FieldType::kUint16, 0, true},
    {"chunk_seq", FieldType::kUint8, 0, true},
};
inline constexpr FieldDef kOdometry[] = {
    {"time_usec", FieldType::kUint64, 0, false},
    {"frame_id", FieldType::kUint8, 0, false},
    {"child_frame_id", FieldType::kUint8, 0, false},
    {"x", FieldType::kFloat, 0, false},
    {"y", FieldType::kFloat, 0, false},
    {"z", FieldType::kFloat, 0, false},
    {"q", FieldType::kFloat, 4, false},
    {"vx", FieldType::kFloat, 0, false},
    {"vy", FieldType::kFloat, 0, false},
    {"vz", FieldType::kFloat, 0, false},
    {"rollspeed", FieldType::kFloat, 0, false},
    {"pitchspeed", FieldType::kFloat, 0, false},
    {"yawspeed", FieldType::kFloat, 0, false},
    {"pose_covariance", FieldType::kFloat, 21, false},
    {"velocity_covariance", FieldType::kFloat, 21, false},
    {"reset_counter", FieldType::kUint8, 0, true},
    {"estimator_type", FieldType::kUint8, 0, true},
    {"quality", FieldType::kInt8, 0, true},
};
}  // namespace fields

inline constexpr MessageDef kMessages[] = {
    {0, "HEARTBEAT", 50, fields::kHeartbeat},
    {1, "SYS_STATUS", 124, fields::kSysStatus},
    {2, "SYSTEM_TIME", 137, fields::kSystemTime},
    {27, "RAW_IMU", 144, fields::kRawImu},
    {29, "SCALED_PRESSURE", 115, fields::kScaledPressure},
    {30, "ATTITUDE", 39, fields::kAttitude},
    {36, "SERVO_OUTPUT_RAW", 222, fields::kServoOutputRaw},
    {69, "MANUAL_CONTROL", 243, fields::kManualControl},
    {70, "RC_CHANNELS_OVERRIDE", 124, fields::kRcChannelsOverride},
    {75, "COMMAND_INT", 158, fields::kCommandInt},
    {76, "COMMAND_LONG", 152, fields::kCommandLong},
    {77, "COMMAND_ACK", 143, fields::kCommandAck},
    {102, "VISION_POSITION_ESTIMATE", 158, fields::kVisionPositionEstimate},
    {111, "TIMESYNC", 34, fields::kTimesync},
    {116, "SCALED_IMU2", 76, fields::kScaledImu2},
    {137, "SCALED_PRESSURE2", 195, fields::kScaledPressure2},
    {253, "STATUSTEXT", 83, fields::kStatusText},
    {331, "ODOMETRY", 91, fields::kOdometry},
};
inline constexpr std::size_t kMessageCount = std::size(kMessages);

// kLayouts[k] is the layout of kMessages[k].
inline constexpr std::array<MessageLayout, kMessageCount> kLayouts = [] {
  std::array<MessageLayout, kMessageCount> out{};
  for (std::size_t k = 0; k < kMessageCount; ++k) out[k] = compute_layout(kMessages[k]);
  return out;
}();

// The index of message `id` in kMessages, or kMessageCount if netpen does not implement it.
constexpr std::size_t message_index(std::uint32_t id) {
  std::size_t lo = 0, hi = kMessageCount;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (kMessages[mid].id < id) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return lo < kMessageCount && kMessages[lo].id == id ? lo : kMessageCount;
}

// The definition of message `id`, or nullptr.
constexpr const MessageDef* find_message(std::uint32_t id) {
  const std::size_t k = message_index(id);
  return k < kMessageCount ? &kMessages[k] : nullptr;
}
// The definition of the message called `name` (XML spelling), or nullptr.
constexpr const MessageDef* find_message(std::string_view name) {
  for (const MessageDef& m : kMessages) {
    if (m.name == name) return &m;
  }
  return nullptr;
}
// The layout of a message of the table (`def` must point into kMessages).
constexpr const MessageLayout& layout_of(const MessageDef& def) {
  return kLayouts[static_cast<std::size_t>(&def - kMessages)];
}

// The table's own consistency, checked by the compiler: sorted by id, every layout valid, and every
// published CRC_EXTRA reproduced from the fields.
static_assert([] {
  for (std::size_t k = 0; k < kMessageCount; ++k) {
    if (k > 0 && kMessages[k - 1].id >= kMessages[k].id) return false;
    if (!kLayouts[k].valid) return false;
    if (compute_crc_extra(kMessages[k]) != kMessages[k].crc_extra) return false;
  }
  return true;
}());

}  // namespace netpen::mavlink
