#pragma once
// TEST ONLY: a stream of sensor messages with a known truth, for the tests of `netpen ros2-localize`,
// `netpen replay --bag` and rosbridge::RosLocalizer. The vehicle moves at a constant velocity, level,
// facing the net of the tank-line scenario's world; the simulator's camera renderer (sim/, never
// onboard code) draws what the true camera sees, and the IMU measures exactly what a level body at
// constant velocity feels: no rotation, specific force -g (the simulated IMU's gravity) along its z
// (the installation's imu frame is the body's, FRD). Pressure is surface + rho g depth.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/msgs.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/mission/metrics.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/ros2msg/messages.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"

namespace netpen::testing_stream {

namespace r2 = ros2msg;

struct StreamSpec {
  double duration_s = 10.0;
  double image_hz = 10.0;
  double imu_hz = 100.0;
  double pressure_hz = 10.0;
  Time t0 = 1'700'000'000'000'000'000LL;  // a ROS wall-clock stamp, as a real bag's
  // Start 0.5 m off the tank-line net (the long wall y = 0.05 m) at 0.3 m depth, facing it (yaw -90 deg:
  // body x along world -y), moving along the net (world +x) at 5 cm/s.
  Eigen::Vector3d p0_W_m{1.0, 0.55, 0.30};
  double yaw_rad = -M_PI / 2;
  Eigen::Vector3d v_W_m_s{0.05, 0.0, 0.0};
  double water_density_kg_m3 = 997.0;
  double surface_pressure_pa = 101325.0;
};

enum class Kind { kImu, kPressure, kImage };
struct Event {
  Kind kind;
  Time t;
  int index;  // per kind
};

class RenderedStream {
 public:
  explicit RenderedStream(StreamSpec spec = {}, const std::string& scenario = "tank-line")
      : spec_(spec),
        sc_(mission::load_scenario(scenario)),
        renderer_(sc_.sim.world, sc_.sim.cameras.front(), sc_.sim.camera_sim) {}

  const StreamSpec& spec() const { return spec_; }
  const mission::Scenario& scenario() const { return sc_; }
  // The true camera (intrinsics as a camera driver would publish them).
  const vision::CameraModel& camera() const { return sc_.sim.cameras.front(); }
  mapping::TagMap true_map() const { return mission::true_tag_map(sc_.sim.world); }

  Pose3 X_WB(Time t) const {
    const double s = 1e-9 * static_cast<double>(t - spec_.t0);
    return make_pose(quaternion_from_rpy(0.0, 0.0, spec_.yaw_rad).toRotationMatrix(), spec_.p0_W_m + s * spec_.v_W_m_s);
  }
  // The truth as ROS's map -> base_link position (ENU from NED: x = east, y = north, z = up).
  Eigen::Vector3d p_map_base_enu(Time t) const {
    const Eigen::Vector3d p = X_WB(t).translation();
    return {p.y(), p.x(), -p.z()};
  }

  // Every message in stamp order (ties: IMU, pressure, image).
  std::vector<Event> schedule() const {
    std::vector<Event> ev;
    const auto add = [&](Kind k, double hz) {
      const int n = static_cast<int>(std::floor(spec_.duration_s * hz + 1e-9));
      for (int i = 0; i < n; ++i) ev.push_back({k, spec_.t0 + from_seconds(i / hz), i});
    };
    add(Kind::kImu, spec_.imu_hz);
    if (spec_.pressure_hz > 0) add(Kind::kPressure, spec_.pressure_hz);
    add(Kind::kImage, spec_.image_hz);
    std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) {
      return a.t != b.t ? a.t < b.t : static_cast<int>(a.kind) < static_cast<int>(b.kind);
    });
    return ev;
  }

  ImageU8 image(Time t, int index) const {
    const Pose3& X_BC = camera().X_GC();
    const Eigen::Matrix3d R_CB = X_BC.linear().transpose();
    const Eigen::Vector3d v_B = X_WB(t).linear().transpose() * spec_.v_W_m_s;
    return renderer_.render(X_WB(t) * X_BC, R_CB * v_B, Eigen::Vector3d::Zero(),
                            sc_.sim.camera_sim.frame_seed(static_cast<std::uint64_t>(index)));
  }
  ImuSample imu(Time t) const {
    ImuSample s;
    s.stamp = t;
    s.accel_m_s2 = X_WB(t).linear().transpose() * Eigen::Vector3d(0, 0, -sc_.sim.sensors.imu.gravity_m_s2);
    return s;
  }
  double pressure_pa(Time t) const {
    return spec_.surface_pressure_pa + spec_.water_density_kg_m3 * 9.80665 * X_WB(t).translation().z();
  }

  // ---- as ROS 2 messages ----
  static r2::std_msgs::Header header(Time t, const char* frame) {
    r2::std_msgs::Header h;
    h.stamp = r2::builtin_interfaces::Time::from_ns(t);
    h.frame_id = frame;
    return h;
  }
  r2::sensor_msgs::Image ros_image(Time t, int index) const {
    const ImageU8 im = image(t, index);
    r2::sensor_msgs::Image m;
    m.header = header(t, "camera0");
    m.width = static_cast<std::uint32_t>(im.width), m.height = static_cast<std::uint32_t>(im.height);
    m.encoding = "mono8";
    m.step = m.width;
    m.data = im.pixels;
    return m;
  }
  r2::sensor_msgs::CameraInfo ros_camera_info(Time t) const {
    const vision::CameraIntrinsics& k = camera().intrinsics();
    r2::sensor_msgs::CameraInfo c;
    c.header = header(t, "camera0");
    c.width = static_cast<std::uint32_t>(k.width_px), c.height = static_cast<std::uint32_t>(k.height_px);
    c.distortion_model = k.model == vision::DistortionModel::kNone ? "plumb_bob"
                         : k.model == vision::DistortionModel::kEquidistant ? "equidistant" : "plumb_bob";
    c.d = k.distortion;
    if (k.model == vision::DistortionModel::kNone) c.d = {0, 0, 0, 0, 0};
    c.k = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
    c.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    c.p = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
    return c;
  }
  r2::sensor_msgs::Imu ros_imu(Time t) const {
    const ImuSample s = imu(t);
    r2::sensor_msgs::Imu m;
    m.header = header(t, "imu");
    m.orientation_covariance[0] = -1;
    m.angular_velocity = {s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z()};
    m.linear_acceleration = {s.accel_m_s2.x(), s.accel_m_s2.y(), s.accel_m_s2.z()};
    return m;
  }
  r2::sensor_msgs::FluidPressure ros_pressure(Time t) const {
    r2::sensor_msgs::FluidPressure m;
    m.header = header(t, "depth");
    m.fluid_pressure = pressure_pa(t);
    return m;
  }

 private:
  StreamSpec spec_;
  mission::Scenario sc_;
  sim::CameraRenderer renderer_;
};

}  // namespace netpen::testing_stream
