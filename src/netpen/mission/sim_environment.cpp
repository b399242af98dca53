#include "netpen/mission/sim_environment.hpp"

namespace netpen::mission {
namespace {

sim::TruthState initial_truth(const Scenario& sc) {
  sim::TruthState s;
  s.p_WB_m = sc.initial.p_W_m;
  s.q_WB = quaternion_from_rpy(0.0, 0.0, sc.initial.yaw_rad);
  return s;
}

sim::CameraSimParams seeded(sim::CameraSimParams p, std::uint64_t seed) {
  p.seed = static_cast<int>(derive_seed(seed, SeedStream::kCamera) & 0x3fffffff);
  return p;
}

}  // namespace

std::uint64_t derive_seed(std::uint64_t run_seed, std::uint64_t stream) {
  std::uint64_t z = run_seed * 0x9E3779B97F4A7C15ull + (stream + 1) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

sim::SimWorld true_world(const Scenario& sc, std::uint64_t run_seed, sim::PerturbationDraw* draw) {
  const std::uint64_t seed = derive_seed(run_seed, SeedStream::kPerturbation);
  sim::SimWorld w = sim::draw_true_world(sc.sim, seed, draw);
  w.world.net_damage = sim::draw_net_damage(w.world, seed);  // its own stream: no other draw moves
  return w;
}

SimEnvironment::SimEnvironment(const Scenario& sc, std::uint64_t seed, const sim::OceanCurrentParams* current_override,
                               std::optional<std::uint64_t> world_seed)
    : world(true_world(sc, world_seed.value_or(seed), &perturbation_draw)),
      camera(world.cameras.front()),
      camera_params(seeded(world.camera_sim, seed)),
      plant(world.vehicle, world.plant, initial_truth(sc)),
      current(current_override ? *current_override : world.current, derive_seed(seed, SeedStream::kCurrent)),
      disturbances(world.disturbances, derive_seed(seed, SeedStream::kDisturbances)),
      imu(world.sensors.imu, derive_seed(seed, SeedStream::kImu)),
      depth(world.sensors.depth, derive_seed(seed, SeedStream::kDepth)),
      dvl(world.sensors.dvl, world.world, derive_seed(seed, SeedStream::kDvl)),
      esc(world.sensors.esc, derive_seed(seed, SeedStream::kEsc)),
      renderer(world.world, camera, camera_params),
      camera_gate(camera_params.rate_hz) {}

ImageU8 SimEnvironment::render(std::uint64_t frame_index) const {
  const sim::TruthState& t = plant.state();
  const Pose3& X_BC = camera.X_GC();
  const Eigen::Matrix3d R_CB = X_BC.linear().transpose();
  const Eigen::Vector3d v_C = R_CB * (t.v_B_m_s + t.w_B_rad_s.cross(X_BC.translation()));
  return renderer.render(t.X_WB() * X_BC, v_C, R_CB * t.w_B_rad_s, camera_params.frame_seed(frame_index));
}

void SimEnvironment::set_camera_world(const sim::WorldSpec& world) {
  renderer = sim::CameraRenderer(world, camera, camera_params);
}

void SimEnvironment::step(const ThrusterCommands& commands, const Eigen::Vector3d& extra_current_W_m_s) {
  const double dt = plant.dt_s();
  disturbances.step(dt);
  const Eigen::Vector3d v_c = current.step(dt) + disturbances.slosh_current_W_m_s() + extra_current_W_m_s;
  const Eigen::Matrix3d R_WB = plant.state().q_WB.toRotationMatrix();
  Vector6d wrench_B = disturbances.tether_wrench_B(R_WB);
  if (world.disturbances.slosh.force) {
    // The honest twin's water.slosh_force: the inertial push of the sloshing water on the hull.
    const model::RigidBodyParams& b = world.vehicle.body;
    constexpr double kG = 9.80665;
    wrench_B += sim::water_acceleration_wrench_B(disturbances.slosh_acceleration_W_m_s2(), R_WB,
                                                 plant.submerged_fraction() * b.buoyancy_N / kG,
                                                 b.added_mass.head<3>(), b.r_b_B_m);
  }
  plant.step(commands, v_c, wrench_B, dt);
}

}  // namespace netpen::mission
