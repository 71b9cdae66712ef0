// The ROS 2 twins as they go on the wire: each sample taken serialized (dds_takecdr) and compared
// byte for byte with hand-built XCDR1, including the REP-103 axis change, x,y,z,w quaternion order,
// tesla, frame_id and the stamp. Also the conversion itself against independent expectations.
#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/device_publisher.hpp"
#include "bridge/qos_profiles.hpp"
#include "bridge/ros2_diagnostics.hpp"
#include "bridge/ros2_twins.hpp"
#include "bridge/topic_names.hpp"
#include "cdr_builder.hpp"
#include "dds_wait.hpp"
#include "loopback_env.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>

namespace compass {
namespace {

using test::CdrBuilder;
namespace tn = bridge::topic_names;

constexpr int64_t kStampNs = 1'765'000'000'123'456'789LL;  // sec 1765000000, nanosec 123456789

class Ros2Twins : public test::LoopbackDomainTest {
 protected:
  void SetUp() override {
    LoopbackDomainTest::SetUp();
    bridge::DevicePublisherSettings ps;
    ps.device_id = "hostA/sim0";
    ps.ros2_namespace = "sim0";
    publisher_ = std::make_unique<bridge::DevicePublisher>(*domain_, ps);
  }
  template <class T>
  std::vector<dds::SerializedSample> take_serialized(dds::Reader<T>& r) {
    std::vector<dds::SerializedSample> got;
    test::eventually([&] {
      for (auto& s : r.take_serialized()) got.push_back(std::move(s));
      return !got.empty();
    });
    return got;
  }
  std::unique_ptr<bridge::DevicePublisher> publisher_;
};

void zeros(double* v, int n) {
  for (int i = 0; i < n; ++i) v[i] = 0.0;
}

TEST_F(Ros2Twins, ImuIsExactXcdr1WithRep103AxesAndXyzwOrientation) {
  const auto& topics = domain_->ros2_topics("sim0");
  EXPECT_EQ(topics.imu.name(), "rt/sim0/imu/data");
  dds::Reader<sensor_msgs_msg_dds__Imu_> reader(domain_->participant(), topics.imu, bridge::qos_profiles::ros2_reader());

  compass_msg_Attitude att{};
  att.source = compass_msg_HOST;
  att.q_body_to_enu[0] = 1.0;  // identity: body +y (forward) points north
  att.heading_accuracy_deg = 2.0;
  publisher_->publish(att);

  compass_msg_RawImu imu{};
  imu.sample_time_ns = kStampNs;
  imu.gyro_rad_s[0] = 0.5;   // own x right
  imu.gyro_rad_s[1] = -1.5;  // own y forward
  imu.gyro_rad_s[2] = 2.25;
  imu.accel_m_s2[0] = 1.0;
  imu.accel_m_s2[1] = 2.0;
  imu.accel_m_s2[2] = 9.75;
  publisher_->publish(imu);

  auto got = take_serialized(reader);
  ASSERT_EQ(got.size(), 1u);

  const double rp = 0.0175 * 0.0175;
  const double h = 2.0 * M_PI / 180.0;
  double ocov[9], cov0[9];
  zeros(ocov, 9);
  zeros(cov0, 9);
  ocov[0] = rp;
  ocov[4] = rp;
  ocov[8] = h * h;
  CdrBuilder want;
  want.i32(1765000000).u32(123456789).str("sim0_imu_link");
  // Identity in the own frame is yaw +90° in REP-103 (ROS x forward points north): x, y, z, w.
  want.f64(0.0).f64(0.0).f64(std::sqrt(0.5)).f64(std::sqrt(0.5)).f64s(ocov, 9);
  // ROS x = own y, ROS y = -own x, z = z.
  want.f64(-1.5).f64(-0.5).f64(2.25).f64s(cov0, 9);
  want.f64(2.0).f64(-1.0).f64(9.75).f64s(cov0, 9);
  EXPECT_EQ(got[0].bytes, want.bytes());
  EXPECT_EQ(got[0].bytes.size(), 4u + 328u);
}

TEST_F(Ros2Twins, MagneticFieldIsTeslaInRep103Axes) {
  const auto& topics = domain_->ros2_topics("sim0");
  EXPECT_EQ(topics.mag.name(), "rt/sim0/imu/mag");
  dds::Reader<sensor_msgs_msg_dds__MagneticField_> reader(domain_->participant(), topics.mag,
                                                          bridge::qos_profiles::ros2_reader());
  compass_msg_RawMag mag{};
  mag.sample_time_ns = kStampNs;
  mag.field_measured_ut[0] = 99.0;  // the twin carries the calibrated field, not this
  mag.field_calibrated_ut[0] = 10.0;
  mag.field_calibrated_ut[1] = 20.0;
  mag.field_calibrated_ut[2] = -40.0;
  publisher_->publish(mag);
  auto got = take_serialized(reader);
  ASSERT_EQ(got.size(), 1u);
  double cov0[9];
  zeros(cov0, 9);
  CdrBuilder want;
  want.i32(1765000000).u32(123456789).str("sim0_imu_link");
  want.f64(20.0 * 1e-6).f64(-10.0 * 1e-6).f64(-40.0 * 1e-6).f64s(cov0, 9);
  EXPECT_EQ(got[0].bytes, want.bytes());
}

TEST_F(Ros2Twins, PressureAndTemperatureAreExactXcdr1) {
  const auto& topics = domain_->ros2_topics("sim0");
  EXPECT_EQ(topics.pressure.name(), "rt/sim0/pressure");
  EXPECT_EQ(topics.temperature.name(), "rt/sim0/temperature");
  dds::Reader<sensor_msgs_msg_dds__FluidPressure_> rp(domain_->participant(), topics.pressure,
                                                      bridge::qos_profiles::ros2_reader());
  dds::Reader<sensor_msgs_msg_dds__Temperature_> rt(domain_->participant(), topics.temperature,
                                                    bridge::qos_profiles::ros2_reader());
  compass_msg_Environment env{};
  env.sample_time_ns = kStampNs;
  env.pressure_pa = 100912.5;
  env.temperature_c = 23.5;
  publisher_->publish(env);
  auto p = take_serialized(rp);
  auto t = take_serialized(rt);
  ASSERT_EQ(p.size(), 1u);
  ASSERT_EQ(t.size(), 1u);
  CdrBuilder wp;
  wp.i32(1765000000).u32(123456789).str("sim0_imu_link").f64(100912.5).f64(0.0);
  CdrBuilder wt;
  wt.i32(1765000000).u32(123456789).str("sim0_imu_link").f64(23.5).f64(0.0);
  EXPECT_EQ(p[0].bytes, wp.bytes());
  EXPECT_EQ(t[0].bytes, wt.bytes());
}

TEST_F(Ros2Twins, ImuWithoutAttitudeMarksOrientationNotProvided) {
  dds::Reader<sensor_msgs_msg_dds__Imu_> reader(domain_->participant(), domain_->ros2_topics("sim0").imu,
                                                bridge::qos_profiles::ros2_reader());
  compass_msg_RawImu imu{};
  imu.sample_time_ns = kStampNs;
  publisher_->publish(imu);
  auto got = take_serialized(reader);
  ASSERT_EQ(got.size(), 1u);
  // orientation at payload offset 32 (after the 26-byte header padded to 8), covariance after it.
  EXPECT_EQ(test::cdr_f64_at(got[0].bytes, 32 + 24), 1.0);  // w of the identity placeholder
  EXPECT_EQ(test::cdr_f64_at(got[0].bytes, 64), -1.0);      // orientation_covariance_[0]
}

TEST_F(Ros2Twins, DiagnosticsIsExactXcdr1WithOneStatusPerDevice) {
  dds::Reader<diagnostic_msgs_msg_dds__DiagnosticArray_> reader(domain_->participant(), domain_->ros2_diagnostics(),
                                                                bridge::qos_profiles::ros2_reader());
  EXPECT_EQ(domain_->ros2_diagnostics().name(), "rt/diagnostics");
  compass_msg_DeviceStatus st{};
  st.link_state = compass_msg_STREAMING;
  st.calibration_state = compass_msg_LOADED;
  st.frames_ok = 1234;
  const int64_t before_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::system_clock::now().time_since_epoch()).count();
  publisher_->publish(st);
  auto got = take_serialized(reader);
  ASSERT_EQ(got.size(), 1u);
  ASSERT_GE(got[0].bytes.size(), 12u);
  int32_t sec = 0;
  uint32_t nanosec = 0;
  std::memcpy(&sec, got[0].bytes.data() + 4, 4);
  std::memcpy(&nanosec, got[0].bytes.data() + 8, 4);
  EXPECT_GE(sec * 1'000'000'000LL + nanosec, before_ns);  // stamped when written

  std::snprintf(st.device_id, sizeof st.device_id, "hostA/sim0");  // the publisher stamps its id
  const bridge::ros2::Diagnosis d = bridge::ros2::diagnose(st, "sim0");
  CdrBuilder want;
  want.i32(sec).u32(nanosec).str("");                      // header_: stamp_, frame_id_
  want.u32(1);                                             // status_: one device
  want.u8(0).str("compassd: sim0").str("streaming").str("hostA/sim0");  // level_ OK, name_, message_, hardware_id_
  want.u32(static_cast<uint32_t>(d.values.size()));
  for (const auto& [key, value] : d.values) want.str(key).str(value);
  // Cyclone pads the payload to 4 bytes and says how much in the encapsulation options' low bits.
  auto bytes = got[0].bytes;
  bytes.resize(bytes.size() - (bytes[3] & 3));
  bytes[3] &= static_cast<uint8_t>(~3);
  EXPECT_EQ(bytes, want.bytes());
}

TEST(Ros2Diagnostics, LevelComesFromLinkDivergenceAndCalibration) {
  namespace r2 = bridge::ros2;
  compass_msg_DeviceStatus st{};
  std::snprintf(st.device_id, sizeof st.device_id, "hostA/bow");
  st.link_state = compass_msg_STREAMING;
  st.calibration_state = compass_msg_FITTED;
  r2::Diagnosis d = r2::diagnose(st, "ship/bow");
  EXPECT_EQ(d.level, r2::kDiagnosticOk);
  EXPECT_EQ(d.message, "streaming");
  EXPECT_EQ(d.name, "compassd: ship/bow");
  EXPECT_EQ(d.hardware_id, "hostA/bow");

  st.calibration_state = compass_msg_NONE;
  d = r2::diagnose(st, "bow");
  EXPECT_EQ(d.level, r2::kDiagnosticWarn);
  EXPECT_EQ(d.message, "not calibrated");

  st.divergence_warning = true;
  st.divergence_deg = 12.5;
  d = r2::diagnose(st, "bow");
  EXPECT_EQ(d.level, r2::kDiagnosticWarn);
  EXPECT_EQ(d.message, "host and device attitude differ by 12.5 deg; not calibrated");

  st.link_state = compass_msg_DISCONNECTED;
  std::snprintf(st.last_error, sizeof st.last_error, "read: EIO");
  d = r2::diagnose(st, "bow");
  EXPECT_EQ(d.level, r2::kDiagnosticError);
  EXPECT_EQ(d.message.rfind("disconnected: read: EIO; ", 0), 0u) << d.message;

  st = compass_msg_DeviceStatus{};
  st.link_state = compass_msg_STALE;
  st.calibration_state = compass_msg_LOADED;
  EXPECT_EQ(r2::diagnose(st, "bow").level, r2::kDiagnosticStale);
  st.link_state = compass_msg_HANDSHAKE;
  EXPECT_EQ(r2::diagnose(st, "bow").level, r2::kDiagnosticWarn);
  st.link_state = compass_msg_STREAMING;
  st.duplicate_device_id = true;
  EXPECT_EQ(r2::diagnose(st, "bow").level, r2::kDiagnosticError);
}

TEST(Ros2Diagnostics, CountersAreKeyValuesByTheirIdlNames) {
  compass_msg_DeviceStatus st{};
  std::snprintf(st.device_id, sizeof st.device_id, "hostA/bow");
  st.link_state = compass_msg_STREAMING;
  st.frames_ok = 98765;
  st.crc_errors = 3;
  st.link_load = 0.5;
  st.in_run_calibration = compass_msg_IN_RUN_CONVERGED;
  const auto d = bridge::ros2::diagnose(st, "bow");
  std::map<std::string, std::string> kv(d.values.begin(), d.values.end());
  EXPECT_EQ(kv.size(), d.values.size()) << "a key twice";
  EXPECT_EQ(kv.count("device_id"), 0u) << "the id is the hardware_id, not a value";
  EXPECT_EQ(kv["frames_ok"], "98765");
  EXPECT_EQ(kv["crc_errors"], "3");
  EXPECT_EQ(kv["link_load"], "0.5");
  EXPECT_EQ(kv["link_state"], "STREAMING");
  EXPECT_EQ(kv["in_run_calibration"], "CONVERGED");
  EXPECT_EQ(kv["duplicate_device_id"], "false");
  EXPECT_EQ(kv.count("sequence_gaps"), 1u);
  EXPECT_EQ(d.values.front().first, "device_time_us");  // IDL order
}

// The Imu's orientation comes from the configured source only, whichever attitude arrived last;
// until that source has spoken, the orientation is "not provided".
TEST_F(Ros2Twins, ImuOrientationAlwaysComesFromTheConfiguredSource) {
  for (const auto source : {bridge::Ros2OrientationSource::kHost, bridge::Ros2OrientationSource::kDevice}) {
    bridge::DevicePublisherSettings ps;
    ps.device_id = "hostA/sim1";
    ps.ros2_namespace = "sim1";
    ps.ros2_orientation_source = source;
    auto pub = std::make_unique<bridge::DevicePublisher>(*domain_, ps);
    dds::Reader<sensor_msgs_msg_dds__Imu_> reader(domain_->participant(), domain_->ros2_topics("sim1").imu,
                                                  bridge::qos_profiles::ros2_reader());
    // Heading 10° from the host, 50° from the device: -h about up, scalar first.
    auto attitude = [](compass_msg_Source src, double heading_deg) {
      compass_msg_Attitude a{};
      a.source = src;
      a.q_body_to_enu[0] = std::cos(-heading_deg * M_PI / 360.0);
      a.q_body_to_enu[3] = std::sin(-heading_deg * M_PI / 360.0);
      a.heading_accuracy_deg = 1.0;
      return a;
    };
    const compass_msg_Source mine = source == bridge::Ros2OrientationSource::kHost ? compass_msg_HOST : compass_msg_DEVICE;
    const compass_msg_Source other = mine == compass_msg_HOST ? compass_msg_DEVICE : compass_msg_HOST;
    const double mine_deg = mine == compass_msg_HOST ? 10.0 : 50.0, other_deg = mine == compass_msg_HOST ? 50.0 : 10.0;
    std::vector<sensor_msgs_msg_dds__Imu_> got;
    auto publish_imu = [&] {
      compass_msg_RawImu imu{};
      imu.sample_time_ns = kStampNs + static_cast<int64_t>(got.size());
      pub->publish(imu);
      const std::size_t want = got.size() + 1;
      test::eventually([&] {
        reader.take_each([&](const sensor_msgs_msg_dds__Imu_& m, const dds_sample_info_t&) {
          got.push_back(m);
          got.back().header_.frame_id_ = nullptr;  // points into the loan
        });
        return got.size() >= want;
      });
    };
    pub->publish(attitude(other, other_deg));  // only the other source so far
    publish_imu();
    pub->publish(attitude(mine, mine_deg));
    publish_imu();
    pub->publish(attitude(other, other_deg));  // the other one arrived last
    publish_imu();
    ASSERT_EQ(got.size(), 3u);
    EXPECT_EQ(got[0].orientation_covariance_[0], -1.0) << "the configured source has not spoken yet";
    // Own heading h is REP-103 yaw 90° - h: z = sin(yaw / 2), w = cos(yaw / 2).
    const double yaw = (90.0 - mine_deg) * M_PI / 180.0;
    for (std::size_t i = 1; i < got.size(); ++i) {
      EXPECT_NEAR(got[i].orientation_.z_, std::sin(yaw / 2), 1e-12) << "sample " << i;
      EXPECT_NEAR(got[i].orientation_.w_, std::cos(yaw / 2), 1e-12) << "sample " << i;
      EXPECT_GT(got[i].orientation_covariance_[0], 0.0);
    }
  }
}

TEST(Ros2Conversion, HeadingBecomesRep103Yaw) {
  // Heading 30° (clockwise from north) is a rotation of -30° about up in the own frame; REP-103
  // yaw is counter-clockwise from east, so the same attitude is yaw 60°.
  const double half = -30.0 * M_PI / 180.0 / 2.0;
  const double q[4] = {std::cos(half), 0.0, 0.0, std::sin(half)};
  const auto r = bridge::ros2::orientation_to_ros_xyzw(q);
  EXPECT_NEAR(r[0], 0.0, 1e-12);
  EXPECT_NEAR(r[1], 0.0, 1e-12);
  EXPECT_NEAR(r[2], std::sin(30.0 * M_PI / 180.0), 1e-12);
  EXPECT_NEAR(r[3], std::cos(30.0 * M_PI / 180.0), 1e-12);

  // Roll: own right side down (about +y forward) is a positive ROS roll about x forward.
  const double hr = 10.0 * M_PI / 180.0 / 2.0;
  const double qr[4] = {std::cos(hr), 0.0, std::sin(hr), 0.0};
  const auto rr = bridge::ros2::orientation_to_ros_xyzw(qr);
  // Expected: yaw 90° then roll 10° about the ROS body x: q = qz(90°) ⊗ qx(10°).
  const double c = std::sqrt(0.5);
  const double ex[4] = {c * std::sin(hr), c * std::sin(hr), c * std::cos(hr), c * std::cos(hr)};  // x,y,z,w
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(rr[i], ex[i], 1e-12) << i;
}

TEST(Ros2Conversion, StampsAndFrameIds) {
  const auto t = bridge::ros2::ros_time(-1);
  EXPECT_EQ(t.sec_, -1);
  EXPECT_EQ(t.nanosec_, 999999999u);
  EXPECT_EQ(bridge::ros2::frame_id_for("ship/bow"), "ship_bow_imu_link");
  const double v[3] = {1, 2, 3};
  const auto r = bridge::ros2::to_rep103(v);
  EXPECT_EQ(r[0], 2);
  EXPECT_EQ(r[1], -1);
  EXPECT_EQ(r[2], 3);
}

}  // namespace
}  // namespace compass
