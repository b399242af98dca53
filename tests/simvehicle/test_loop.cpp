// The emulator and the plant in one process, no sockets: scripted MAVLink bytes (as a GCS sends them)
// go through SimVehicle::receive (the parser), the plant steps at 1 kHz, and the truth must move the
// way the stick says.
#include <gtest/gtest.h>

#include "gcs_frames.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/simvehicle/sim_vehicle.hpp"

namespace netpen::simvehicle {
namespace {

using namespace testing;

void send(SimVehicle& v, const mavlink::Frame& f) {
  const mavlink::EncodedFrame bytes = encode_frame(f);
  v.receive(bytes.view());
}

TEST(Loop, ForwardStickMovesTheTruthForward) {
  const mission::Scenario sc = mission::load_scenario("tank-line");
  SimVehicle v(sc, 7, load_ardusub_params("ardusub"));
  std::uint64_t heartbeats = 0, imu = 0;
  const auto count = [&](const std::vector<mavlink::Frame>& frames) {
    heartbeats += all_of<mavlink::Heartbeat>(frames).size();
    imu += all_of<mavlink::ScaledImu2>(frames).size();
  };
  for (int i = 0; i < 100; ++i) count(v.step());
  send(v, gcs_heartbeat());
  send(v, mode_command(19));
  send(v, arm_command(true));
  count(v.step());
  ASSERT_TRUE(v.emulator().armed());
  const Eigen::Vector3d p0 = v.truth().p_WB_m;
  const double yaw0 = yaw_from_rotation(v.truth().q_WB.toRotationMatrix());
  // Forward stick, 20 Hz, for 2 s of boot time; also a corrupt frame and noise bytes.
  for (int i = 0; i < 2000; ++i) {
    if (i % 50 == 0) send(v, manual_control(700, 0, 500, 0));
    if (i == 500) {
      mavlink::EncodedFrame bad = encode_frame(manual_control(-1000, 0, 500, 0));
      bad.bytes[12] ^= 0x5A;  // payload byte: the CRC fails, the frame is dropped and counted
      v.receive(bad.view());
      const std::uint8_t noise[] = {0x00, 0xFD, 0x03, 0x11};
      v.receive(noise);
    }
    count(v.step());
  }
  const Eigen::Vector3d p1 = v.truth().p_WB_m;
  const Eigen::Vector3d d_W = p1 - p0;
  const Eigen::Vector3d d_B = rotation_from_rpy(0, 0, yaw0).transpose() * d_W;
  EXPECT_GT(d_B.x(), 0.05) << "forward motion in 2 s";
  EXPECT_LT(std::abs(d_B.y()), 0.3 * d_B.x());
  EXPECT_GT(v.truth().v_B_m_s.x(), 0.05);
  EXPECT_EQ(v.parser_stats().bad_crc, 1u);
  EXPECT_EQ(v.emulator().counters().manual_control, 40u);
  EXPECT_GE(heartbeats, 2u);
  EXPECT_GE(imu, 4u);
  EXPECT_TRUE(v.emulator().armed());
  // Sticks released: the pilot-input failsafe disarms 3 s after the last input.
  for (int i = 0; i < 3100; ++i) v.step();
  EXPECT_FALSE(v.emulator().armed());
}

}  // namespace
}  // namespace netpen::simvehicle
