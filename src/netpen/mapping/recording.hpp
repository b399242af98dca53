#pragma once
// A survey recording: what the vehicle's sensors saw during a mapping survey, and nothing else
// (no truth). `netpen survey` writes one from simulation; a real one is made from video plus a
// calibration with `netpen detect`'s front end (docs/mapping.md, "Recording format").
//
// On disk a recording is a folder (format version 2):
//   recording.yaml     header: format, version, counts of every stream, camera file names
//   cameras/camN.yaml  camera N: ROS camera_info YAML + netpen_T_rig_camera (vision::load_camera_file)
//   frames.csv         frame,capture_ns,delivery_ns,camera,tags,image      (image: relative path or empty)
//   detections.csv     frame,id,margin,hamming,c0x,c0y..c3x,c3y,u0x,u0y..u3x,u3y
//                      (c = distorted corners, u = ideal pinhole corners, netpen corner order)
//   imu.csv            stamp_ns,gx,gy,gz,ax,ay,az   (rad/s, m/s^2, in the rig = body frame B, FRD:
//                      `netpen survey` rotates them out of the IMU mount of the profile's installation)
//   depth.csv          stamp_ns,depth_m
//   dvl.csv            stamp_ns,valid,vx,vy,vz  (version >= 2; m/s, velocity of the rig origin over
//                      the ground/net in the rig frame FRD; valid = 0/1, 0 = no lock)
// Version 1 recordings (no DVL stream) are still read; they give an empty `dvl`.
// recording.yaml may also carry an optional `setup:` map with facts of the installation that the
// map needs and the sensors cannot measure: `tag_sizes_m: {id: edge_m}` (the printed sizes) and
// `reference_tag: {id, position_m, rpy_deg}` (a tag whose pose was surveyed: the map's gauge, NED) and
// `net: {polygon_m: [[x, y], ...], top_depth_m, bottom_depth_m, tag_ids: [...], tag_offset_m}` (the
// net in the map frame, the tags mounted on it and how far their centres stand in front of it: the
// map builder's net-mount prior; tag_ids and tag_offset_m optional).
// Stamps are integer nanoseconds; reals are written shortest-round-trip, so write -> read is exact.
// Every file is written atomically. Reading checks the header counts against the streams, so a
// truncated or corrupt file is a std::runtime_error naming the file and the line (or record).
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "netpen/core/geometry.hpp"
#include "netpen/core/msgs.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::mapping {

inline constexpr int kRecordingFormatVersion = 2;

// A rig pose from an external odometry (a moving body's nav_msgs/Odometry, TagSLAM's odom_topic):
// X_OG, the rig G in the odometry's own frame O (arbitrary: only increments are used), and the 1-sigma
// of the increment from the previous sample (rotation rad, position m; isotropic, in the rig frame at the
// previous sample). The first sample's sigmas are not used.
struct RigOdometrySample {
  Time stamp = 0;
  Pose3 X_OG = Pose3::Identity();
  double rotation_sigma_rad = 0.0;
  double position_sigma_m = 0.0;
};

struct SurveyRecording {
  int format_version = kRecordingFormatVersion;
  std::vector<vision::CameraModel> cameras;  // index = DetectionFrame::camera_index
  std::vector<DetectionFrame> frames;         // in capture order
  std::vector<ImuSample> imu;                 // in stamp order
  std::vector<DepthSample> depth;             // in stamp order
  std::vector<DvlSample> dvl;                 // in stamp order; rig frame (see above); may be empty
  // In stamp order; may be empty. Held in memory only (a TagSLAM project's odometry topic): the
  // recording folder has no file for it, and write_recording does not save it.
  std::vector<RigOdometrySample> rig_odometry;
  // Optional, one per frame (empty string: no image) or empty; paths relative to the folder.
  std::vector<std::string> image_paths;
  // Optional setup facts (see above); empty / unset when the recording does not state them.
  std::vector<std::pair<int, double>> tag_sizes_m;  // id -> black-square edge, m
  struct ReferenceTag {
    int id = -1;
    Pose3 X_WT = Pose3::Identity();  // NED
  };
  std::optional<ReferenceTag> reference_tag;
  std::optional<NetSpec> net;       // polygon_W_m in the map frame (NED)
  std::vector<int> net_tag_ids;     // tags mounted on the net; empty: not stated (only with `net`)
  double net_tag_offset_m = 0.0;    // their centres in front of the net panel (mount thickness)
};

// Throws std::runtime_error naming the file on failure.
void write_recording(const std::filesystem::path& dir, const SurveyRecording& rec);
// Throws std::runtime_error "file:line: what" (or io::ConfigError for the YAML header / cameras).
SurveyRecording read_recording(const std::filesystem::path& dir);
// The same reader on files already in memory: name relative to the folder ("recording.yaml",
// "frames.csv", "cameras/cam0.yaml") -> content. `dir` names the folder in messages; nothing is read
// from disk (a camera file named by an absolute path is missing).
using RecordingFiles = std::map<std::string, std::string>;
SurveyRecording read_recording(const RecordingFiles& files, const std::filesystem::path& dir);

// The ROS camera_info YAML (plus netpen_T_rig_camera) that vision::load_camera_file reads back.
std::string format_camera_yaml(const vision::CameraModel& camera, const std::string& name);

// A YAML map {tag id: black-square edge in m}, as in a recording's setup and the map builder's
// config. Throws io::ConfigError (file:line) for a key that is not a non-negative integer, a size
// that is not positive and finite, or anything that is not a map.
std::vector<std::pair<int, double>> parse_tag_sizes(const io::YamlNode& sizes);

}  // namespace netpen::mapping
