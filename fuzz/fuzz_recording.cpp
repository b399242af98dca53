// Fuzz target: the survey recording reader (mapping::read_recording on files in memory). The input is
// the folder's files one after the other, each ended by a line "%%" (missing files are missing):
//   recording.yaml, cameras/cam0.yaml, frames.csv, detections.csv, imu.csv, depth.csv, dvl.csv
// Accepted: a SurveyRecording whose streams agree with its header, or a std::runtime_error (an
// io::ConfigError for the YAML files) naming the folder; anything else aborts.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <yaml-cpp/yaml.h>

#include "common.hpp"
#include "netpen/mapping/recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const char* const kNames[] = {"recording.yaml", "cameras/cam0.yaml", "frames.csv", "detections.csv",
                                       "imu.csv",        "depth.csv",         "dvl.csv"};
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  netpen::mapping::RecordingFiles files;
  std::size_t pos = 0;
  for (const char* name : kNames) {
    if (pos > in.size()) break;
    std::size_t end = in.find("%%\n", pos);
    while (end != std::string_view::npos && end != pos && in[end - 1] != '\n') end = in.find("%%\n", end + 1);
    files[name] = std::string(in.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos));
    pos = end == std::string_view::npos ? in.size() + 1 : end + 3;
  }
  const std::string dir = "fuzz/recording";
  try {
    const netpen::mapping::SurveyRecording rec = netpen::mapping::read_recording(files, dir);
    if (!rec.image_paths.empty() && rec.image_paths.size() != rec.frames.size()) {
      netpen::fuzz::finding("image paths do not match the frames", std::string(in));
    }
    for (const auto& f : rec.frames) {
      if (f.camera_index < 0 || static_cast<std::size_t>(f.camera_index) >= rec.cameras.size()) {
        netpen::fuzz::finding("a frame names a camera that is not there", std::string(in));
      }
    }
  } catch (const YAML::Exception& e) {
    netpen::fuzz::finding("yaml-cpp exception escaped (no file:line)", e.what());
  } catch (const std::runtime_error& e) {
    netpen::fuzz::check_names_source(e.what(), dir);
  }
  return 0;
}
