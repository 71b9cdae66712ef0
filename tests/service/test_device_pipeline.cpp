// compassd's pipeline fed by the real firmware on a simulated unit (its sensor errors drawn, not
// ideal), frames decoded as the session does: with a declination of 20° the device's and the host's
// attitude are published in one frame and the cross-check sees no divergence, while a device
// estimate that is really off is still caught; right after a calibration is applied host and device
// agree at once, and compass/calibration carries the state of the model (RECEIVED, then LOADED once
// stored), as device_status does.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

#include "../bridge/dds_wait.hpp"
#include "../bridge/loopback_env.hpp"
#include "../device/device_rig.hpp"
#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"
#include "protocol/time_unwrap.hpp"
#include "bridge/qos_profiles.hpp"
#include "service/device_pipeline.hpp"

using namespace compass;
using namespace compass::service;
namespace qp = compass::bridge::qos_profiles;

namespace {

constexpr double kDeclinationDeg = 20.0;

// Device ids carry the pid: other work trees may run these tests on the same loopback domain.
std::string device_id() { return "pipeline" + std::to_string(getpid()) + "/sim0"; }

PipelineSettings settings_with_declination(double declination_deg) {
  PipelineSettings s;
  s.device.name = "sim0";
  s.device.device_id = device_id();
  s.device.port = "/dev/null";
  // Like with like: host fusion applies the device's own calibration and nothing it learnt in the
  // run (on this uncalibrated unit the in-run hard iron would make the host right where the device
  // is not, which is a divergence, not a frame error).
  s.device.in_run_calibration = InRunCalibration::kOff;
  s.location.kind = LocationKind::kDeclination;
  s.location.declination_deg = declination_deg;
  s.cross_check.threshold_deg = 5.0;
  s.cross_check.hold_s = 1.0;
  s.hostname = "pipeline";
  s.publisher = "pipeline:1";
  return s;
}

// Angle between two unit quaternions, degrees.
double angle_deg(const double a[4], const double b[4]) {
  double dot = 0;
  for (int i = 0; i < 4; ++i) dot += a[i] * b[i];
  return 2.0 * std::acos(std::fmin(1.0, std::fabs(dot))) * 180.0 / M_PI;
}

// The firmware's frames into a DevicePipeline, with the device time unwrapped as DeviceSession does.
class PipelineRig {
 public:
  explicit PipelineRig(const PipelineSettings& settings, sim::ProfileId profile = sim::ProfileId::kRandom) {
    test::use_loopback_dds();
    bridge::BridgeDomainSettings ds;
    ds.domain_id = test::test_domain();
    domain_ = std::make_unique<bridge::BridgeDomain>(ds);
    attitude_reader_ = std::make_unique<dds::Reader<compass_msg_Attitude>>(domain_->participant(), domain_->attitude(),
                                                                            qp::telemetry_reader());
    calibration_reader_ = std::make_unique<dds::Reader<compass_msg_Calibration>>(
        domain_->participant(), domain_->calibration(), qp::state_reader());
    pipeline_ = std::make_unique<DevicePipeline>(*domain_, settings);
    SessionSettings ss;
    ss.device = settings.device;
    session_ = DeviceSession::create(io_, ss, *pipeline_);  // never started: only passed along
    sim::SimCompassSettings sim;
    sim.profile = profile;
    sim.seed = 5;
    device_ = std::make_unique<test::DeviceRig>(sim);
    device_->boot();
  }

  // Runs the firmware for `seconds` of simulated time in 10 ms steps; `each_step` after every step.
  void run_for(double seconds, const std::function<void()>& each_step = {}) {
    const int steps = static_cast<int>(std::lround(seconds / 0.01));
    for (int i = 0; i < steps; ++i) {
      device_->run_for(0.01);
      for (auto& m : device_->take()) feed(m);
      if (each_step) each_step();
    }
  }

  template <class T>
  void send(const T& command) {
    device_->send(command);
  }

  // Changes the device's ATTITUDE frames before the pipeline sees them.
  std::function<void(protocol::Attitude&)> tamper_attitude;

