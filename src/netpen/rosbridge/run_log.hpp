#pragma once
// RosRunLog: a run as ROS 2 messages, built once from netpen's outputs and handed, CDR-encoded, to a
// TopicSink (topic_sink.hpp). McapRunLog is RosRunLog writing OUT/run.mcap, the file Foxglove opens
// (`netpen run`: mission/mcap_observer.hpp; `netpen replay`, `netpen survey`); `netpen run --ros2`
// publishes the same messages over DDS (dds_sink.hpp, docs/dds.md).
// Topics (docs/mcap.md has the table with rates):
//   /tf_static               tf2_msgs/TFMessage     base_link -> every installation frame, once
//   /tf                      tf2_msgs/TFMessage     map -> odom -> base_link (conversions.hpp: OdomFrame)
//   /netpen/estimate         nav_msgs/Odometry      the EKF's state with covariance
//   /netpen/truth            nav_msgs/Odometry      simulated truth (evaluation data; SIL only)
//   /netpen/localizer/pose   geometry_msgs/PoseWithCovarianceStamped   each frame's rig pose
//   /netpen/path             nav_msgs/Path          the planned inspection loop at the reference depth
//   /netpen/markers          visualization_msgs/MarkerArray   the net and the tags, once
//   /netpen/wrench           geometry_msgs/WrenchStamped      tau_B in base_link (FLU)
//   /netpen/thrusters        std_msgs/Float64MultiArray       M1..M6 normalised commands
//   /netpen/mission/state    std_msgs/String        the FSM state, on change
//   /netpen/events           std_msgs/String        run events: injected faults, the stack's findings
//   /diagnostics             diagnostic_msgs/DiagnosticArray  detector, localizer, EKF, stack counters
//   /camera/image_raw, /camera/camera_info   sensor_msgs/Image (mono8), CameraInfo, at image_hz
//   /imu/data                sensor_msgs/Imu        the IMU's samples in frame imu (DDS only)
//   /pressure                sensor_msgs/FluidPressure   the depth sensor as pressure, frame depth (DDS only)
//   /clock                   rosgraph_msgs/Clock    the run's time at each control step (DDS only)
// Every stamp is the run's time in ns (t = 0 at the start); log_time = publish_time = header stamp.
// Topics are registered on first use, so a log holds only the topics its runner produced.
// Messages are encoded into reused buffers: no heap allocation per message once the buffers have
// grown. The file is written in place (mcap::WriterOptions::in_place) and flushed after every chunk;
// close() adds the summary and footer. A run that dies before (SIGKILL, a crash) leaves a run.mcap
// without summary that McapReader's lenient mode reads up to its last complete chunk; summary.json,
// written only at the end, tells a complete run from such a one.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "netpen/core/geometry.hpp"
#include "netpen/core/msgs.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/mcap/writer.hpp"
#include "netpen/onboard/navigation_stack.hpp"
#include "netpen/planning/offset_path.hpp"
#include "netpen/rosbridge/conversions.hpp"
#include "netpen/rosbridge/topic_sink.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::rosbridge {

// The command-line options (`--no-mcap`, `--mcap-image-hz`, `--mcap-diagnostics-hz`, `--mcap-compression`,
// `--mcap-zstd-level`).
struct McapLogOptions {
  bool enabled = true;
  double image_hz = 2.0;        // camera images and camera_info; 0 = none
  double diagnostics_hz = 1.0;  // /diagnostics; 0 = none
  mcap::Compression compression = mcap::Compression::kZstd;  // of the chunks
  int zstd_level = 1;           // 1..19; 0 = chunks stored uncompressed (with zstd compression)
};

// Throws std::invalid_argument naming the bad option (negative or non-finite rate, level out of range).
void validate(const McapLogOptions& options);

// What RosRunLog writes at which rate, and how depth becomes pressure.
struct RunTopicOptions {
  double image_hz = 2.0;        // camera images and camera_info; 0 = none
  double diagnostics_hz = 1.0;  // /diagnostics; 0 = none
  double water_density_kg_m3 = 997.0;   // /pressure = surface_pressure_pa + rho g depth
  double surface_pressure_pa = 101325.0;
};
// Throws std::invalid_argument naming the bad option.
void validate(const RunTopicOptions& options);

// The static scene a log starts with.
struct McapScene {
  std::vector<std::pair<std::string, Pose3>> frames_X_BF;  // installation frames (name, X_BF on the FRD body)
  const NetSpec* net = nullptr;                            // the design net (NED), or none
  const mapping::TagMap* map = nullptr;                    // the tag map (NED), or none
  std::vector<vision::CameraModel> cameras;                // calibration for camera_info (camera 0 is logged)
};

