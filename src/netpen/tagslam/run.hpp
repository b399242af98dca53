#pragma once
// netpen's map builder on a TagSLAM project (docs/tagslam.md): the bag's detections of each
// camera's tagtopic, TagSLAM's bodies as static rigid bodies with their pose priors, cameras.yaml's
// intrinsics and camera_poses.yaml's extrinsics (cameras without a pose are calibrated from the
// data), TagSLAM's world frame E as the map's ENU frame.
//
// The bag may be a whole bag compressed with bzip2 (.bag.bz2, as TagSLAM ships its tests): it is
// decompressed to a temporary file, read and deleted (RunResult::notes says so).
#include <filesystem>
#include <string>
#include <vector>

#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/mapping/recording.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/tagslam/project.hpp"

namespace netpen::tagslam {

struct RunResult {
  mapping::TagMap map;                  // netpen's map frame (NED); save_tag_map writes it in E
  mapping::MapBuildReport report;
  std::vector<Pose3> X_rig_cam;         // final extrinsics per camera
  std::vector<std::pair<Time, Pose3>> X_E_rig;  // the rig trajectory in E, one pose per localized stamp
  std::vector<std::pair<std::string, Pose3>> X_E_body;  // static bodies in the graph, in E
  int frames = 0;
  int detections = 0;
  int detections_ignored = 0;           // ignore_tags, squash, tags on no body or on a moving body
  int detections_remapped = 0;          // tag_id_remap
  int detections_over_hamming = 0;      // above max_hamming_distance (the project's or the tag's body's)
  int odometry_messages = 0;            // the rig body's odom_topic
  int odometry_paired = 0;              // ...in the approximate sync's sets
  int frames_unsynced = 0;              // detection messages in no approximate-sync set (dropped)
  double read_s = 0.0, build_s = 0.0;
  mapping::SurveyRecording recording;   // what the map was built from (project_recording)
  std::vector<std::string> notes;       // what netpen did differently from TagSLAM, for the user
};

// The builder's parameters for the project: `base` (config/mapping/map-builder.yaml) with the
// project's tag sizes, bodies and priors, camera priors and uncalibrated cameras filled in.
// Exposed for tests.
mapping::MapBuilderParams project_params(const Project& project, mapping::MapBuilderParams base,
                                         std::vector<std::string>* notes);

// The detections of the project's cameras from the bag (a recording without IMU, depth or DVL),
// after tag_id_remap, squash and ignore_tags, and the rig body's odometry (its odom_topic) as the
// recording's rig_odometry. With use_approximate_sync, TagSLAM's: the tag topics and every moving body's
// odom_topic go through one ROS ApproximateTime synchroniser (bag/approximate_sync.hpp) in log-time
// order; only its sets are kept, each frame and odometry message restamped to the set's camera-0 stamp.
// Without it the messages keep their stamps. Throws std::runtime_error naming the bag (a topic the bag does not hold, a topic of
// the wrong type, problems reading it, corrupt chunks, an odometry child frame not the body's).
mapping::SurveyRecording project_recording(const Project& project, const std::filesystem::path& bag, RunResult* counts);

// Reads, builds, localizes every stamp for the trajectory. Throws std::runtime_error.
RunResult run_project(const Project& project, const std::filesystem::path& bag, const mapping::MapBuilderParams& base);

}  // namespace netpen::tagslam