  // Every attitude published since the last call, keyed by source and device time.
  std::map<std::uint64_t, compass_msg_Attitude> host, device;
  void take_attitudes() {
    for (auto& s : attitude_reader_->take()) {
      if (!s.info.valid_data) continue;
      (s.data.source == compass_msg_HOST ? host : device)[s.data.device_time_us] = s.data;
    }
  }
  std::optional<compass_msg_Calibration> newest_calibration() {
    for (auto& s : calibration_reader_->take())
      if (s.info.valid_data) calibration_ = s.data;
    return calibration_;
  }

  DevicePipeline& pipeline() { return *pipeline_; }
  test::DeviceRig& device_rig() { return *device_; }
  std::uint64_t device_now_us() const { return last_device_us_; }

 private:
  void feed(protocol::Message m) {
    if (static_cast<std::uint8_t>(m.type()) >= 0x80) return;
    if ((m.header.flags & protocol::kHeaderFlagSeqRestart) != 0 && have_info_) unwrapper_.reset();
    std::uint64_t device_us = 0;
    if (const auto* status = m.get<protocol::Status>()) {
      unwrapper_.anchor(status->uptime_us);
      device_us = status->uptime_us;
    } else {
      device_us = unwrapper_.unwrap(m.header.t_dev_us);
    }
    if (m.type() == protocol::MessageType::kDeviceInfo) have_info_ = true;
    if (!have_info_) return;
    if (m.type() == protocol::MessageType::kAttitude && tamper_attitude) tamper_attitude(m.payload.attitude);
    last_device_us_ = device_us;
    FrameTimes t;
    t.device_time_us = device_us;
    t.host_receive_ns = 1'765'000'000'000'000'000LL + static_cast<std::int64_t>(device_us) * 1000;
    t.sample_time_ns = t.host_receive_ns;
    pipeline_->on_message(*session_, m, t);
  }

  boost::asio::io_context io_;
  std::unique_ptr<bridge::BridgeDomain> domain_;
  std::unique_ptr<dds::Reader<compass_msg_Attitude>> attitude_reader_;
  std::unique_ptr<dds::Reader<compass_msg_Calibration>> calibration_reader_;
  std::unique_ptr<DevicePipeline> pipeline_;
  std::shared_ptr<DeviceSession> session_;
  std::unique_ptr<test::DeviceRig> device_;
  protocol::DeviceTimeUnwrapper unwrapper_;
  bool have_info_ = false;
  std::uint64_t last_device_us_ = 0;
  std::optional<compass_msg_Calibration> calibration_;
};

// The largest cross-check angle seen, and whether the warning was ever up.
struct Watch {
  double max_divergence_deg = 0;
  bool warned = false;
};

}  // namespace

