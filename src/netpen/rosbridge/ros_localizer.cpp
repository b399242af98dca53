#include "netpen/rosbridge/ros_localizer.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace netpen::rosbridge {
namespace {

// Buffer order among messages of one stamp: as the replay feeds a tick (IMU, depth, then frames).
constexpr int kImu = 0, kDepth = 1, kImage = 2;

bool same(const vision::CameraIntrinsics& a, const vision::CameraIntrinsics& b) {
  return a.width_px == b.width_px && a.height_px == b.height_px && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx &&
         a.cy == b.cy && a.model == b.model && a.distortion == b.distortion;
}

}  // namespace

void validate(const RosLocalizerOptions& o) {
  if (!(std::isfinite(o.reorder_window_s) && o.reorder_window_s >= 0 && o.reorder_window_s <= 60))
    throw std::invalid_argument("reorder window must be 0..60 s");
  if (o.max_buffered < 1 || o.max_buffered > 1'000'000) throw std::invalid_argument("max buffered messages must be 1..1000000");
  const auto& p = o.pressure;
  if (!(std::isfinite(p.water_density_kg_m3) && p.water_density_kg_m3 > 0))
    throw std::invalid_argument("water density must be > 0 kg/m^3");
  if (!(std::isfinite(p.surface_pressure_pa) && p.surface_pressure_pa >= 0))
    throw std::invalid_argument("surface pressure must be >= 0 Pa");
  if (!(std::isfinite(p.gravity_m_s2) && p.gravity_m_s2 > 0)) throw std::invalid_argument("gravity must be > 0 m/s^2");
}

RosLocalizer::RosLocalizer(onboard::OnboardProfile profile, mapping::TagMap map, std::filesystem::path controller,
                           std::optional<vision::CameraModel> camera, const RosLocalizerOptions& options,
                           RosLocalizerObserver* observer)
    : profile_(std::move(profile)),
      map_(std::move(map)),
      controller_path_(std::move(controller)),
      options_(options),
      observer_(observer) {
  validate(options_);
  window_ns_ = from_seconds(options_.reorder_window_s);
  // The stack is built at the first message when the calibration is given (so on_stack has a stamp),
  // but the camera is checked against the installation now.
  if (camera) {
    onboard::replace_camera(profile_, *camera);
    calibration_ = camera->intrinsics();
  }
}

RosLocalizer::~RosLocalizer() = default;

void RosLocalizer::problem(long long& counter, std::string what) {
  ++counter;
  stats_.last_problem = std::move(what);
}

void RosLocalizer::build_stack(const vision::CameraModel& camera, Time stamp) {
  if (!calibration_) {
    onboard::replace_camera(profile_, camera);
    calibration_ = camera.intrinsics();
  }
  stack_ = std::make_unique<onboard::NavigationStack>(profile_, map_, onboard::make_controller(profile_, controller_path_));
  if (observer_) observer_->on_stack(*stack_, stamp);
}

void RosLocalizer::add_camera_info(const bag::BagCameraInfo& info) {
  ++stats_.camera_infos;
  std::optional<vision::CameraModel> cam;
  try {
    cam.emplace(bag::camera_from_info(info));
  } catch (const std::invalid_argument& e) {
    problem(stats_.bad_camera_info, std::string("CameraInfo: ") + e.what());
    return;
  }
  if (stack_) {
    if (!same(cam->intrinsics(), *calibration_)) {
      problem(stats_.camera_info_changed, "CameraInfo differs from the calibration in use (ignored)");
    }
    return;
  }
  if (calibration_) return;  // given by the caller: the stack is built with the first message
  try {
    build_stack(*cam, info.stamp);
  } catch (const std::invalid_argument& e) {
    problem(stats_.bad_camera_info, std::string("CameraInfo: ") + e.what());
  }
}

