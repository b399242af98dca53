// rosbridge::RosLocalizer fed directly (no DDS, no bag): rendered tag images of a known trajectory
// (tests/common/rendered_stream.hpp, the simulator's renderer: test code only), CameraInfo, IMU and
// pressure; the estimate against the truth used to render, order independence within the reorder
// window, and every kind of bad input counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "netpen/onboard/profile.hpp"
#include "netpen/rosbridge/ros_localizer.hpp"
#include "../common/rendered_stream.hpp"

namespace netpen::rosbridge {
namespace {

using testing_stream::Kind;
using testing_stream::RenderedStream;

struct Recorder : RosLocalizerObserver {
  std::vector<onboard::ControlStep> steps;
  std::vector<RigPoseMeasurement> poses;
  int stacks = 0;
  void on_stack(onboard::NavigationStack&, Time) override { ++stacks; }
  void on_frame(const DetectionFrame&, const std::optional<RigPoseMeasurement>& pose) override {
    if (pose) poses.push_back(*pose);
  }
  void on_step(const onboard::ControlStep& step, const onboard::NavigationStack&) override { steps.push_back(step); }
};

bag::BagImage to_bag(const ImageU8& im, Time t) {
  bag::BagImage b;
  b.stamp = t;
  b.encoding = "mono8";
  b.width = static_cast<std::uint32_t>(im.width), b.height = static_cast<std::uint32_t>(im.height);
  b.step = b.width;
  b.data = im.pixels;
  return b;
}

bag::BagCameraInfo to_bag(const ros2msg::sensor_msgs::CameraInfo& c, Time t) {
  return {t, c.header.frame_id, c.width, c.height, c.distortion_model, c.d, c.k, c.r, c.p};
}

// One message of the stream, ready to hand to the localizer.
struct Msg {
  Time t;
  Kind kind;
  bag::BagImage image;
  ImuSample imu;
  DepthSample depth;
};

// The stream's messages (images rendered once), with CameraInfo sent just before each image.
class RosLocalizerStream : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing_stream::StreamSpec spec;
    spec.duration_s = 6.0;
    stream_ = new RenderedStream(spec);
    msgs_ = new std::vector<Msg>();
    const bag::PressureToDepth p2d{spec.surface_pressure_pa, spec.water_density_kg_m3, 9.80665};
    for (const auto& e : stream_->schedule()) {
      Msg m{e.t, e.kind, {}, {}, {}};
      if (e.kind == Kind::kImage) m.image = to_bag(stream_->image(e.t, e.index), e.t);
      if (e.kind == Kind::kImu) m.imu = stream_->imu(e.t);
      if (e.kind == Kind::kPressure)
        m.depth = {e.t, (stream_->pressure_pa(e.t) - p2d.surface_pressure_pa) / (p2d.water_density_kg_m3 * p2d.gravity_m_s2)};
      msgs_->push_back(std::move(m));
    }
  }
  static void TearDownTestSuite() {
    delete stream_;
    delete msgs_;
  }
  static RosLocalizerOptions options() {
    RosLocalizerOptions o;
    o.pressure.water_density_kg_m3 = stream_->spec().water_density_kg_m3;
    return o;
  }
  static RosLocalizer make(Recorder& rec, bool camera_file, const RosLocalizerOptions& o) {
    return RosLocalizer(stream_->scenario().onboard, stream_->true_map(), {},
                        camera_file ? std::optional<vision::CameraModel>(vision::CameraModel(stream_->camera().intrinsics()))
                                    : std::nullopt,
                        o, &rec);
  }
  static void feed(RosLocalizer& loc, const Msg& m, bool camera_info) {
    switch (m.kind) {
      case Kind::kImu: loc.add_imu(m.imu); break;
      case Kind::kPressure: loc.add_depth(m.depth); break;
      case Kind::kImage:
        if (camera_info) loc.add_camera_info(to_bag(stream_->ros_camera_info(m.t), m.t));
        loc.add_image(m.image);
        break;
    }
  }
  static RenderedStream* stream_;
  static std::vector<Msg>* msgs_;
};
RenderedStream* RosLocalizerStream::stream_ = nullptr;
std::vector<Msg>* RosLocalizerStream::msgs_ = nullptr;

