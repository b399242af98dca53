#pragma once
// SimVehicle: netpen's plant behind the ArduSub stand-in, with no I/O and no clock of its own. It owns
// the simulated world of a scenario (mission::SimEnvironment: plant, sensors, camera), the emulator
// and the MAVLink parser for the link's bytes. Each step() advances the plant by one plant period
// (1 kHz) with the emulator's motor commands, samples the sensors, hands camera frames and DVL
// samples to the hooks and returns the MAVLink frames to send. The vehicle's boot time is the
// simulated time since the start. `netpen sim-vehicle` paces step() to a steady clock; the tests call
// it directly.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "netpen/mavlink/parser.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/mission/sim_environment.hpp"
#include "netpen/simvehicle/ardusub_emulator.hpp"

namespace netpen::simvehicle {

class SimVehicle {
 public:
  using CameraHook = std::function<void(const ImageU8& image, Time capture)>;
  using DvlHook = std::function<void(const DvlSample& sample, Time stamp)>;

  // Throws std::invalid_argument when the autopilot's outputs name thrusters the world's vehicle
  // does not have.
  SimVehicle(const mission::Scenario& scenario, std::uint64_t seed, ArduSubParams params);

  // Bytes from the link: parsed (malformed, unknown and CRC-bad frames are counted by the parser) and
  // handed to the emulator at the current boot time.
  void receive(std::span<const std::uint8_t> bytes);
  // One plant step; returns the frames due now.
  std::vector<mavlink::Frame> step();

  // Set before stepping. Without a camera hook nothing is rendered (rendering is the costly part).
  void set_camera_hook(CameraHook hook) { camera_hook_ = std::move(hook); }
  void set_dvl_hook(DvlHook hook) { dvl_hook_ = std::move(hook); }
  // The crew holds the vehicle at its start pose until it is first armed: the plant is put back to the
  // start state (time still advancing) after every step until then. The plant has no free surface
  // (issue 15), so a positively buoyant vehicle left alone while the companion connects would rise
  // out of the water. Off by default; `netpen sim-vehicle` turns it on (--hold-until-armed).
  void set_hold_until_armed(bool hold) { hold_until_armed_ = hold; }

  Time boot_time() const { return env_.truth().stamp; }
  double plant_dt_s() const { return env_.plant.dt_s(); }
  const sim::TruthState& truth() const { return env_.truth(); }
  ArduSubEmulator& emulator() { return emulator_; }
  const ArduSubEmulator& emulator() const { return emulator_; }
  const mavlink::ParserStats& parser_stats() const { return parser_.stats(); }
  std::uint64_t camera_frames() const { return camera_frames_; }
  std::uint64_t dvl_samples() const { return dvl_samples_; }
  const mission::SimEnvironment& environment() const { return env_; }

 private:
  static ArduSubParams bound(ArduSubParams params, const model::ThrusterGeometry& geometry);

  mission::SimEnvironment env_;
  ArduSubEmulator emulator_;
  mavlink::Parser parser_;
  SensorView view_;
  CameraHook camera_hook_;
  DvlHook dvl_hook_;
  std::uint64_t camera_frames_ = 0;
  std::uint64_t dvl_samples_ = 0;
  bool hold_until_armed_ = false, released_ = false;
  sim::TruthState start_;
};

}  // namespace netpen::simvehicle
