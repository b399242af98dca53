#pragma once
// Typed C++ structs for the messages of message_table.hpp: one plain struct per message, members named
// as the XML fields, in XML order, with the XML units in brackets ([rad], [us], [cdegC], ...). Each
// struct lists its members once in for_each_field(), which the codec walks together with the table;
// the compiler checks (bottom of this file) that every struct matches its table row: the same fields,
// names, types and array lengths. Pack and unpack them with codec.hpp.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>

#include "netpen/mavlink/message_table.hpp"

namespace netpen::mavlink {

// HEARTBEAT (#0). The heartbeat message shows that a system or component is present and responding.
struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  std::uint8_t type{};  // MAV_TYPE Vehicle or component type.
  std::uint8_t autopilot{};  // MAV_AUTOPILOT Autopilot type / class.
  std::uint8_t base_mode{};  // MAV_MODE_FLAG System mode bitmap.
  std::uint32_t custom_mode{};  // A bitfield for use for autopilot-specific flags
  std::uint8_t system_status{};  // MAV_STATE System status flag.
  std::uint8_t mavlink_version = 3;  // MAVLink version, not writable by user, gets added by protocol becau...
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("type", m.type);
    f("autopilot", m.autopilot);
    f("base_mode", m.base_mode);
    f("custom_mode", m.custom_mode);
    f("system_status", m.system_status);
    f("mavlink_version", m.mavlink_version);
  }
};

// SYS_STATUS (#1). Sensor and subsystem status information.
struct SysStatus {
  static constexpr std::uint32_t kId = 1;
  std::uint32_t onboard_control_sensors_present{};  // MAV_SYS_STATUS_SENSOR Bitmap showing which onboard c...
  std::uint32_t onboard_control_sensors_enabled{};  // MAV_SYS_STATUS_SENSOR Bitmap showing which onboard c...
  std::uint32_t onboard_control_sensors_health{};  // MAV_SYS_STATUS_SENSOR Bitmap showing which onboard co...
  std::uint16_t load{};  // [d%] Maximum usage in percent of the mainloop time.
  std::uint16_t voltage_battery{};  // [mV] Battery voltage, UINT16_MAX: Voltage not sent by autopilot.
  std::int16_t current_battery{};  // [cA] Battery current, -1: Current not sent by autopilot.
  std::int8_t battery_remaining{};  // [%] Battery energy remaining, -1: Battery remaining energy not sent...
  std::uint16_t drop_rate_comm{};  // [c%] Communication drop rate, (UART, I2C, SPI, CAN), dropped packets...
  std::uint16_t errors_comm{};  // Communication errors (UART, I2C, SPI, CAN), dropped packets on all links...
  std::uint16_t errors_count1{};  // Autopilot-specific errors
  std::uint16_t errors_count2{};  // Autopilot-specific errors
  std::uint16_t errors_count3{};  // Autopilot-specific errors
  std::uint16_t errors_count4{};  // Autopilot-specific errors
  std::uint32_t onboard_control_sensors_present_extended{};  // MAV_SYS_STATUS_SENSOR_EXTENDED (ext) Bitmap...
  std::uint32_t onboard_control_sensors_enabled_extended{};  // MAV_SYS_STATUS_SENSOR_EXTENDED (ext) Bitmap...
  std::uint32_t onboard_control_sensors_health_extended{};  // MAV_SYS_STATUS_SENSOR_EXTENDED (ext) Bitmap...
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("onboard_control_sensors_present", m.onboard_control_sensors_present);
    f("onboard_control_sensors_enabled", m.onboard_control_sensors_enabled);
    f("onboard_control_sensors_health", m.onboard_control_sensors_health);
    f("load", m.load);
    f("voltage_battery", m.voltage_battery);
    f("current_battery", m.current_battery);
    f("battery_remaining", m.battery_remaining);
    f("drop_rate_comm", m.drop_rate_comm);
    f("errors_comm", m.errors_comm);
    f("errors_count1", m.errors_count1);
    f("errors_count2", m.errors_count2);
    f("errors_count3", m.errors_count3);
    f("errors_count4", m.errors_count4);
    f("onboard_control_sensors_present_extended", m.onboard_control_sensors_present_extended);
    f("onboard_control_sensors_enabled_extended", m.onboard_control_sensors_enabled_extended);
    f("onboard_control_sensors_health_extended", m.onboard_control_sensors_health_extended);
  }
};