// The tolerance: at 0.5 m from 8 cm tags the true camera's 400 px focal length puts 1 px at 1.25 mm
// across and a tag at 64 px, so the localizer's sub-pixel corners on a perfect map give about a
// millimetre; 5 mm leaves room for the EKF's settling after the first second and is what a pose fused
// 0.1 s off its stamp would cost at 5 cm/s. A wrong frame, mount or unit costs centimetres to metres.
constexpr double kTolerance_m = 0.005;

TEST_F(RosLocalizerStream, EstimatesTheRenderedTrajectory) {
  Recorder rec;
  RosLocalizer loc = make(rec, /*camera_file=*/false, options());
  for (const Msg& m : *msgs_) feed(loc, m, true);
  loc.flush();
  const RosLocalizerStats& s = loc.stats();
  EXPECT_EQ(rec.stacks, 1);
  EXPECT_EQ(s.images, 60);
  EXPECT_EQ(s.frames, 60);
  EXPECT_EQ(s.imu, 600);
  EXPECT_EQ(s.depth, 60);
  EXPECT_EQ(s.camera_infos, 60);
  EXPECT_EQ(s.late + s.bad_encoding + s.bad_images + s.wrong_size + s.bad_camera_info + s.camera_info_changed, 0);
  EXPECT_GE(s.poses, 55) << "frames with tags " << s.frames_with_tags << ", rejected " << s.rejected;
  ASSERT_GT(rec.steps.size(), 500u);
  double max_err = 0, sum2 = 0;
  int n = 0;
  for (const auto& st : rec.steps) {
    if (!st.nav.valid || st.stamp < stream_->spec().t0 + from_seconds(1.0)) continue;
    const double e = (st.nav.p_WB_m - stream_->X_WB(st.stamp).translation()).norm();
    max_err = std::max(max_err, e);
    sum2 += e * e;
    ++n;
  }
  ASSERT_GE(n, 450);  // ticks come with the messages: control steps at the IMU rate, 100 Hz
  std::printf("estimate vs truth after 1 s: %d steps, RMS %.4f m, max %.4f m\n", n, std::sqrt(sum2 / n), max_err);
  EXPECT_LT(max_err, kTolerance_m);
  for (const auto& p : rec.poses) {
    EXPECT_LT((p.X_WG.translation() - stream_->X_WB(p.capture_stamp).translation()).norm(), kTolerance_m) << p.capture_stamp;
  }
}

// Messages that arrive out of order by less than the window, and a calibration from a file instead of
// CameraInfo, change nothing: the same control steps, bit for bit.
TEST_F(RosLocalizerStream, ArrivalOrderWithinTheWindowAndTheCalibrationsSourceChangeNothing) {
  Recorder in_order, shuffled, from_file;
  {
    RosLocalizer loc = make(in_order, false, options());
    for (const Msg& m : *msgs_) feed(loc, m, true);
    loc.flush();
  }
  {
    // Each message arrives up to 80 ms (message time) late; the window is 100 ms.
    std::mt19937 rng(7);
    std::uniform_int_distribution<Time> delay(0, from_seconds(0.08));
    std::vector<std::pair<Time, std::size_t>> arrival;
    for (std::size_t i = 0; i < msgs_->size(); ++i) arrival.emplace_back((*msgs_)[i].t + delay(rng), i);
    std::sort(arrival.begin(), arrival.end());
    std::size_t moved = 0;
    for (std::size_t k = 0; k < arrival.size(); ++k) moved += arrival[k].second != k;
    ASSERT_GT(moved, msgs_->size() / 2);
    RosLocalizer loc = make(shuffled, false, options());
    // The calibration first (a camera driver latches it), then the shuffled stream.
    loc.add_camera_info(to_bag(stream_->ros_camera_info(stream_->spec().t0), stream_->spec().t0));
    for (const auto& [_, i] : arrival) feed(loc, (*msgs_)[i], false);
    loc.flush();
    EXPECT_EQ(loc.stats().late, 0);
  }
  {
    RosLocalizer loc = make(from_file, true, options());
    for (const Msg& m : *msgs_) feed(loc, m, false);
    loc.flush();
  }
  for (const Recorder* r : {&shuffled, &from_file}) {
    ASSERT_EQ(r->steps.size(), in_order.steps.size());
    for (std::size_t i = 0; i < r->steps.size(); ++i) {
      ASSERT_EQ(r->steps[i].stamp, in_order.steps[i].stamp) << i;
      ASSERT_EQ(r->steps[i].nav.valid, in_order.steps[i].nav.valid) << i;
      ASSERT_EQ(r->steps[i].nav.p_WB_m, in_order.steps[i].nav.p_WB_m) << i;
      ASSERT_EQ(r->steps[i].nav.q_WB.coeffs(), in_order.steps[i].nav.q_WB.coeffs()) << i;
    }
  }
}

