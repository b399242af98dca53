#pragma once
// RosLocalizer: the onboard stack (onboard::NavigationStack: the vision front end, the tag-map
// localizer and the EKF; its mission and controller run too, their outputs are only logged) on
// streams of ROS sensor messages: camera images (sensor_msgs/Image or CompressedImage), the camera's
// CameraInfo, and optionally Imu and FluidPressure, as bag/typed_decode.hpp decodes them. It is the
// core of `netpen ros2-localize` (messages from DDS) and of `netpen replay --bag` (messages from a ROS 1
// or ROS 2 MCAP bag), and has explicit inputs and outputs: messages in, RosLocalizerObserver calls out.
// No I/O, no clock: time is the messages' header stamps, used as they are (ns).
//
// Order. The EKF takes each sensor in stamp order and the pose of a frame at its capture stamp, so
// messages go through a bounded reorder buffer: each waits until a message stamped at least
// `reorder_window_s` later has arrived (or flush()), and the buffer releases them in stamp order
// (ties: IMU, then pressure, then images, each in arrival order). A message stamped before one already
// released is dropped and counted (`late`); when the buffer holds `max_buffered` messages the oldest is
// released early (`released_early`). After each released message the stack is ticked at its stamp:
//   IMU -> add_imu, pressure -> add_depth (bag::PressureToDepth), image -> detect + add_detections with
//   delivery stamp = capture stamp (the pose is fused at once, at its capture stamp).
//
// Calibration. From the constructor's camera (a --camera file), else from the first CameraInfo that
// gives a usable one; either is mounted at the installation's camera0 (onboard::replace_camera). The
// stack is built then; messages released before it exists are counted (`before_calibration`). A later
// CameraInfo that differs from the one in use is counted (`camera_info_changed`) and ignored.
//
// Bad input is counted, never fatal: an image of an encoding netpen does not read (`bad_encoding`), one
// whose bytes do not match its size or that does not decode (`bad_images`), one whose size is not the
// calibration's (`wrong_size`), an unusable CameraInfo (`bad_camera_info`); `last_problem` says what
// the last one was. Messages that do not decode at all are the caller's to count (the DDS reader, the bag).
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <variant>

#include "netpen/bag/image_convert.hpp"
#include "netpen/bag/typed_decode.hpp"
#include "netpen/core/msgs.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/onboard/navigation_stack.hpp"
#include "netpen/onboard/profile.hpp"
#include "netpen/rosbridge/run_log.hpp"

namespace netpen::rosbridge {

struct RosLocalizerOptions {
  double reorder_window_s = 0.1;  // how long (message time) a message waits for older ones
  std::size_t max_buffered = 256; // messages in the buffer at most
  bag::PressureToDepth pressure;  // FluidPressure -> depth
};
// Throws std::invalid_argument naming the bad option.
void validate(const RosLocalizerOptions& options);

struct RosLocalizerStats {
  long long images = 0;               // image messages taken
  long long frames = 0;               // images run through the detector
  long long frames_with_tags = 0;
  long long tags = 0;
  long long poses = 0;                // frames the localizer gave a pose
  long long rejected = 0;             // frames with tags and no pose (the localizer's gates)
  long long bad_encoding = 0;         // an encoding netpen does not read (16UC1, bayer_*, ...)
  long long bad_images = 0;           // bytes that do not match the size, or a compressed image that does not decode
  long long wrong_size = 0;           // not the calibration's width x height
  long long camera_infos = 0;
  long long bad_camera_info = 0;      // no usable calibration in it
  long long camera_info_changed = 0;  // differs from the calibration in use: ignored
  long long imu = 0;                  // IMU samples given to the stack
  long long depth = 0;                // pressure samples given to the stack
  long long before_calibration = 0;   // messages released before the stack existed: dropped
  long long late = 0;                 // stamped before a message already released: dropped
  long long released_early = 0;       // released before their window passed (buffer full)
  long long control_steps = 0;
  std::string last_problem;           // what the last counted problem was
};

// What the localizer produces. Called during add_*() and flush().
class RosLocalizerObserver {
 public:
  virtual ~RosLocalizerObserver() = default;
  // The stack was built (the calibration is known), before the first message is released to it.
  virtual void on_stack(onboard::NavigationStack& /*stack*/, Time /*stamp*/) {}
  // One detected frame and the localizer's pose of it, if any.
  virtual void on_frame(const DetectionFrame& /*frame*/, const std::optional<RigPoseMeasurement>& /*pose*/) {}
  // One control step of the stack (its nav state is the EKF's estimate).
  virtual void on_step(const onboard::ControlStep& /*step*/, const onboard::NavigationStack& /*stack*/) {}
};

class RosLocalizer {
 public:
  // `controller`: a controller file, or empty for the profile's. `camera`: the calibration (mounted at
  // camera0 here), or none to take it from the first CameraInfo. Throws std::invalid_argument (options,
  // a camera that contradicts the installation) or what building the stack throws (io::ConfigError,
  // std::invalid_argument for an unusable map).
  RosLocalizer(onboard::OnboardProfile profile, mapping::TagMap map, std::filesystem::path controller,
               std::optional<vision::CameraModel> camera, const RosLocalizerOptions& options,
               RosLocalizerObserver* observer = nullptr);
  ~RosLocalizer();