// SYSTEM_TIME (#2). The system time is the time of the sender's master clock.
struct SystemTime {
  static constexpr std::uint32_t kId = 2;
  std::uint64_t time_unix_usec{};  // [us] Timestamp (UNIX epoch time).
  std::uint32_t time_boot_ms{};  // [ms] Timestamp (time since system boot).
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("time_unix_usec", m.time_unix_usec);
    f("time_boot_ms", m.time_boot_ms);
  }
};

// RAW_IMU (#27). The RAW IMU readings for a 9DOF sensor, which is identified by the id (default IMU1).
struct RawImu {
  static constexpr std::uint32_t kId = 27;
  std::uint64_t time_usec{};  // [us] Timestamp (UNIX Epoch time or time since system boot).
  std::int16_t xacc{};  // X acceleration (raw)
  std::int16_t yacc{};  // Y acceleration (raw)
  std::int16_t zacc{};  // Z acceleration (raw)
  std::int16_t xgyro{};  // Angular speed around X axis (raw)
  std::int16_t ygyro{};  // Angular speed around Y axis (raw)
  std::int16_t zgyro{};  // Angular speed around Z axis (raw)
  std::int16_t xmag{};  // X Magnetic field (raw)
  std::int16_t ymag{};  // Y Magnetic field (raw)
  std::int16_t zmag{};  // Z Magnetic field (raw)
  std::uint8_t id{};  // (ext) Id.
  std::int16_t temperature{};  // [cdegC] (ext) Temperature, 0: IMU does not provide temperature values.
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("time_usec", m.time_usec);
    f("xacc", m.xacc);
    f("yacc", m.yacc);
    f("zacc", m.zacc);
    f("xgyro", m.xgyro);
    f("ygyro", m.ygyro);
    f("zgyro", m.zgyro);
    f("xmag", m.xmag);
    f("ymag", m.ymag);
    f("zmag", m.zmag);
    f("id", m.id);
    f("temperature", m.temperature);
  }
};

// SCALED_PRESSURE (#29). The pressure readings for the typical setup of one absolute and differential pres...
struct ScaledPressure {
  static constexpr std::uint32_t kId = 29;
  std::uint32_t time_boot_ms{};  // [ms] Timestamp (time since system boot).
  float press_abs{};  // [hPa] Absolute pressure
  float press_diff{};  // [hPa] Differential pressure 1
  std::int16_t temperature{};  // [cdegC] Absolute pressure temperature
  std::int16_t temperature_press_diff{};  // [cdegC] (ext) Differential pressure temperature (0, if not ava...
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("time_boot_ms", m.time_boot_ms);
    f("press_abs", m.press_abs);
    f("press_diff", m.press_diff);
    f("temperature", m.temperature);
    f("temperature_press_diff", m.temperature_press_diff);
  }
};

// ATTITUDE (#30). The attitude in the aeronautical frame (right-handed, Z-down, Y-right, X-front, ZYX, int...
struct Attitude {
  static constexpr std::uint32_t kId = 30;
  std::uint32_t time_boot_ms{};  // [ms] Timestamp (time since system boot).
  float roll{};  // [rad] Roll angle (-pi..+pi)
  float pitch{};  // [rad] Pitch angle (-pi..+pi)
  float yaw{};  // [rad] Yaw angle (-pi..+pi)
  float rollspeed{};  // [rad/s] Roll angular speed
  float pitchspeed{};  // [rad/s] Pitch angular speed
  float yawspeed{};  // [rad/s] Yaw angular speed
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("time_boot_ms", m.time_boot_ms);
    f("roll", m.roll);
    f("pitch", m.pitch);
    f("yaw", m.yaw);
    f("rollspeed", m.rollspeed);
    f("pitchspeed", m.pitchspeed);
    f("yawspeed", m.yawspeed);
  }
};