TEST(DevicePipeline, AcrossA20DegreeDeclinationBothAttitudesAreInOneFrameAndNothingDiverges) {
  PipelineRig rig(settings_with_declination(kDeclinationDeg));
  rig.run_for(5.0);  // both estimators converge
  Watch w;
  rig.run_for(25.0, [&] {
    const auto& cc = rig.pipeline().cross_check();
    if (std::isfinite(cc.divergence_deg)) w.max_divergence_deg = std::max(w.max_divergence_deg, cc.divergence_deg);
    w.warned |= cc.warning;
    rig.take_attitudes();
  });
  std::printf("declination %.0f deg: largest host-device divergence %.3f deg over %llu comparisons\n", kDeclinationDeg,
              w.max_divergence_deg, static_cast<unsigned long long>(rig.pipeline().cross_check().comparisons));
  EXPECT_GT(rig.pipeline().cross_check().comparisons, 1000u);
  EXPECT_LT(w.max_divergence_deg, 4.0);
  EXPECT_FALSE(w.warned);
  EXPECT_EQ(rig.pipeline().cross_check().warnings_raised, 0u);
  const auto st = rig.pipeline().build_status();
  EXPECT_FALSE(st.divergence_warning);
  EXPECT_LT(st.divergence_deg, 4.0);

  // What a subscriber sees: both sources true-north, flagged, with the same quaternion frame.
  ASSERT_TRUE(test::eventually([&] {
    rig.take_attitudes();
    return rig.host.size() > 1000 && rig.device.size() > 1000;
  }));
  std::size_t compared = 0;
  double worst_q_deg = 0, worst_true_deg = 0;
  for (const auto& [t, d] : rig.device) {
    EXPECT_TRUE(d.flags & compass_msg_ATTITUDE_TRUE_HEADING);
    EXPECT_NEAR(d.declination_deg, kDeclinationDeg, 1e-9);
    EXPECT_NEAR(std::remainder(d.heading_true_deg - d.heading_magnetic_deg, 360.0), kDeclinationDeg, 1e-6);
    const auto e = bridge::euler_from_quaternion(d.q_body_to_enu);
    EXPECT_NEAR(std::remainder(e.heading_deg - d.heading_true_deg, 360.0), 0.0, 1e-6) << "q_body_to_enu is true ENU";
    auto h = rig.host.lower_bound(t);
    if (h == rig.host.end() || h->first - t > 5000) continue;
    EXPECT_TRUE(h->second.flags & compass_msg_ATTITUDE_TRUE_HEADING);
    worst_q_deg = std::max(worst_q_deg, angle_deg(d.q_body_to_enu, h->second.q_body_to_enu));
    worst_true_deg = std::max(worst_true_deg, std::fabs(std::remainder(d.heading_true_deg - h->second.heading_true_deg, 360.0)));
    ++compared;
  }
  std::printf("published: %zu pairs, largest quaternion angle %.3f deg, largest true-heading difference %.3f deg\n",
              compared, worst_q_deg, worst_true_deg);
  EXPECT_GT(compared, 500u);
  EXPECT_LT(worst_q_deg, 4.0);
}

TEST(DevicePipeline, ADeviceEstimateThatIsReallyOffIsStillCaughtAcrossTheDeclination) {
  PipelineRig rig(settings_with_declination(kDeclinationDeg));
  // The device's heading 15° off (its quaternion turned about up), as a disturbed magnetometer would.
  rig.tamper_attitude = [](protocol::Attitude& a) {
    const double h = -15.0 * M_PI / 180.0 / 2;
    const double c = std::cos(h), s = std::sin(h);
    const double q[4] = {a.q_counts[0] / 16384.0, a.q_counts[1] / 16384.0, a.q_counts[2] / 16384.0, a.q_counts[3] / 16384.0};
    const double r[4] = {c * q[0] - s * q[3], c * q[1] - s * q[2], c * q[2] + s * q[1], c * q[3] + s * q[0]};
    for (int i = 0; i < 4; ++i) a.q_counts[i] = static_cast<std::int16_t>(std::lround(r[i] * 16384.0));
  };
  rig.run_for(10.0);
  const auto& cc = rig.pipeline().cross_check();
  std::printf("device turned by 15 deg: divergence %.3f deg, warning %d\n", cc.divergence_deg, int(cc.warning));
  EXPECT_NEAR(cc.divergence_deg, 15.0, 3.0);
  EXPECT_TRUE(cc.warning);
  EXPECT_GE(cc.warnings_raised, 1u);
  EXPECT_TRUE(rig.pipeline().build_status().divergence_warning);
}

