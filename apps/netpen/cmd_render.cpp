// netpen render: what the simulated camera sees from a given vehicle pose in a scenario's world.
//   netpen render --scenario NAME|FILE --pose "x y z yaw_deg" --out img.png
//                 [--velocity "u v w"] [--yaw-rate R] [--seed N] [--clear-water]
// The pose is the vehicle body (FRD) in world NED, level; the camera sits at the scenario camera's
// X_GC. Velocities (body frame, for motion blur) default to zero.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "netpen/core/angles.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/world.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::app {
namespace {

std::vector<double> parse_numbers(const std::string& text, std::size_t count, const std::string& option) {
  std::istringstream in(text);
  std::vector<double> v;
  double x = 0;
  while (in >> x) v.push_back(x);
  if (!in.eof() || v.size() != count) {
    throw CommandError(option + ": expected " + std::to_string(count) + " numbers, got '" + text + "'", 2);
  }
  for (double d : v) {
    if (!std::isfinite(d)) throw CommandError(option + ": values must be finite, got '" + text + "'", 2);
  }
  return v;
}

struct RenderOptions {
  std::string scenario;
  std::string pose;
  std::string velocity = "0 0 0";
  double yaw_rate_deg_s = 0.0;
  std::string out;
  int seed = -1;
  bool clear_water = false;
};

void run_render(const RenderOptions& o) {
  const mission::ScenarioDocument doc = mission::open_scenario(o.scenario);
  // Only the scenario's simulated world is needed: the true world, camera and renderer settings.
  const sim::SimWorld truth = sim::load_sim_world(doc.root.get_path("world").string());
  const sim::WorldSpec& world = truth.world;
  const vision::CameraModel& camera = truth.cameras.front();
  sim::CameraSimParams params = truth.camera_sim;
  if (o.clear_water) {
    sim::CameraSimParams clear = sim::CameraSimParams::clear_water();
    clear.tag_family = params.tag_family;
    clear.seed = params.seed;
    params = clear;
  }
  if (o.seed >= 0) params.seed = o.seed;

  const auto pose = parse_numbers(o.pose, 4, "--pose");
  const auto vel = parse_numbers(o.velocity, 3, "--velocity");
  if (!std::isfinite(o.yaw_rate_deg_s)) throw CommandError("--yaw-rate must be finite", 2);
  const Pose3 X_WB = make_pose(rotation_from_rpy(0.0, 0.0, deg_to_rad(pose[3])), Eigen::Vector3d(pose[0], pose[1], pose[2]));
  const Pose3& X_BC = camera.X_GC();
  const Pose3 X_WC = X_WB * X_BC;
  // Body velocities -> camera frame (the lever arm adds w x r).
  const Eigen::Vector3d v_B(vel[0], vel[1], vel[2]);
  const Eigen::Vector3d w_B(0.0, 0.0, deg_to_rad(o.yaw_rate_deg_s));
  const Eigen::Matrix3d R_C_B = X_BC.linear().transpose();
  const Eigen::Vector3d v_C = R_C_B * (v_B + w_B.cross(X_BC.translation()));
  const Eigen::Vector3d w_C = R_C_B * w_B;

  const sim::CameraRenderer renderer(world, camera, params);
  const ImageU8 img = renderer.render(X_WC, v_C, w_C, params.frame_seed(0));
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", sim::to_mat(img), png)) throw CommandError("could not encode the PNG");
  io::write_file_atomic(o.out, std::string(png.begin(), png.end()));
  std::printf("wrote %s (%dx%d) from scenario %s, camera at [%.3f %.3f %.3f] m NED\n", o.out.c_str(), img.width,
              img.height, doc.name.c_str(), X_WC.translation().x(), X_WC.translation().y(),
              X_WC.translation().z());
}

}  // namespace

void register_render(CLI::App& app) {
  auto opts = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Render the simulated camera view from a vehicle pose");
  cmd->add_option("--scenario", opts->scenario, "Scenario name (config/scenarios/NAME.yaml) or file")->required();
  cmd->add_option("--pose", opts->pose, "Vehicle pose \"x y z yaw_deg\": body position in world NED (m), yaw (deg)")
      ->required();
  cmd->add_option("--out", opts->out, "Output PNG")->required();
  cmd->add_option("--velocity", opts->velocity, "Body velocity \"u v w\" (m/s, FRD) for motion blur");
  cmd->add_option("--yaw-rate", opts->yaw_rate_deg_s, "Yaw rate (deg/s) for motion blur")
      ->check(kFinite)
      ->check(CLI::Range(-3600.0, 3600.0));
  cmd->add_option("--seed", opts->seed, "Noise seed (default: the scenario's camera_sim.seed)");
  cmd->add_flag("--clear-water", opts->clear_water, "Switch every water, blur and noise effect off");
  cmd->callback([opts]() { run_render(*opts); });
}

}  // namespace netpen::app