// SERVO_OUTPUT_RAW (#36). Superseded by ACTUATOR_OUTPUT_STATUS.
struct ServoOutputRaw {
  static constexpr std::uint32_t kId = 36;
  std::uint32_t time_usec{};  // [us] Timestamp (UNIX Epoch time or time since system boot).
  std::uint8_t port{};  // Servo output port (set of 8 outputs = 1 port).
  std::uint16_t servo1_raw{};  // [us] Servo output 1 value
  std::uint16_t servo2_raw{};  // [us] Servo output 2 value
  std::uint16_t servo3_raw{};  // [us] Servo output 3 value
  std::uint16_t servo4_raw{};  // [us] Servo output 4 value
  std::uint16_t servo5_raw{};  // [us] Servo output 5 value
  std::uint16_t servo6_raw{};  // [us] Servo output 6 value
  std::uint16_t servo7_raw{};  // [us] Servo output 7 value
  std::uint16_t servo8_raw{};  // [us] Servo output 8 value
  std::uint16_t servo9_raw{};  // [us] (ext) Servo output 9 value
  std::uint16_t servo10_raw{};  // [us] (ext) Servo output 10 value
  std::uint16_t servo11_raw{};  // [us] (ext) Servo output 11 value
  std::uint16_t servo12_raw{};  // [us] (ext) Servo output 12 value
  std::uint16_t servo13_raw{};  // [us] (ext) Servo output 13 value
  std::uint16_t servo14_raw{};  // [us] (ext) Servo output 14 value
  std::uint16_t servo15_raw{};  // [us] (ext) Servo output 15 value
  std::uint16_t servo16_raw{};  // [us] (ext) Servo output 16 value
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("time_usec", m.time_usec);
    f("port", m.port);
    f("servo1_raw", m.servo1_raw);
    f("servo2_raw", m.servo2_raw);
    f("servo3_raw", m.servo3_raw);
    f("servo4_raw", m.servo4_raw);
    f("servo5_raw", m.servo5_raw);
    f("servo6_raw", m.servo6_raw);
    f("servo7_raw", m.servo7_raw);
    f("servo8_raw", m.servo8_raw);
    f("servo9_raw", m.servo9_raw);
    f("servo10_raw", m.servo10_raw);
    f("servo11_raw", m.servo11_raw);
    f("servo12_raw", m.servo12_raw);
    f("servo13_raw", m.servo13_raw);
    f("servo14_raw", m.servo14_raw);
    f("servo15_raw", m.servo15_raw);
    f("servo16_raw", m.servo16_raw);
  }
};