TEST_F(RosLocalizerStream, CountsBadInputAndGoesOn) {
  Recorder rec;
  RosLocalizerOptions o = options();
  o.max_buffered = 8;
  RosLocalizer loc = make(rec, false, o);
  const Time t0 = stream_->spec().t0;
  const bag::BagImage good = (*msgs_)[2].image;  // the first image, at t0
  ASSERT_EQ((*msgs_)[2].kind, Kind::kImage);
  // Before any calibration, with nothing after it for the window: released by flush, dropped.
  loc.add_image(good);
  loc.flush();
  EXPECT_EQ(loc.stats().before_calibration, 1);
  EXPECT_EQ(rec.stacks, 0);

  auto bad_model = to_bag(stream_->ros_camera_info(t0), t0);
  bad_model.distortion_model = "fisheye_of_my_own";
  loc.add_camera_info(bad_model);
  EXPECT_EQ(loc.stats().bad_camera_info, 1);
  EXPECT_NE(loc.stats().last_problem.find("fisheye_of_my_own"), std::string::npos) << loc.stats().last_problem;
  loc.add_camera_info(to_bag(stream_->ros_camera_info(t0), t0));
  EXPECT_EQ(rec.stacks, 1);
  auto changed = to_bag(stream_->ros_camera_info(t0), t0);
  changed.k[0] += 1.0;
  loc.add_camera_info(changed);
  EXPECT_EQ(loc.stats().camera_info_changed, 1);

  bag::BagImage depth16 = good;
  depth16.stamp = t0 + 10;
  depth16.encoding = "16UC1";
  loc.add_image(depth16);
  EXPECT_EQ(loc.stats().bad_encoding, 1);
  EXPECT_NE(loc.stats().last_problem.find("'16UC1' is not read"), std::string::npos) << loc.stats().last_problem;
  bag::BagImage short_data = good;
  short_data.stamp = t0 + 20;
  short_data.data.resize(100);
  loc.add_image(short_data);
  EXPECT_EQ(loc.stats().bad_images, 1);
  bag::BagImage jpeg_garbage;
  jpeg_garbage.stamp = t0 + 30;
  jpeg_garbage.compressed = true;
  jpeg_garbage.format = "jpeg";
  jpeg_garbage.data = {0xff, 0xd8, 0x00, 0x01};
  loc.add_image(jpeg_garbage);
  EXPECT_EQ(loc.stats().bad_images, 2);
  bag::BagImage small = good;
  small.stamp = t0 + 40;
  small.width = 320, small.height = 240, small.step = 320;
  small.data.resize(320 * 240);
  loc.add_image(small);
  // A full buffer releases its oldest early: 9 IMU samples into a buffer of 8.
  for (int i = 0; i < 9; ++i) {
    ImuSample s = stream_->imu(t0 + 50 + i);
    loc.add_imu(s);
  }
  EXPECT_EQ(loc.stats().released_early, 2);  // the small image, then the first IMU sample
  EXPECT_EQ(loc.stats().wrong_size, 1);
  ImuSample late = stream_->imu(t0 + 45);  // older than the IMU sample just released at t0 + 50
  loc.add_imu(late);
  EXPECT_EQ(loc.stats().late, 1);
  loc.flush();
  EXPECT_EQ(loc.stats().imu, 9);
  EXPECT_EQ(loc.stats().frames, 0);
}

TEST(RosLocalizerOptions, Validated) {
  RosLocalizerOptions o;
  o.reorder_window_s = -1;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = {};
  o.max_buffered = 0;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = {};
  o.pressure.water_density_kg_m3 = 0;
  EXPECT_THROW(validate(o), std::invalid_argument);
  EXPECT_NO_THROW(validate(RosLocalizerOptions{}));
}

}  // namespace
}  // namespace netpen::rosbridge