  void add_image(const bag::BagImage& image);
  void add_camera_info(const bag::BagCameraInfo& info);
  void add_imu(const ImuSample& imu);
  void add_depth(const DepthSample& depth);
  // Releases every buffered message (the end of a stream).
  void flush();

  // The stack, once the calibration is known (else nullptr).
  const onboard::NavigationStack* stack() const { return stack_.get(); }
  const onboard::OnboardProfile& profile() const { return profile_; }
  const mapping::TagMap& map() const { return map_; }
  const RosLocalizerStats& stats() const { return stats_; }
  std::size_t buffered() const { return buffer_.size(); }
  // The stamp of the last message released (-1 before any).
  Time last_released() const { return last_released_; }

 private:
  using Payload = std::variant<ImuSample, DepthSample, ImageFrame>;
  void push(Time stamp, int kind, Payload payload);
  void release_due();
  void release_front();
  void build_stack(const vision::CameraModel& camera, Time stamp);
  void problem(long long& counter, std::string what);

  onboard::OnboardProfile profile_;
  mapping::TagMap map_;
  std::filesystem::path controller_path_;
  RosLocalizerOptions options_;
  Time window_ns_ = 0;
  RosLocalizerObserver* observer_ = nullptr;
  std::unique_ptr<onboard::NavigationStack> stack_;
  std::optional<vision::CameraIntrinsics> calibration_;  // the one in use
  std::map<std::tuple<Time, int, std::uint64_t>, Payload> buffer_;
  std::uint64_t seq_ = 0;
  Time newest_ = 0;
  bool any_ = false;
  Time last_released_ = -1;
  RosLocalizerStats stats_;
};

// The localizer's outputs as a run's ROS 2 messages (RosRunLog: DDS for `netpen ros2-localize`,
// run.mcap for `netpen replay --bag`): /tf_static and /netpen/markers when the stack is built;
// /netpen/localizer/pose per localized frame; per control step /netpen/estimate and /tf
// (map -> odom -> base_link) and /diagnostics at the log's rate, and with `control_topics` also what
// RosRunLog::write_step adds (/netpen/wrench, /netpen/thrusters, /netpen/mission/state, /netpen/path).
class RunLogOutput : public RosLocalizerObserver {
 public:
  RunLogOutput(RosRunLog& log, bool control_topics) : log_(log), control_topics_(control_topics) {}
  void on_stack(onboard::NavigationStack& stack, Time stamp) override;
  void on_frame(const DetectionFrame& frame, const std::optional<RigPoseMeasurement>& pose) override;
  void on_step(const onboard::ControlStep& step, const onboard::NavigationStack& stack) override;

 private:
  RosRunLog& log_;
  bool control_topics_;
};

}  // namespace netpen::rosbridge