// MANUAL_CONTROL (#69). Manual (joystick) control message.
struct ManualControl {
  static constexpr std::uint32_t kId = 69;
  std::uint8_t target{};  // The system to be controlled.
  std::int16_t x{};  // X-axis, normalized to the range [-1000,1000].
  std::int16_t y{};  // Y-axis, normalized to the range [-1000,1000].
  std::int16_t z{};  // Z-axis, normalized to the range [-1000,1000].
  std::int16_t r{};  // R-axis, normalized to the range [-1000,1000].
  std::uint16_t buttons{};  // A bitfield corresponding to the joystick buttons' 0-15 current state, 1 for...
  std::uint16_t buttons2{};  // (ext) A bitfield corresponding to the joystick buttons' 16-31 current state...
  std::uint8_t enabled_extensions{};  // (ext) Set bits to 1 to indicate which of the following extension f...
  std::int16_t s{};  // (ext) Pitch-only-axis, normalized to the range [-1000,1000].
  std::int16_t t{};  // (ext) Roll-only-axis, normalized to the range [-1000,1000].
  std::int16_t aux1{};  // (ext) Aux continuous input field 1.
  std::int16_t aux2{};  // (ext) Aux continuous input field 2.
  std::int16_t aux3{};  // (ext) Aux continuous input field 3.
  std::int16_t aux4{};  // (ext) Aux continuous input field 4.
  std::int16_t aux5{};  // (ext) Aux continuous input field 5.
  std::int16_t aux6{};  // (ext) Aux continuous input field 6.
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("target", m.target);
    f("x", m.x);
    f("y", m.y);
    f("z", m.z);
    f("r", m.r);
    f("buttons", m.buttons);
    f("buttons2", m.buttons2);
    f("enabled_extensions", m.enabled_extensions);
    f("s", m.s);
    f("t", m.t);
    f("aux1", m.aux1);
    f("aux2", m.aux2);
    f("aux3", m.aux3);
    f("aux4", m.aux4);
    f("aux5", m.aux5);
    f("aux6", m.aux6);
  }
};

// RC_CHANNELS_OVERRIDE (#70). The RAW values of the RC channels sent to the MAV to override info received...
struct RcChannelsOverride {
  static constexpr std::uint32_t kId = 70;
  std::uint8_t target_system{};  // System ID
  std::uint8_t target_component{};  // Component ID
  std::uint16_t chan1_raw{};  // [us] RC channel 1 value.
  std::uint16_t chan2_raw{};  // [us] RC channel 2 value.
  std::uint16_t chan3_raw{};  // [us] RC channel 3 value.
  std::uint16_t chan4_raw{};  // [us] RC channel 4 value.
  std::uint16_t chan5_raw{};  // [us] RC channel 5 value.
  std::uint16_t chan6_raw{};  // [us] RC channel 6 value.
  std::uint16_t chan7_raw{};  // [us] RC channel 7 value.
  std::uint16_t chan8_raw{};  // [us] RC channel 8 value.
  std::uint16_t chan9_raw{};  // [us] (ext) RC channel 9 value.
  std::uint16_t chan10_raw{};  // [us] (ext) RC channel 10 value.
  std::uint16_t chan11_raw{};  // [us] (ext) RC channel 11 value.
  std::uint16_t chan12_raw{};  // [us] (ext) RC channel 12 value.
  std::uint16_t chan13_raw{};  // [us] (ext) RC channel 13 value.
  std::uint16_t chan14_raw{};  // [us] (ext) RC channel 14 value.
  std::uint16_t chan15_raw{};  // [us] (ext) RC channel 15 value.
  std::uint16_t chan16_raw{};  // [us] (ext) RC channel 16 value.
  std::uint16_t chan17_raw{};  // [us] (ext) RC channel 17 value.
  std::uint16_t chan18_raw{};  // [us] (ext) RC channel 18 value.
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("target_system", m.target_system);
    f("target_component", m.target_component);
    f("chan1_raw", m.chan1_raw);
    f("chan2_raw", m.chan2_raw);
    f("chan3_raw", m.chan3_raw);
    f("chan4_raw", m.chan4_raw);
    f("chan5_raw", m.chan5_raw);
    f("chan6_raw", m.chan6_raw);
    f("chan7_raw", m.chan7_raw);
    f("chan8_raw", m.chan8_raw);
    f("chan9_raw", m.chan9_raw);
    f("chan10_raw", m.chan10_raw);
    f("chan11_raw", m.chan11_raw);
    f("chan12_raw", m.chan12_raw);
    f("chan13_raw", m.chan13_raw);
    f("chan14_raw", m.chan14_raw);
    f("chan15_raw", m.chan15_raw);
    f("chan16_raw", m.chan16_raw);
    f("chan17_raw", m.chan17_raw);
    f("chan18_raw", m.chan18_raw);
  }
};