// The installation's frames of a profile (without the root "body").
std::vector<std::pair<std::string, Pose3>> installation_frames(const io::Installation& installation);

class RosRunLog {
 public:
  // Every message goes to `sink` (which must outlive this). Throws std::invalid_argument (options).
  RosRunLog(McapScene scene, const RunTopicOptions& options, TopicSink& sink);
  ~RosRunLog();
  RosRunLog(const RosRunLog&) = delete;
  RosRunLog& operator=(const RosRunLog&) = delete;

  // /tf_static and /netpen/markers at t (call once, first).
  void write_static(Time t);
  // /netpen/estimate and /tf (map -> odom -> base_link) from a valid state; an invalid one is skipped.
  void write_estimate(const NavState& nav);
  // /tf map -> base_link only, for a runner without an estimate (the survey flies on truth).
  void write_tf_map_base(Time t, const Pose3& X_WB);
  // /netpen/truth (evaluation data: the caller is the SIL runner, nothing onboard).
  void write_truth(const NavState& truth);
  void write_localizer_pose(const RigPoseMeasurement& pose);
  void write_control(Time t, const Wrench4& tau_B, const ThrusterCommands& commands);
  // /imu/data: the sample as measured, in the installation frame imu (orientation unknown: its
  // covariance[0] = -1, as sensor_msgs/Imu says).
  void write_imu(const ImuSample& imu);
  // /pressure: the depth sample as absolute pressure in Pa (frame depth).
  void write_depth(const DepthSample& depth);
  // /clock (rosgraph_msgs/Clock): the run's time, for ROS 2 nodes with use_sim_time (DDS only).
  void write_clock(Time t);
  // /netpen/mission/state when `state` differs from the last one written.
  void write_mission_state(Time t, const char* state);
  // /netpen/events: one event of the run (an injected fault's start or end, a finding of the
  // stack's fault detection), as text.
  void write_event(Time t, const std::string& text);
  // /netpen/path: the loop sampled every 0.25 m at depth z_down_m (NED).
  void write_path(Time t, const planning::OffsetPath& path, double z_down_m);
  // Counts for the detector's diagnostics.
  void count_detections(const DetectionFrame& frame);
  // /camera/image_raw + /camera/camera_info when image_hz allows (camera 0 only).
  void write_image(const ImageFrame& image);
  // True when write_image at capture t would write (a caller can skip copying pixels otherwise).
  bool image_due(Time t) const { return options_.image_hz > 0 && t >= next_image_; }
  // /diagnostics when diagnostics_hz allows; `stack` adds the localizer, EKF and stack counters.
  void write_diagnostics(Time t, const onboard::NavigationStack* stack);

  // One control step of the stack: write_estimate, write_control, write_mission_state, write_path
  // (when the reference first becomes valid and on every FSM state change: a new layer's depth)
  // and write_diagnostics.
  void write_step(const onboard::ControlStep& step, const onboard::NavigationStack& stack);


 private:
  struct Messages;
  template <class Msg>
  void put(const char* topic, const Msg& msg, Time t, bool latched = false);

  McapScene scene_;
  RunTopicOptions options_;
  TopicSink& sink_;
  std::unique_ptr<Messages> ch_;
  std::vector<std::uint8_t> buf_;
  OdomFrame odom_;
  Time next_image_ = 0, next_diag_ = 0;
  std::string last_state_;
  bool path_written_ = false;
  planning::MissionState path_state_ = planning::MissionState::kIdle;
  long frames_ = 0, frames_with_tags_ = 0, tags_ = 0;
};

namespace detail {
struct McapSinkHolder {  // constructed before RosRunLog, which writes into it
  McapSinkHolder(const std::filesystem::path& path, const McapLogOptions& options);
  McapTopicSink sink;
};
}  // namespace detail

// RosRunLog into OUT/run.mcap.
class McapRunLog : private detail::McapSinkHolder, public RosRunLog {
 public:
  // Opens PATH (truncating it; written in place). Throws std::invalid_argument / mcap::McapError.
  McapRunLog(const std::filesystem::path& path, McapScene scene, const McapLogOptions& options);
  // Writes the summary and the footer. Throws mcap::McapError.
  void close() { sink.close(); }
  const mcap::McapWriter& writer() const { return sink.writer(); }
};

}  // namespace netpen::rosbridge
