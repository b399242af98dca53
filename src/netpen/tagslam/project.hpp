#pragma once
// A TagSLAM project as TagSLAM reads it (docs/tagslam.md): tagslam.yaml (bodies, their tags and
// pose priors, squash, tag_id_remap), cameras.yaml (a Kalibr camchain with TagSLAM's keys) and
// camera_poses.yaml (X_rig_cam with a square-root information matrix).
//
// Poses are kept as the files state them, in the project's world frame E (TagSLAM's `map`) and
// body frames; tagslam/run.hpp converts them to netpen's map frame. Every error is
// "file:line: key.path: what is wrong" (io::ConfigError).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::tagslam {

// A pose with its 1-sigma noise in the pose's own frame (TagSLAM / GTSAM local coordinates).
struct NoisyPose {
  Pose3 X = Pose3::Identity();
  Eigen::Vector3d position_sigma_m = Eigen::Vector3d::Constant(0.05);
  Eigen::Vector3d rotation_sigma_rad = Eigen::Vector3d::Constant(0.01);
};

struct TagSpec {
  int id = -1;
  double size_m = 0.0;            // 0: the body's default_tag_size
  std::optional<NoisyPose> pose;  // X_BT: the tag in its body
};

struct BoardSpec {
  int tag_start_id = 0;
  double tag_size_m = 0.0;
  int tag_bits = 6;
  double tag_spacing = 0.25;       // gap between tags as a fraction of tag_size
  int tag_rows = 0;
  int tag_columns = 0;
  double tag_rotation_noise_rad = 0.0;
  double tag_position_noise_m = 0.0;
};

// A moving body's odometry (TagSLAM's odom_* keys): nav_msgs/Odometry of child frame frame_id on
// topic; the body's increment between two frames is T_body_odom * O_a^-1 O_b * T_body_odom^-1.
// Noise per increment: translation_noise_m and rotation_noise_rad (1-sigma) if both > 0, else
// TagSLAM's adaptive rule: the deviation of the increment from constant velocity, clamped to
// [min, max] * dt^2 of the (angular) acceleration bounds.
struct OdomSpec {
  std::string topic;
  std::string frame_id;                       // the messages' child_frame_id; empty: any
  Pose3 T_body_odom = Pose3::Identity();
  double translation_noise_m = -1.0;          // <= 0: adaptive
  double rotation_noise_rad = -1.0;
  double acceleration_noise_min = 5.0;        // m/s^2
  double acceleration_noise_max = 50.0;
  double angular_acceleration_noise_min = 5.0;  // rad/s^2
  double angular_acceleration_noise_max = 50.0;
  int line = 0;                               // of odom_topic in tagslam.yaml
};

struct BodySpec {
  std::string name;
  int line = 0;                      // in tagslam.yaml
  bool is_static = true;
  std::string type = "simple";       // simple | board
  double default_tag_size_m = 0.0;   // 0: none
  std::optional<NoisyPose> pose;     // X_EB (static) prior
  std::vector<TagSpec> tags;         // stated tags, then the board's generated ones
  std::optional<BoardSpec> board;
  std::vector<int> ignore_tags;
  std::optional<OdomSpec> odom;      // a moving body with an odom_topic
  // TagSLAM's fake odometry (fake_odom_translation_noise, fake_odom_rotation_noise; both > 0 turns it
  // on): a zero-motion increment between consecutive frames with these 1-sigma, for a moving body
  // without odometry messages. netpen uses it on the camera rig.
  double fake_odom_translation_noise_m = -1.0;
  double fake_odom_rotation_noise_rad = -1.0;
  int fake_odom_line = 0;
  bool fake_odom() const { return fake_odom_translation_noise_m > 0 && fake_odom_rotation_noise_rad > 0; }
  int max_hamming_distance = 2;      // detections of its tags with more bit errors are dropped (TagSLAM's default)
};

struct CameraSpec {
  explicit CameraSpec(vision::CameraModel m) : model(std::move(m)) {}
  std::string name;                 // cam0, cam1, ... (index = position)
  vision::CameraModel model;        // X_GC from camera_poses.yaml (identity if not stated)
  std::string tagtopic;
  std::string rig_body;
  std::optional<Pose3> X_rig_cam;   // camera_poses.yaml
  Eigen::Matrix<double, 6, 6> sqrt_information = Eigen::Matrix<double, 6, 6>::Zero();  // [position, rotation] as the file
};

