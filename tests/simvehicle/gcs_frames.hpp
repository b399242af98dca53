#pragma once
// Frames a GCS (sysid 255, compid 190) sends, and helpers to pick messages out of what the emulator
// emits, for the simvehicle tests.
#include <optional>
#include <string>
#include <vector>

#include "netpen/simvehicle/ardusub_emulator.hpp"

namespace netpen::simvehicle::testing {

inline constexpr std::uint8_t kGcsSys = 255, kGcsComp = 190;

template <class Msg>
mavlink::Frame from(const Msg& msg, std::uint8_t sysid = kGcsSys) {
  return make_frame(mavlink::FrameHeader{0, sysid, kGcsComp}, msg);
}

inline mavlink::Frame gcs_heartbeat() {
  mavlink::Heartbeat hb;
  hb.type = 6;       // MAV_TYPE_GCS
  hb.autopilot = 8;  // MAV_AUTOPILOT_INVALID
  return from(hb);
}

inline mavlink::Frame command(std::uint16_t cmd, float p1 = 0, float p2 = 0, float p3 = 0) {
  mavlink::CommandLong c;
  c.target_system = 1;
  c.target_component = 1;
  c.command = cmd;
  c.param1 = p1;
  c.param2 = p2;
  c.param3 = p3;
  return from(c);
}
inline mavlink::Frame arm_command(bool arm) { return command(400, arm ? 1.0f : 0.0f); }
inline mavlink::Frame mode_command(std::uint32_t mode) { return command(176, 1.0f, static_cast<float>(mode)); }
inline mavlink::Frame interval_command(std::uint32_t msgid, float interval_us) {
  return command(511, static_cast<float>(msgid), interval_us);
}

inline mavlink::Frame manual_control(std::int16_t x, std::int16_t y, std::int16_t z, std::int16_t r,
                                     std::uint8_t sysid = kGcsSys, std::uint8_t target = 1) {
  mavlink::ManualControl m;
  m.target = target;
  m.x = x;
  m.y = y;
  m.z = z;
  m.r = r;
  return from(m, sysid);
}

template <class Msg>
std::vector<Msg> all_of(const std::vector<mavlink::Frame>& frames) {
  std::vector<Msg> out;
  for (const mavlink::Frame& f : frames) {
    Msg m;
    if (mavlink::decode(f, m)) out.push_back(m);
  }
  return out;
}

inline std::vector<std::string> texts(const std::vector<mavlink::Frame>& frames) {
  std::vector<std::string> out;
  for (const auto& st : all_of<mavlink::StatusText>(frames)) out.emplace_back(st.text.data(), strnlen(st.text.data(), st.text.size()));
  return out;
}

}  // namespace netpen::simvehicle::testing
