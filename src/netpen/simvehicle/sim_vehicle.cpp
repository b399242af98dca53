#include "netpen/simvehicle/sim_vehicle.hpp"

namespace netpen::simvehicle {

ArduSubParams SimVehicle::bound(ArduSubParams params, const model::ThrusterGeometry& geometry) {
  std::array<std::string, kThrusterCount> names;
  for (std::size_t i = 0; i < kThrusterCount; ++i) names[i] = geometry.thrusters[i].name;
  bind_outputs(params, names);
  return params;
}

SimVehicle::SimVehicle(const mission::Scenario& scenario, std::uint64_t seed, ArduSubParams params)
    : env_(scenario, seed), emulator_(bound(std::move(params), scenario.sim.vehicle.geometry)), start_(env_.truth()) {}

void SimVehicle::receive(std::span<const std::uint8_t> bytes) {
  const Time now = boot_time();
  parser_.push(bytes, [&](const mavlink::Frame& f) { emulator_.on_frame(f, now); });
}

std::vector<mavlink::Frame> SimVehicle::step() {
  env_.step(emulator_.motor_commands(), Eigen::Vector3d::Zero());
  if (hold_until_armed_ && !released_) {
    if (emulator_.armed()) {
      released_ = true;
    } else {
      sim::TruthState held = start_;
      held.stamp = env_.truth().stamp;
      env_.plant.reset(held);
    }
  }
  const sim::TruthState& t = env_.truth();
  if (auto imu = env_.imu.poll(t)) view_.imu = *imu;
  if (auto depth = env_.depth.poll(t)) view_.depth = *depth;
  if (auto dvl = env_.dvl.poll(t)) {
    ++dvl_samples_;
    if (dvl_hook_) dvl_hook_(*dvl, dvl->stamp);
  }
  if (env_.camera_gate.due(t.stamp) && camera_hook_) {
    camera_hook_(env_.render(camera_frames_), t.stamp);
    ++camera_frames_;
  }
  view_.attitude_valid = sim::truth_is_finite(t);
  view_.q_WB = t.q_WB;
  view_.w_B_rad_s = t.w_B_rad_s;
  view_.electrical_power_W = env_.plant.electrical_power_W();
  return emulator_.step(t.stamp, view_);
}

}  // namespace netpen::simvehicle
