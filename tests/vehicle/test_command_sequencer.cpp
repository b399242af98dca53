#include <gtest/gtest.h>

#include "netpen/vehicle/command_sequencer.hpp"

using namespace netpen;
using namespace netpen::vehicle;

TEST(CommandSequencer, OneAtATimeEachAcknowledged) {
  CommandSequencer seq(CommandTimings{1.0, 2}, 1, 1, 255);
  EventLog log;
  const std::size_t a = seq.enqueue(set_mode_request(kModeManual));
  const std::size_t b = seq.enqueue(arm_request(true));
  auto m = seq.tick(0, log);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->command, kCmdDoSetMode);
  EXPECT_EQ(m->param1, 1.0f);
  EXPECT_EQ(m->param2, 19.0f);
  EXPECT_EQ(m->confirmation, 0);
  EXPECT_FALSE(seq.tick(from_seconds(0.1), log));  // b waits for a
  mavlink::CommandAck other;
  other.command = kCmdComponentArmDisarm;
  seq.on_ack(other, from_seconds(0.2), log);  // not the one in flight
  EXPECT_EQ(seq.stats().acks_ignored, 1u);
  mavlink::CommandAck ack;
  ack.command = kCmdDoSetMode;
  ack.result = kMavResultAccepted;
  ack.target_system = 255;
  seq.on_ack(ack, from_seconds(0.3), log);
  EXPECT_EQ(seq.record(a).outcome, CommandOutcome::kAccepted);
  m = seq.tick(from_seconds(0.3), log);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->command, kCmdComponentArmDisarm);
  ack.command = kCmdComponentArmDisarm;
  ack.result = 4;  // MAV_RESULT_FAILED
  seq.on_ack(ack, from_seconds(0.4), log);
  EXPECT_EQ(seq.record(b).outcome, CommandOutcome::kRejected);
  EXPECT_EQ(seq.record(b).result, 4);
  EXPECT_TRUE(seq.idle());
  EXPECT_EQ(log.count("command_accepted"), 1u);
  EXPECT_EQ(log.count("command_rejected"), 1u);
}

TEST(CommandSequencer, AnAckThatNeverComesGivesBoundedRetriesThenATimeout) {
  CommandSequencer seq(CommandTimings{0.5, 3}, 1, 1, 255);
  EventLog log;
  const std::size_t h = seq.enqueue(arm_request(true));
  int sent = 0;
  for (Time t = 0; t < from_seconds(10.0); t += from_seconds(0.01)) {
    if (const auto m = seq.tick(t, log)) {
      EXPECT_EQ(m->confirmation, sent);  // 0, 1, 2, 3
      ++sent;
    }
  }
  EXPECT_EQ(sent, 4);  // the first attempt and 3 retries
  EXPECT_EQ(seq.record(h).outcome, CommandOutcome::kTimedOut);
  EXPECT_EQ(seq.record(h).attempts, 4);
  EXPECT_NEAR(to_seconds(seq.record(h).finished), 2.0, 0.011);  // 4 x 0.5 s
  EXPECT_EQ(seq.stats().timed_out, 1u);
  EXPECT_EQ(log.count("command_retry"), 3u);
  EXPECT_EQ(log.count("command_timed_out"), 1u);
}

TEST(CommandSequencer, InProgressRestartsTheTimeout) {
  CommandSequencer seq(CommandTimings{0.5, 0}, 1, 1, 255);
  EventLog log;
  const std::size_t h = seq.enqueue(arm_request(true));
  seq.tick(0, log);
  mavlink::CommandAck ack;
  ack.command = kCmdComponentArmDisarm;
  ack.result = kMavResultInProgress;
  seq.on_ack(ack, from_seconds(0.4), log);
  EXPECT_FALSE(seq.tick(from_seconds(0.8), log));
  EXPECT_EQ(seq.record(h).outcome, CommandOutcome::kInFlight);
  seq.tick(from_seconds(0.91), log);
  EXPECT_EQ(seq.record(h).outcome, CommandOutcome::kTimedOut);
}