void RosLocalizer::add_image(const bag::BagImage& image) {
  ++stats_.images;
  cv::Mat grey;
  std::string why;
  switch (bag::to_grey(image, grey, why)) {
    case bag::GreyStatus::kOk:
      break;
    case bag::GreyStatus::kUnsupportedEncoding:
      problem(stats_.bad_encoding, why);
      return;
    case bag::GreyStatus::kBad:
      problem(stats_.bad_images, why);
      return;
  }
  ImageFrame f;
  f.capture_stamp = image.stamp;
  f.delivery_stamp = image.stamp;
  f.camera_index = 0;
  f.image.width = grey.cols;
  f.image.height = grey.rows;
  f.image.pixels.assign(grey.data, grey.data + grey.total());
  push(image.stamp, kImage, std::move(f));
}

void RosLocalizer::add_imu(const ImuSample& imu) { push(imu.stamp, kImu, imu); }
void RosLocalizer::add_depth(const DepthSample& depth) { push(depth.stamp, kDepth, depth); }

void RosLocalizer::push(Time stamp, int kind, Payload payload) {
  if (stamp < last_released_) {
    problem(stats_.late, "a message stamped " + std::to_string(stamp) + " ns arrived after one stamped " +
                             std::to_string(last_released_) + " ns was processed (more than the reorder window late)");
    return;
  }
  if (!any_ || stamp > newest_) newest_ = stamp;
  any_ = true;
  buffer_.emplace(std::make_tuple(stamp, kind, seq_++), std::move(payload));
  release_due();
}

void RosLocalizer::release_due() {
  while (buffer_.size() > options_.max_buffered) {
    ++stats_.released_early;
    release_front();
  }
  while (!buffer_.empty() && std::get<0>(buffer_.begin()->first) <= newest_ - window_ns_) release_front();
}

void RosLocalizer::flush() {
  while (!buffer_.empty()) release_front();
}

void RosLocalizer::release_front() {
  auto node = buffer_.extract(buffer_.begin());
  const Time t = std::get<0>(node.key());
  last_released_ = t;
  if (!stack_ && calibration_) build_stack(vision::CameraModel(*calibration_), t);
  if (!stack_) {
    ++stats_.before_calibration;
    return;
  }
  Payload& p = node.mapped();
  if (auto* imu = std::get_if<ImuSample>(&p)) {
    stack_->add_imu(*imu);
    ++stats_.imu;
  } else if (auto* d = std::get_if<DepthSample>(&p)) {
    stack_->add_depth(*d);
    ++stats_.depth;
  } else {
    const ImageFrame& f = std::get<ImageFrame>(p);
    if (f.image.width != calibration_->width_px || f.image.height != calibration_->height_px) {
      problem(stats_.wrong_size, "image is " + std::to_string(f.image.width) + "x" + std::to_string(f.image.height) +
                                     ", the calibration " + std::to_string(calibration_->width_px) + "x" +
                                     std::to_string(calibration_->height_px));
    } else {
      const DetectionFrame frame = stack_->detect(f);
      const std::optional<RigPoseMeasurement> pose = stack_->add_detections(frame);
      ++stats_.frames;
      if (!frame.tags.empty()) ++stats_.frames_with_tags;
      stats_.tags += static_cast<long long>(frame.tags.size());
      if (pose) ++stats_.poses;
      else if (!frame.tags.empty()) ++stats_.rejected;
      if (observer_) observer_->on_frame(frame, pose);
    }
  }
  if (const onboard::ControlStep* step = stack_->tick(t)) {
    ++stats_.control_steps;
    if (observer_) observer_->on_step(*step, *stack_);
  }
}

void RunLogOutput::on_stack(onboard::NavigationStack& /*stack*/, Time stamp) { log_.write_static(stamp); }

void RunLogOutput::on_frame(const DetectionFrame& frame, const std::optional<RigPoseMeasurement>& pose) {
  log_.count_detections(frame);
  if (pose) log_.write_localizer_pose(*pose);
}

void RunLogOutput::on_step(const onboard::ControlStep& step, const onboard::NavigationStack& stack) {
  if (control_topics_) {
    log_.write_step(step, stack);
    return;
  }
  log_.write_estimate(step.nav);
  log_.write_diagnostics(step.stamp, &stack);
}

}  // namespace netpen::rosbridge