struct Squash {
  Time stamp = 0;
  std::vector<int> tags;
};

struct Remap {
  int id = -1;
  int remap_id = -1;
  Time start = 0, end = 0;
  std::string camera;  // empty: every camera
};

// TagSLAM's tag points: corner 0..3 of its own numbering (0 at (-s/2, -s/2), 1 (s/2, -s/2), 2 (s/2,
// s/2), 3 (-s/2, s/2) in the tag frame, which is netpen's: TagSLAM corner c is netpen's corner 3 - c),
// -1 the tag's centre.
struct TagPoint {
  int tag = -1;
  int corner = -1;
};

// distance_measurements: |X_E(b) - X_E(a)| = distance_m, 1-sigma noise_m. Both tags on static bodies.
struct DistanceSpec {
  std::string name;
  int line = 0;
  TagPoint a, b;
  double distance_m = 0, noise_m = 0;
};

// coordinate_measurements: direction_E . X_E(point) = length_m, 1-sigma noise_m (direction unit,
// in the world frame E). plane_measurements are read as one of these per tag, of its centre.
struct CoordinateSpec {
  std::string name;
  int line = 0;
  TagPoint point;
  Eigen::Vector3d direction_E = Eigen::Vector3d::UnitZ();
  double length_m = 0, noise_m = 0;
};

struct Project {
  std::filesystem::path dir;
  std::filesystem::path tagslam_yaml, cameras_yaml, camera_poses_yaml;
  std::vector<BodySpec> bodies;
  std::string default_body;          // empty: tags on no body are ignored (TagSLAM's rule)
  double default_position_noise_m = 0.05;
  double default_rotation_noise_rad = 0.01;
  std::vector<CameraSpec> cameras;
  std::vector<Squash> squash;
  std::vector<Remap> remaps;
  // tagslam_parameters.use_approximate_sync: the tag topics and odometry topics are synchronised
  // approximately (ROS ApproximateTime, run.hpp), with sync_queue_size messages per topic; else netpen
  // interpolates the odometry at each frame's stamp (TagSLAM would pair equal stamps only).
  bool use_approximate_sync = false;
  int sync_queue_size = 100;
  // tagslam_parameters.max_hamming_distance (TagSLAM's default 100): no detection above it is used;
  // each body's own max_hamming_distance (default 2) applies to its tags.
  int max_hamming_distance = 100;
  // tagslam_parameters.pixel_noise (TagSLAM's default 1.0): the corners' 1-sigma, which the map builder takes.
  double pixel_noise_px = 1.0;
  // Surveyed measurements (TagSLAM's distance, coordinate and plane measurements), of tags on static bodies.
  std::vector<DistanceSpec> distances;
  std::vector<CoordinateSpec> coordinates;
  // Features of the file that netpen reads but does not use (fake odometry, ...),
  // each "file:line: key: what netpen does with it", for the caller to print.
  std::vector<std::string> notes;

  const BodySpec* body(const std::string& name) const;
  // The body a tag id belongs to (stated or on a board), else the default body, else null.
  const BodySpec* body_of_tag(int id) const;
  // The tag's size: stated, else its body's default_tag_size (0 if neither).
  double tag_size(int id) const;
};

// The point in its tag's frame (netpen's and TagSLAM's tag frame), for a tag of size size_m.
Eigen::Vector3d tag_point_in_tag(const TagPoint& p, double size_m);

// Reads DIR/tagslam.yaml, DIR/cameras.yaml and DIR/camera_poses.yaml. Throws io::ConfigError.
Project load_project(const std::filesystem::path& dir);

// TagSLAM's pose map {position: {x,y,z}, rotation: {x,y,z} (rotation vector, rad), position_noise,
// rotation_noise (each a number or {x,y,z})}; noise absent: the given defaults.
NoisyPose parse_noisy_pose(const io::YamlNode& node, double default_position_noise_m,
                           double default_rotation_noise_rad);

}  // namespace netpen::tagslam
