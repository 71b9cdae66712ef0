// The daemon's side of the in-run calibration: host fusion's state in the IDL's terms, and when a
// converged estimate goes to the device (the newest one, once per generation, no sooner than the
// interval, with an id of its own whose echo is recognised, never an unfit model).
#include <gtest/gtest.h>

#include <cmath>

#include "bridge/enum_names.hpp"
#include "service/in_run_calibration.hpp"

using namespace compass::service;
namespace fusion = compass::fusion;
using namespace std::chrono_literals;

namespace {
fusion::InRunCalibrationStatus converged(std::uint32_t generation, double hard_iron_x_ut) {
  fusion::InRunCalibrationStatus s;
  s.state = fusion::InRunCalibrationState::kConverged;
  s.generation = generation;
  s.estimate.id = 0x51;  // the stored model's id: the push must choose its own
  s.estimate.mag_hard_iron_ut = {hard_iron_x_ut, -2.0, 1.5};
  s.estimate.coverage = 0.6;
  return s;
}
}  // namespace

TEST(InRunCalibration, EveryStateMapsToItsOwnIdlValue) {
  EXPECT_EQ(to_idl(fusion::InRunCalibrationState::kOff), compass_msg_IN_RUN_OFF);
  EXPECT_EQ(to_idl(fusion::InRunCalibrationState::kConverging), compass_msg_IN_RUN_CONVERGING);
  EXPECT_EQ(to_idl(fusion::InRunCalibrationState::kConverged), compass_msg_IN_RUN_CONVERGED);
  EXPECT_EQ(to_idl(fusion::InRunCalibrationState::kRejected), compass_msg_IN_RUN_REJECTED);
  EXPECT_STREQ(compass::bridge::enum_name(to_idl(fusion::InRunCalibrationState::kRejected)), "REJECTED");
}

TEST(InRunCalibration, OnlyAConvergedEstimateIsSentAndEachGenerationOnce) {
  InRunCalibrationPush push(60s);
  const auto t0 = InRunCalibrationPush::Clock::time_point{} + 1000s;
  fusion::InRunCalibrationStatus learning;
  learning.state = fusion::InRunCalibrationState::kConverging;
  EXPECT_FALSE(push.poll(learning, 0x51, t0));
  fusion::InRunCalibrationStatus rejected = converged(1, 3.0);
  rejected.state = fusion::InRunCalibrationState::kRejected;
  EXPECT_FALSE(push.poll(rejected, 0x51, t0));

  const auto first = push.poll(converged(1, 3.0), 0x51, t0);
  ASSERT_TRUE(first);
  EXPECT_FLOAT_EQ(first->hard_iron_ut[0], 3.0f);
  EXPECT_FLOAT_EQ(first->hard_iron_ut[1], -2.0f);
  EXPECT_NE(first->calibration_id, 0x51u);
  EXPECT_NE(first->calibration_id, 0u);
  EXPECT_TRUE(push.is_pushed(first->calibration_id));
  EXPECT_FALSE(push.is_pushed(0x51));
  // The same generation again, however late: nothing.
  EXPECT_FALSE(push.poll(converged(1, 3.0), 0x51, t0 + 3600s));
  EXPECT_EQ(push.counters().sent, 1u);
  EXPECT_EQ(push.counters().estimates, 1u);
}

TEST(InRunCalibration, AtMostOneEstimatePerIntervalAndTheNewestAfterIt) {
  InRunCalibrationPush push(60s);
  const auto t0 = InRunCalibrationPush::Clock::time_point{} + 1000s;
  ASSERT_TRUE(push.poll(converged(1, 3.0), 0x51, t0));
  EXPECT_FALSE(push.poll(converged(2, 4.0), 0x51, t0 + 10s));
  EXPECT_FALSE(push.poll(converged(3, 5.0), 0x51, t0 + 59s));
  const auto later = push.poll(converged(3, 5.0), 0x51, t0 + 60s);
  ASSERT_TRUE(later);
  EXPECT_FLOAT_EQ(later->hard_iron_ut[0], 5.0f);
  EXPECT_EQ(push.counters().sent, 2u);
  EXPECT_EQ(push.counters().estimates, 3u);
  EXPECT_EQ(push.counters().superseded, 1u);  // generation 2 never went
}

TEST(InRunCalibration, AFailedPushIsRetriedAfterTheIntervalAndARestartSendsAgain) {
  InRunCalibrationPush push(60s);
  const auto t0 = InRunCalibrationPush::Clock::time_point{} + 1000s;
  const auto first = push.poll(converged(1, 3.0), 0x51, t0);
  ASSERT_TRUE(first);
  push.on_result(false);
  EXPECT_FALSE(push.poll(converged(1, 3.0), 0x51, t0 + 30s));
  ASSERT_TRUE(push.poll(converged(1, 3.0), 0x51, t0 + 61s));
  push.on_result(true);
  EXPECT_EQ(push.counters().failed, 1u);
  EXPECT_EQ(push.counters().acked, 1u);
  // The device rebooted into its stored model: the same estimate goes again (after the interval).
  push.note_device_model(0x51);
  EXPECT_FALSE(push.device_holds_estimate());
  push.restart();
  EXPECT_FALSE(push.poll(converged(1, 3.0), 0x51, t0 + 100s));
  const auto again = push.poll(converged(1, 3.0), 0x51, t0 + 130s);
  ASSERT_TRUE(again);
  push.note_device_model(again->calibration_id);
  EXPECT_TRUE(push.device_holds_estimate());
}

TEST(InRunCalibration, AGenerationCountingFromTheStartAgainIsANewLearning) {
  InRunCalibrationPush push(60s);
  const auto t0 = InRunCalibrationPush::Clock::time_point{} + 1000s;
  ASSERT_TRUE(push.poll(converged(1, 3.0), 0x51, t0));
  ASSERT_TRUE(push.poll(converged(2, 4.0), 0x51, t0 + 60s));
  // Host fusion restarted on its own and converged again: its generation 1 is not the old one.
  const auto fresh = push.poll(converged(1, 6.0), 0x51, t0 + 120s);
  ASSERT_TRUE(fresh);
  EXPECT_FLOAT_EQ(fresh->hard_iron_ut[0], 6.0f);
}

TEST(InRunCalibration, AnUnfitEstimateIsNeverSent) {
  InRunCalibrationPush push(60s);
  const auto t0 = InRunCalibrationPush::Clock::time_point{} + 1000s;
  auto bad = converged(1, std::nan(""));
  std::string why;
  EXPECT_FALSE(push.poll(bad, 0x51, t0, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_EQ(push.counters().unfit, 1u);
  EXPECT_EQ(push.counters().sent, 0u);
  // The next estimate is judged on its own (and the interval did not start: nothing was sent).
  EXPECT_TRUE(push.poll(converged(2, 3.0), 0x51, t0 + 1s));
}
