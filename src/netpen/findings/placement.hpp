#pragma once
// Placing an image detection on the believed net (docs/inspection.md, "Placement on the net").
//
// A distorted pixel is undistorted with the onboard camera model, cast as a ray from the camera
// pose ESTIMATE X_WC and intersected with the believed net (a NetFrame built from the mission's
// net, never the world's). The result is the net coordinates (panel, arc length, depth), the range
// and incidence, the size in metres of the detection's outline, and the (arc, depth) covariance
// propagated from the pose covariance and a pixel noise through a central-difference Jacobian.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/net_frame.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/findings/params.hpp"
#include "netpen/inspect/inspection.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::findings {

// The camera pose estimate: R_WC = R̂_WC exp([δθ]x) (δθ in C), p_WC = p̂_WC + δp (δp in W);
// covariance of [δθ (rad), δp (m)], rotation first (the layout of RigPoseMeasurement, docs/frames.md).
struct CameraPoseEstimate {
  Pose3 X_WC = Pose3::Identity();
  Matrix6d covariance = Matrix6d::Zero();
};

// Perturbs a pose estimate by an error-state vector [δθ_C, δp_W] (the convention above).
Pose3 perturb_camera_pose(const Pose3& X_WC, const Vector6d& delta);

// Ray of a distorted pixel through the pose: origin p_WC, unit direction in W.
struct PixelRay {
  Eigen::Vector3d origin_W_m;
  Eigen::Vector3d direction_W;
};
PixelRay pixel_ray(const vision::CameraModel& camera, const Pose3& X_WC, const Eigen::Vector2d& px);

// Where a ray crosses the infinite vertical plane of one panel, in the net's (arc, depth), with the
// arc not wrapped and not clamped to the panel (smooth in the ray, for Jacobians and outlines);
// nullopt when the ray is parallel to the plane or crosses it behind the origin.
std::optional<Eigen::Vector2d> panel_plane_coordinates(const NetFrame& net, int panel, const PixelRay& ray);

enum class PlacementOutcome { kPlaced, kNoHit, kTooFar, kGrazing, kBadInput };
const char* to_string(PlacementOutcome outcome);

struct Placement {
  NetPoint at;                       // panel, arc (wrapped), along, depth
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  double range_m = 0.0;              // camera to hit
  double cos_incidence = 0.0;        // |cos| of the ray's angle to the panel normal
  double metres_per_px = 0.0;        // range / f / cos(incidence) at the hit
  double size_m = 0.0;               // largest extent of the outline on the panel plane (its Feret diameter)
  double area_m2 = 0.0;              // outline area on the panel plane
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // of (arc, depth), m^2
};

struct PlacementResult {
  PlacementOutcome outcome = PlacementOutcome::kBadInput;
  std::optional<Placement> placement;  // set when outcome is kPlaced
};

// Places one detection. The outline may be empty (size and area are then 0).
PlacementResult place_detection(const vision::CameraModel& camera, const NetFrame& net, const CameraPoseEstimate& pose,
                                const inspect::ImageDetection& detection, const PlacementParams& params);

// The 2x8 Jacobian of the (arc, depth) of a distorted pixel's hit on a panel's plane with respect to
// [δθ_C, δp_W, δu, δv] at the estimate, by central differences (steps in params); nullopt when a
// perturbed ray leaves the plane.
std::optional<Eigen::Matrix<double, 2, 8>> placement_jacobian(const vision::CameraModel& camera, const NetFrame& net,
                                                              int panel, const Pose3& X_WC, const Eigen::Vector2d& px,
                                                              const PlacementParams& params);

}  // namespace netpen::findings