// COMMAND_INT (#75). Send a command with up to seven parameters to the MAV, where params 5 and 6 are integ...
struct CommandInt {
  static constexpr std::uint32_t kId = 75;
  std::uint8_t target_system{};  // System ID
  std::uint8_t target_component{};  // Component ID
  std::uint8_t frame{};  // MAV_FRAME The coordinate system of the COMMAND.
  std::uint16_t command{};  // MAV_CMD The scheduled action for the mission item.
  std::uint8_t current{};  // Not used.
  std::uint8_t autocontinue{};  // Not used (set 0).
  float param1{};  // PARAM1, see MAV_CMD enum
  float param2{};  // PARAM2, see MAV_CMD enum
  float param3{};  // PARAM3, see MAV_CMD enum
  float param4{};  // PARAM4, see MAV_CMD enum
  std::int32_t x{};  // PARAM5 / local: x position in meters * 1e4, global: latitude in degrees * 10^7
  std::int32_t y{};  // PARAM6 / local: y position in meters * 1e4, global: longitude in degrees * 10^7
  float z{};  // PARAM7 / z position: global: altitude in meters (relative or absolute, depending on frame).
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("target_system", m.target_system);
    f("target_component", m.target_component);
    f("frame", m.frame);
    f("command", m.command);
    f("current", m.current);
    f("autocontinue", m.autocontinue);
    f("param1", m.param1);
    f("param2", m.param2);
    f("param3", m.param3);
    f("param4", m.param4);
    f("x", m.x);
    f("y", m.y);
    f("z", m.z);
  }
};

// COMMAND_LONG (#76). Send a command with up to seven parameters to the MAV.
struct CommandLong {
  static constexpr std::uint32_t kId = 76;
  std::uint8_t target_system{};  // System which should execute the command
  std::uint8_t target_component{};  // Component which should execute the command, 0 for all components
  std::uint16_t command{};  // MAV_CMD Command ID (of command to send).
  std::uint8_t confirmation{};  // 0: First transmission of this command.
  float param1{};  // Parameter 1 (for the specific command).
  float param2{};  // Parameter 2 (for the specific command).
  float param3{};  // Parameter 3 (for the specific command).
  float param4{};  // Parameter 4 (for the specific command).
  float param5{};  // Parameter 5 (for the specific command).
  float param6{};  // Parameter 6 (for the specific command).
  float param7{};  // Parameter 7 (for the specific command).
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("target_system", m.target_system);
    f("target_component", m.target_component);
    f("command", m.command);
    f("confirmation", m.confirmation);
    f("param1", m.param1);
    f("param2", m.param2);
    f("param3", m.param3);
    f("param4", m.param4);
    f("param5", m.param5);
    f("param6", m.param6);
    f("param7", m.param7);
  }
};

// COMMAND_ACK (#77). Report status of a command.
struct CommandAck {
  static constexpr std::uint32_t kId = 77;
  std::uint16_t command{};  // MAV_CMD Command ID (of acknowledged command).
  std::uint8_t result{};  // MAV_RESULT Result of command.
  std::uint8_t progress{};  // [%] (ext) The progress percentage when result is MAV_RESULT_IN_PROGRESS.
  std::int32_t result_param2{};  // (ext) Additional result information.
  std::uint8_t target_system{};  // (ext) System ID of the target recipient.
  std::uint8_t target_component{};  // (ext) Component ID of the target recipient.
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("command", m.command);
    f("result", m.result);
    f("progress", m.progress);
    f("result_param2", m.result_param2);
    f("target_system", m.target_system);
    f("target_component", m.target_component);
  }
};

