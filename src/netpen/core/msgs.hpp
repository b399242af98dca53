#pragma once
// Messages that cross component boundaries. The onboard stack (vision, mapping, estimation,
// planning, control) receives only the sensor messages here, never simulator truth.
// Frames: world W = NED, body B = FRD (Fossen). Units in names.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"

namespace netpen {

using Vector4d = Eigen::Vector4d;
using Matrix4d = Eigen::Matrix4d;

// ---- sensors ---------------------------------------------------------------------------------

// Strapdown IMU sample in the IMU frame: angular rate and specific force (gravity included,
// so a vehicle at rest reads about -g along the IMU z axis in FRD).
struct ImuSample {
  Time stamp = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
};

// Pressure-derived depth of the depth sensor, positive down.
struct DepthSample {
  Time stamp = 0;
  double depth_m = 0.0;
};

// DVL bottom (or net) lock: vehicle velocity in the DVL frame. valid=false when out of range.
struct DvlSample {
  Time stamp = 0;
  bool valid = false;
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
};

// An 8-bit grey image, row-major, tightly packed. Kept free of OpenCV so that core stays light.
struct ImageU8 {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};

struct ImageFrame {
  Time capture_stamp = 0;   // mid-exposure time
  Time delivery_stamp = 0;  // when the image reaches the onboard stack
  int camera_index = 0;
  ImageU8 image;
};

// ---- vision / mapping ----------------------------------------------------------------------

// One detected tag. Corner order is netpen's (see core/tag_geometry.hpp).
struct TagObservation {
  int id = -1;
  std::array<Eigen::Vector2d, 4> corners_px{};              // as detected, in distorted pixels
  std::array<Eigen::Vector2d, 4> corners_undistorted_px{};  // same points through the ideal pinhole
  double decision_margin = 0.0;
  int hamming = 0;
};

struct DetectionFrame {
  Time capture_stamp = 0;
  Time delivery_stamp = 0;
  int camera_index = 0;
  std::vector<TagObservation> tags;
};

// The localizer's output: the rig pose in the map (NED) with a 6x6 covariance ordered
// [rotation-vector error (rad), position (m)], the rotation error being right-multiplied:
// R = R_hat * exp(dtheta).
struct RigPoseMeasurement {
  Time capture_stamp = 0;
  Time delivery_stamp = 0;
  Pose3 X_WG = Pose3::Identity();
  Matrix6d covariance = Matrix6d::Identity();
  int tags_used = 0;
  double reprojection_rms_px = 0.0;
};

// ---- estimation / control -----------------------------------------------------------------

// The estimator's output. Pose of the body in W (NED), body velocities in B (FRD).
// covariance is 12x12 over [p_WB (3), attitude error (3, right-multiplied rotation vector),
// v_B (3), w_B (3)].
struct NavState {
  Time stamp = 0;
  bool valid = false;
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_B_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_B_rad_s = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 12, 12> covariance = Eigen::Matrix<double, 12, 12>::Identity();

  // The paper's 4-DoF view: eta = [x, y, z, psi] (NED), nu = [u, v, w, r] (FRD).
  Vector4d eta() const {
    const Eigen::Matrix3d R = q_WB.toRotationMatrix();
    return {p_WB_m.x(), p_WB_m.y(), p_WB_m.z(), std::atan2(R(1, 0), R(0, 0))};
  }
  Vector4d nu() const { return {v_B_m_s.x(), v_B_m_s.y(), v_B_m_s.z(), w_B_rad_s.z()}; }
};

// The planner's reference for the controller, 4-DoF in W: eta_d = [x, y, z, psi].
struct Reference {
  Time stamp = 0;
  Vector4d eta_d = Vector4d::Zero();
  Vector4d eta_dot_d = Vector4d::Zero();
  Vector4d eta_ddot_d = Vector4d::Zero();
};

// Body wrench tau = [X, Y, Z, N] in FRD (N, N, N, N*m); roll and pitch are left to passive
// stability, as in the paper.
using Wrench4 = Eigen::Vector4d;

// Normalised thruster commands in [-1, 1], ArduSub's vectored-frame numbering M1..M6.
inline constexpr int kThrusterCount = 6;
using ThrusterCommands = std::array<double, kThrusterCount>;

}  // namespace netpen