TEST(DevicePipeline, HostAndDeviceAgreeRightAfterACalibrationIsAppliedAndItsStateFollowsTheDevice) {
  // At rest: nothing but the calibration moves the heading.
  PipelineRig rig(settings_with_declination(kDeclinationDeg), sim::ProfileId::kStability60);
  rig.run_for(10.0);
  // This unit's own hard iron: the calibrated field differs from the raw one in size and direction,
  // so the heading moves by tens of degrees when the model comes into force.
  protocol::CalibrationModel model{};
  const sim::V3 hi = rig.device_rig().rig.hw.errors().hard_iron_ut();
  model.hard_iron_ut[0] = static_cast<float>(hi.x);
  model.hard_iron_ut[1] = static_cast<float>(hi.y);
  model.hard_iron_ut[2] = static_cast<float>(hi.z);
  model.calibration_id = 0x00C0FFEE;
  ASSERT_FALSE(rig.newest_calibration() && rig.newest_calibration()->calibration_id == model.calibration_id);
  rig.send(protocol::SetCalibration{model});
  bool applied = false;
  std::uint64_t applied_us = 0;
  Watch w;
  double first_second_max_deg = 0;
  std::uint64_t last_over_2_deg_us = 0;
  rig.run_for(30.0, [&] {
    if (!applied && rig.pipeline().mapper().calibration().calibration_id == model.calibration_id) {
      applied = true;
      applied_us = rig.device_now_us();
    }
    const auto& cc = rig.pipeline().cross_check();
    if (!applied || !std::isfinite(cc.divergence_deg)) return;
    w.max_divergence_deg = std::max(w.max_divergence_deg, cc.divergence_deg);
    if (cc.divergence_deg > 2.0) last_over_2_deg_us = rig.device_now_us();
    if (rig.device_now_us() < applied_us + 1'000'000) first_second_max_deg = std::max(first_second_max_deg, cc.divergence_deg);
    w.warned |= cc.warning;
  });
  ASSERT_TRUE(applied) << "the device never sent CALIBRATION with the new model";
  std::printf("after the calibration: largest host-device divergence %.3f deg (first second %.3f deg), "
              "over 2 deg until %.2f s after it\n", w.max_divergence_deg, first_second_max_deg,
              last_over_2_deg_us ? (last_over_2_deg_us - applied_us) * 1e-6 : 0.0);
  EXPECT_GT(rig.pipeline().cross_check().comparisons, 1000u);
  EXPECT_LT(w.max_divergence_deg, 4.0);
  EXPECT_FALSE(w.warned);
  EXPECT_EQ(rig.pipeline().cross_check().warnings_raised, 0u);
  EXPECT_EQ(rig.pipeline().counters().calibrations_refused, 0u);

  // compass/calibration: the new model, RECEIVED (sent by a host, not stored), as device_status says.
  ASSERT_TRUE(test::eventually([&] {
    const auto c = rig.newest_calibration();
    return c && c->calibration_id == model.calibration_id;
  }));
  EXPECT_EQ(rig.newest_calibration()->state, compass_msg_RECEIVED);
  EXPECT_EQ(rig.pipeline().build_status().calibration_state, compass_msg_RECEIVED);

  // Stored: the device says LOADED in its next STATUS, and compass/calibration follows.
  rig.send(protocol::SaveParams{});
  rig.run_for(2.5);
  EXPECT_EQ(rig.pipeline().build_status().calibration_state, compass_msg_LOADED);
  ASSERT_TRUE(test::eventually([&] {
    const auto c = rig.newest_calibration();
    return c && c->state == compass_msg_LOADED;
  })) << "compass/calibration still says " << int(rig.newest_calibration()->state);
  EXPECT_EQ(rig.newest_calibration()->calibration_id, model.calibration_id);
}

TEST(DevicePipeline, AMountingRotationKeepsTrueAndMagneticHeadingApartByTheDeclination) {
  PipelineSettings s = settings_with_declination(kDeclinationDeg);
  s.device.mounting.yaw_deg = 90.0;
  s.device.mounting.pitch_deg = 10.0;
  PipelineRig rig(s);
  rig.run_for(8.0, [&] { rig.take_attitudes(); });
  ASSERT_TRUE(test::eventually([&] {
    rig.take_attitudes();
    return rig.host.size() > 300 && rig.device.size() > 300;
  }));
  for (const auto* samples : {&rig.host, &rig.device}) {
    for (const auto& [t, a] : *samples) {
      ASSERT_TRUE(a.flags & compass_msg_ATTITUDE_TRUE_HEADING);
      const auto e = bridge::euler_from_quaternion(a.q_body_to_enu);
      ASSERT_NEAR(std::remainder(e.heading_deg - a.heading_true_deg, 360.0), 0.0, 1e-6) << "source " << a.source;
      ASSERT_NEAR(std::remainder(a.heading_true_deg - a.heading_magnetic_deg, 360.0), kDeclinationDeg, 1e-6)
          << "source " << a.source << ": the declination is applied once";
    }
  }
  EXPECT_FALSE(rig.pipeline().cross_check().warning);
}