// VISION_POSITION_ESTIMATE (#102). Local position/attitude estimate from a vision source.
struct VisionPositionEstimate {
  static constexpr std::uint32_t kId = 102;
  std::uint64_t usec{};  // [us] Timestamp (UNIX time or time since system boot)
  float x{};  // [m] Local X position
  float y{};  // [m] Local Y position
  float z{};  // [m] Local Z position
  float roll{};  // [rad] Roll angle
  float pitch{};  // [rad] Pitch angle
  float yaw{};  // [rad] Yaw angle
  std::array<float, 21> covariance{};  // (ext) Row-major representation of pose 6x6 cross-covariance matri...
  std::uint8_t reset_counter{};  // (ext) Estimate reset counter.
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("usec", m.usec);
    f("x", m.x);
    f("y", m.y);
    f("z", m.z);
    f("roll", m.roll);
    f("pitch", m.pitch);
    f("yaw", m.yaw);
    f("covariance", m.covariance);
    f("reset_counter", m.reset_counter);
  }
};

// TIMESYNC (#111). Time synchronization message.
struct Timesync {
  static constexpr std::uint32_t kId = 111;
  std::int64_t tc1{};  // [ns] Time sync timestamp 1.
  std::int64_t ts1{};  // [ns] Time sync timestamp 2.
  std::uint8_t target_system{};  // (ext) Target system id.
  std::uint8_t target_component{};  // (ext) Target component id.
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("tc1", m.tc1);
    f("ts1", m.ts1);
    f("target_system", m.target_system);
    f("target_component", m.target_component);
  }
};

// SCALED_IMU2 (#116). The RAW IMU readings for secondary 9DOF sensor setup.
struct ScaledImu2 {
  static constexpr std::uint32_t kId = 116;
  std::uint32_t time_boot_ms{};  // [ms] Timestamp (time since system boot).
  std::int16_t xacc{};  // [mG] X acceleration
  std::int16_t yacc{};  // [mG] Y acceleration
  std::int16_t zacc{};  // [mG] Z acceleration
  std::int16_t xgyro{};  // [mrad/s] Angular speed around X axis
  std::int16_t ygyro{};  // [mrad/s] Angular speed around Y axis
  std::int16_t zgyro{};  // [mrad/s] Angular speed around Z axis
  std::int16_t xmag{};  // [mgauss] X Magnetic field
  std::int16_t ymag{};  // [mgauss] Y Magnetic field
  std::int16_t zmag{};  // [mgauss] Z Magnetic field
  std::int16_t temperature{};  // [cdegC] (ext) Temperature, 0: IMU does not provide temperature values.
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("time_boot_ms", m.time_boot_ms);
    f("xacc", m.xacc);
    f("yacc", m.yacc);
    f("zacc", m.zacc);
    f("xgyro", m.xgyro);
    f("ygyro", m.ygyro);
    f("zgyro", m.zgyro);
    f("xmag", m.xmag);
    f("ymag", m.ymag);
    f("zmag", m.zmag);
    f("temperature", m.temperature);
  }
};

// SCALED_PRESSURE2 (#137). Barometer readings for 2nd barometer
struct ScaledPressure2 {
  static constexpr std::uint32_t kId = 137;
  std::uint32_t time_boot_ms{};  // [ms] Timestamp (time since system boot).
  float press_abs{};  // [hPa] Absolute pressure
  float press_diff{};  // [hPa] Differential pressure
  std::int16_t temperature{};  // [cdegC] Absolute pressure temperature
  std::int16_t temperature_press_diff{};  // [cdegC] (ext) Differential pressure temperature (0, if not ava...
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("time_boot_ms", m.time_boot_ms);
    f("press_abs", m.press_abs);
    f("press_diff", m.press_diff);
    f("temperature", m.temperature);
    f("temperature_press_diff", m.temperature_press_diff);
  }
};

