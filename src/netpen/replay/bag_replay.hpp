#pragma once
// Bag replay: the onboard stack on a ROS 1 or ROS 2 MCAP bag's camera, IMU and pressure topics
// (`netpen replay --bag`), through rosbridge::RosLocalizer, the same class `netpen ros2-localize` runs on
// DDS. The bag's messages are read in log-time order (bag::BagSource) and handed to the localizer,
// whose reorder buffer puts them in header-stamp order; the stack ticks at each message's stamp, so its
// control steps come at the rate of the messages (the IMU's, typically). Stamps are the bag's header
// stamps as recorded (ROS time, ns since 1970), and so are the outputs':
//   OUT/estimate.tum   the EKF's estimate at each control step (ENU map, FLU base_link)
//   OUT/onboard.csv    the stack's control steps (onboard/step_log.hpp)
//   OUT/summary.json   what was read and decoded, the localizer's counts, the stack's counters
//   OUT/run.mcap       the run as ROS 2 messages (rosbridge/run_log.hpp; no images)
// Messages that do not decode are counted per topic and skipped; the bag's own problems (a truncated
// file, a bad chunk) are listed in the summary.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netpen/bag/bag_source.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/onboard/profile.hpp"
#include "netpen/rosbridge/ros_localizer.hpp"
#include "netpen/rosbridge/run_log.hpp"

namespace netpen::replay {

struct BagTopics {
  std::string image;        // sensor_msgs/Image or CompressedImage (required)
  std::string camera_info;  // sensor_msgs/CameraInfo; empty when the calibration is a file
  std::string imu;          // sensor_msgs/Imu, or empty
  std::string pressure;     // sensor_msgs/FluidPressure, or empty
};

struct BagReplayOptions {
  std::filesystem::path out_dir;  // empty: write nothing
  bool show_progress = false;
  rosbridge::McapLogOptions mcap;
  rosbridge::RosLocalizerOptions localizer;
};

struct BagReplayResult {
  nlohmann::json summary;
  std::string onboard_csv;
  std::string estimate_tum;
  std::int64_t control_steps = 0;
};

// Checks that every topic named is in the bag and of its type. Throws bag::BagError naming the topic,
// its type and what was expected (or what the bag holds, for a missing topic).
void check_topics(const bag::BagSource& bag, const BagTopics& topics);

// Replays the bag. `camera`: the calibration, or none to take it from topics.camera_info. Throws
// bag::BagError (topics), std::invalid_argument (options), or what building the stack throws.
BagReplayResult run_bag_replay(bag::BagSource& bag, const BagTopics& topics, const onboard::OnboardProfile& profile,
                               const mapping::TagMap& map, const std::filesystem::path& controller,
                               const std::optional<vision::CameraModel>& camera, const BagReplayOptions& options);

}  // namespace netpen::replay