// STATUSTEXT (#253). Status text message.
struct StatusText {
  static constexpr std::uint32_t kId = 253;
  std::uint8_t severity{};  // MAV_SEVERITY Severity of status.
  std::array<char, 50> text{};  // Status text message, without null termination character.
  std::uint16_t id{};  // (ext) Unique (opaque) identifier for this statustext message.
  std::uint8_t chunk_seq{};  // (ext) This chunk's sequence number;
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("severity", m.severity);
    f("text", m.text);
    f("id", m.id);
    f("chunk_seq", m.chunk_seq);
  }
};

// ODOMETRY (#331). Odometry message to communicate odometry information with an external interface.
struct Odometry {
  static constexpr std::uint32_t kId = 331;
  std::uint64_t time_usec{};  // [us] Timestamp (UNIX Epoch time or time since system boot).
  std::uint8_t frame_id{};  // MAV_FRAME Coordinate frame of reference for the pose data.
  std::uint8_t child_frame_id{};  // MAV_FRAME Coordinate frame of reference for the velocity in free space...
  float x{};  // [m] X Position
  float y{};  // [m] Y Position
  float z{};  // [m] Z Position
  std::array<float, 4> q{};  // Quaternion components, w, x, y, z (1 0 0 0 is the null-rotation)
  float vx{};  // [m/s] X linear speed
  float vy{};  // [m/s] Y linear speed
  float vz{};  // [m/s] Z linear speed
  float rollspeed{};  // [rad/s] Roll angular speed
  float pitchspeed{};  // [rad/s] Pitch angular speed
  float yawspeed{};  // [rad/s] Yaw angular speed
  std::array<float, 21> pose_covariance{};  // Row-major representation of a 6x6 pose cross-covariance matr...
  std::array<float, 21> velocity_covariance{};  // Row-major representation of a 6x6 velocity cross-covaria...
  std::uint8_t reset_counter{};  // (ext) Estimate reset counter.
  std::uint8_t estimator_type{};  // MAV_ESTIMATOR_TYPE (ext) Type of estimator that is providing the odome...
  std::int8_t quality{};  // [%] (ext) Optional odometry quality metric as a percentage.
  template <class Self, class F>
  static constexpr void for_each_field(Self& m, F&& f) {
    f("time_usec", m.time_usec);
    f("frame_id", m.frame_id);
    f("child_frame_id", m.child_frame_id);
    f("x", m.x);
    f("y", m.y);
    f("z", m.z);
    f("q", m.q);
    f("vx", m.vx);
    f("vy", m.vy);
    f("vz", m.vz);
    f("rollspeed", m.rollspeed);
    f("pitchspeed", m.pitchspeed);
    f("yawspeed", m.yawspeed);
    f("pose_covariance", m.pose_covariance);
    f("velocity_covariance", m.velocity_covariance);
    f("reset_counter", m.reset_counter);
    f("estimator_type", m.estimator_type);
    f("quality", m.quality);
  }
};

// A char[N] field as text: up to the first NUL (MAVLink strings are not NUL-terminated when full).
template <std::size_t N>
std::string_view text_of(const std::array<char, N>& chars) {
  const auto end = std::find(chars.begin(), chars.end(), '\0');
  return std::string_view(chars.data(), static_cast<std::size_t>(end - chars.begin()));
}
// Copies `text` into a char[N] field, truncated to N bytes, the rest zero.
template <std::size_t N>
void set_text(std::array<char, N>& chars, std::string_view text) {
  chars.fill('\0');
  std::copy_n(text.begin(), std::min(N, text.size()), chars.begin());
}

namespace detail {

template <class T>
struct ArrayTraits {
  static constexpr bool kIsArray = false;
  using Element = T;
  static constexpr std::size_t kLength = 0;
};
template <class T, std::size_t N>
struct ArrayTraits<std::array<T, N>> {
  static constexpr bool kIsArray = true;
  using Element = T;
  static constexpr std::size_t kLength = N;
};

template <class T>
constexpr bool element_matches(FieldType t) {
  if constexpr (std::is_same_v<T, char>) return t == FieldType::kChar;
  if constexpr (std::is_same_v<T, std::int8_t>) return t == FieldType::kInt8;
  if constexpr (std::is_same_v<T, std::uint8_t>) return t == FieldType::kUint8 || t == FieldType::kUint8MavlinkVersion;
  if constexpr (std::is_same_v<T, std::int16_t>) return t == FieldType::kInt16;
  if constexpr (std::is_same_v<T, std::uint16_t>) return t == FieldType::kUint16;
  if constexpr (std::is_same_v<T, std::int32_t>) return t == FieldType::kInt32;
  if constexpr (std::is_same_v<T, std::uint32_t>) return t == FieldType::kUint32;
  if constexpr (std::is_same_v<T, std::int64_t>) return t == FieldType::kInt64;
  if constexpr (std::is_same_v<T, std::uint64_t>) return t == FieldType::kUint64;
  if constexpr (std::is_same_v<T, float>) return t == FieldType::kFloat;
  if constexpr (std::is_same_v<T, double>) return t == FieldType::kDouble;
  return false;
}

template <class Member>
constexpr bool member_matches(const FieldDef& def) {
  using Traits = ArrayTraits<Member>;
  return def.array_length == Traits::kLength && element_matches<typename Traits::Element>(def.type);
}

}  // namespace detail

// True if struct Msg lists exactly the fields of its table row, in XML order, with matching C++ types.
template <class Msg>
constexpr bool matches_table() {
  // By index, not find_message()'s pointer: GCC's sanitizers make a pointer compared with nullptr
  // a non-constant expression, which broke `make asan` at these static_asserts.
  const std::size_t k = message_index(Msg::kId);
  if (k >= kMessageCount) return false;
  const MessageDef* def = &kMessages[k];
  Msg m{};
  std::size_t i = 0;
  bool ok = true;
  Msg::for_each_field(m, [&](std::string_view name, const auto& member) {
    using Member = std::remove_cvref_t<decltype(member)>;
    ok = ok && i < def->fields.size() && def->fields[i].name == name && detail::member_matches<Member>(def->fields[i]);
    ++i;
  });
  return ok && i == def->fields.size();
}

static_assert(matches_table<Heartbeat>());
static_assert(matches_table<SysStatus>());
static_assert(matches_table<SystemTime>());
static_assert(matches_table<RawImu>());
static_assert(matches_table<ScaledPressure>());
static_assert(matches_table<Attitude>());
static_assert(matches_table<ServoOutputRaw>());
static_assert(matches_table<ManualControl>());
static_assert(matches_table<RcChannelsOverride>());
static_assert(matches_table<CommandInt>());
static_assert(matches_table<CommandLong>());
static_assert(matches_table<CommandAck>());
static_assert(matches_table<VisionPositionEstimate>());
static_assert(matches_table<Timesync>());
static_assert(matches_table<ScaledImu2>());
static_assert(matches_table<ScaledPressure2>());
static_assert(matches_table<StatusText>());
static_assert(matches_table<Odometry>());

// Calls f.template operator()<Msg>() for every typed message struct (tests and tools iterate with it).
template <class F>
void for_each_message_type(F&& f) {
  f.template operator()<Heartbeat>();
  f.template operator()<SysStatus>();
  f.template operator()<SystemTime>();
  f.template operator()<RawImu>();
  f.template operator()<ScaledPressure>();
  f.template operator()<Attitude>();
  f.template operator()<ServoOutputRaw>();
  f.template operator()<ManualControl>();
  f.template operator()<RcChannelsOverride>();
  f.template operator()<CommandInt>();
  f.template operator()<CommandLong>();
  f.template operator()<CommandAck>();
  f.template operator()<VisionPositionEstimate>();
  f.template operator()<Timesync>();
  f.template operator()<ScaledImu2>();
  f.template operator()<ScaledPressure2>();
  f.template operator()<StatusText>();
  f.template operator()<Odometry>();
}

}  // namespace netpen::mavlink
