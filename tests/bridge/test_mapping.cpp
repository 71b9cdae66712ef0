// Protocol frames -> LinkDecoder -> SampleMapper: counts to SI with DEVICE_INFO's scales, the
// calibration model on RAW_MAG, attitude angles, the 64-bit device time across the 32-bit wrap,
// and what is dropped (and counted) before the scales or the time anchor are known.
#include "protocol/time_unwrap.hpp"
#include "bridge/link_decoder.hpp"
#include "bridge/sample_mapper.hpp"
#include "protocol/codec.hpp"
#include "core/estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace compass {
namespace {

using namespace compass::protocol;
using bridge::MappedSample;

protocol::DeviceInfo test_info() {
  protocol::DeviceInfo d;
  d.fw_major = 1;
  d.fw_minor = 2;
  d.fw_patch = 3;
  d.fw_build_id = 0xabcdef01;
  for (int i = 0; i < 12; ++i) d.uid[i] = static_cast<uint8_t>(0x10 + i);
  d.boot_counter = 7;
  d.acc_m_s2_per_count = 9.80665f / 16384.0f;
  d.gyro_rad_s_per_count = static_cast<float>(M_PI / 180.0 / 32.0);
  d.imu_temp_c_per_count = 1.0f / 256.0f;
  d.mag_ut_per_count = 1.0f / 30.0f;
  d.pressure_pa_per_count = 1.0f / 64.0f;
  d.baro_temp_c_per_count = 1.0f / 100.0f;
  d.rates.imu_rate_chz = 22420;
  d.rates.mag_rate_chz = 10000;
  d.rates.info_period_ms = 5000;
  d.uart_baud = 230400;
  return d;
}

// Encodes messages as the device would and runs them through decoder and mapper.
class Pipeline {
 public:
  Pipeline() : mapper_(settings()) {}
  static bridge::SampleMapperSettings settings() {
    bridge::SampleMapperSettings s;
    s.device_id = "hostA/sim0";
    s.device_name = "sim0";
    s.hostname = "hostA";
    s.publisher = "hostA:42";
    s.port = "/dev/ttyUSB0";
    return s;
  }
  template <class T>
  std::vector<MappedSample> send(const T& payload, uint32_t t_dev_us, uint8_t flags = 0) {
    uint8_t buf[kMaxWireSize];
    const size_t n = encoder_.encode(payload, t_dev_us, buf, sizeof buf, flags);
    std::vector<MappedSample> out;
    decoder_.feed(std::span<const uint8_t>(buf, n), 1'000'000'000LL, [&](const Message& m) {
      out.push_back(mapper_.map(m, 1'000'000'000LL));
    });
    return out;
  }
  template <class T, class P>
  T one(const P& payload, uint32_t t_dev_us, uint8_t flags = 0) {
    auto v = send(payload, t_dev_us, flags);
    EXPECT_EQ(v.size(), 1u);
    EXPECT_TRUE(v.size() == 1 && std::holds_alternative<T>(v[0])) << "index " << (v.empty() ? -1 : int(v[0].index()));
    return v.size() == 1 && std::holds_alternative<T>(v[0]) ? std::get<T>(v[0]) : T{};
  }
  Encoder encoder_;
  bridge::LinkDecoder decoder_;
  bridge::SampleMapper mapper_;
};

TEST(Mapping, CountsBecomeSiWithTheDeviceInfoScales) {
  Pipeline p;
  // The first frame of a boot carries SEQ_RESTART (the encoder sets it): time is anchored at once.
  auto info = p.one<compass_msg_DeviceInfo>(test_info(), 100);
  EXPECT_STREQ(info.device_id, "hostA/sim0");
  EXPECT_STREQ(info.firmware_version, "1.2.3+abcdef01");
  EXPECT_STREQ(info.unique_id_hex, "101112131415161718191a1b");
  EXPECT_STREQ(info.publisher, "hostA:42");
  EXPECT_DOUBLE_EQ(info.imu_rate_hz, 224.2);
  EXPECT_DOUBLE_EQ(info.info_period_s, 5.0);
  EXPECT_FLOAT_EQ(static_cast<float>(info.accel_scale_m_s2), 9.80665f / 16384.0f);
  EXPECT_EQ(info.baro_temperature_scale_c, 0.01);  // the decimal the f32 on the wire stands for
  EXPECT_EQ(bridge::scale_from_f32(1.0f / 30.0f), 0.033333335);

  RawImu imu;
  imu.acc_counts[0] = 0;
  imu.acc_counts[1] = -8192;
  imu.acc_counts[2] = 16384;
  imu.gyro_counts[0] = 32;      // 1 °/s
  imu.gyro_counts[1] = -3200;   // -100 °/s
  imu.gyro_counts[2] = 32767;
  imu.temp_counts = 25 * 256 + 128;
  imu.saturation = kSatGyroZ;
  auto s = p.one<compass_msg_RawImu>(imu, 200);
  EXPECT_NEAR(s.accel_m_s2[1], -9.80665 / 2, 1e-6);
  EXPECT_NEAR(s.accel_m_s2[2], 9.80665, 1e-6);
  EXPECT_NEAR(s.gyro_rad_s[0], M_PI / 180.0, 1e-9);
  EXPECT_NEAR(s.gyro_rad_s[1], -100 * M_PI / 180.0, 1e-6);
  EXPECT_NEAR(s.gyro_rad_s[2], 32767.0 / 32.0 * M_PI / 180.0, 1e-5);
  EXPECT_DOUBLE_EQ(s.temperature_c, 25.5);
  EXPECT_EQ(s.saturation_flags, kSatGyroZ);
  EXPECT_EQ(s.device_time_us, 200u);
  EXPECT_EQ(s.host_receive_time_ns, 1'000'000'000LL);
  EXPECT_EQ(s.frame_seq, 1);

  RawMag mag;
  mag.mag_counts[0] = 600;   // 20 µT
  mag.mag_counts[1] = -300;
  mag.mag_counts[2] = -1200;
  mag.status = kMagStatusDataReady;
  auto m = p.one<compass_msg_RawMag>(mag, 300);
  EXPECT_NEAR(m.field_measured_ut[0], 20.0, 1e-5);
  EXPECT_NEAR(m.field_measured_ut[1], -10.0, 1e-5);
  EXPECT_NEAR(m.field_measured_ut[2], -40.0, 1e-5);
  EXPECT_FALSE(m.calibrated);  // no CALIBRATION yet: calibrated == measured
  EXPECT_EQ(m.field_calibrated_ut[2], m.field_measured_ut[2]);

  protocol::Environment env;
  env.pressure_counts = 101325 * 64;
  env.temp_counts = 2150;
  env.valid = kEnvPressureValid | kEnvTemperatureValid;
  auto e = p.one<compass_msg_Environment>(env, 400);
  EXPECT_DOUBLE_EQ(e.pressure_pa, 101325.0);
  EXPECT_DOUBLE_EQ(e.temperature_c, 21.5);
  EXPECT_NEAR(e.altitude_m, 0.0, 1e-9);
  env.pressure_counts = static_cast<int32_t>(89874.6 * 64);  // ISA 1000 m
  env.valid = kEnvPressureValid;
  e = p.one<compass_msg_Environment>(env, 500);
  EXPECT_NEAR(e.altitude_m, 1000.0, 1.0);
  EXPECT_TRUE(std::isnan(e.temperature_c));
  EXPECT_EQ(p.mapper_.counters().dropped_no_device_info, 0u);
}

TEST(Mapping, RawSamplesBeforeDeviceInfoAreDroppedAndCounted) {
  Pipeline p;
  Status st;
  st.uptime_us = 5'000'000'000ULL;  // attached mid-stream to a device up for 83 min
  p.send(protocol::Text{}, 1);       // first frame: SEQ_RESTART anchors at once in this encoder
  EXPECT_TRUE(p.send(RawImu{}, 2).size() == 1);
  EXPECT_EQ(p.mapper_.counters().dropped_no_device_info, 1u);
  p.one<compass_msg_DeviceInfo>(test_info(), 3);
  p.one<compass_msg_RawImu>(RawImu{}, 4);
  EXPECT_EQ(p.mapper_.counters().dropped_no_device_info, 1u);
}

TEST(Mapping, TelemetryWaitsForTheTimeAnchorWhenAttachedMidStream) {
  // A receiver attaching mid-stream sees no SEQ_RESTART: the high time bits are unknown until STATUS.
  Encoder enc(100);
  uint8_t buf[kMaxWireSize];
  auto frame = [&](auto payload, uint32_t t) {
    Message m{};
    m.set(payload);
    const size_t n = enc.encode_message(&m, t, 0, buf, sizeof buf);
    return std::vector<uint8_t>(buf, buf + n);
  };
  (void)frame(Text{}, 0);  // the encoder's first frame (SEQ_RESTART) is not seen by this receiver
  bridge::LinkDecoder dec;
  bridge::SampleMapper mapper(Pipeline::settings());
  std::vector<MappedSample> out;
  auto feed = [&](const std::vector<uint8_t>& bytes) {
    dec.feed(bytes, 0, [&](const Message& m) { out.push_back(mapper.map(m, 0)); });
  };
  const uint64_t uptime = 5'000'000'000ULL;  // > 2^32 µs
  feed(frame(test_info(), static_cast<uint32_t>(uptime - 10)));
  feed(frame(RawImu{}, static_cast<uint32_t>(uptime - 5)));
  EXPECT_EQ(mapper.counters().dropped_no_time_anchor, 1u);
  Status st;
  st.uptime_us = uptime;
  feed(frame(st, static_cast<uint32_t>(uptime)));
  feed(frame(RawImu{}, static_cast<uint32_t>(uptime + 4460)));
  ASSERT_EQ(out.size(), 4u);
  ASSERT_TRUE(std::holds_alternative<compass_msg_RawImu>(out[3]));
  EXPECT_EQ(std::get<compass_msg_RawImu>(out[3]).device_time_us, uptime + 4460);
  EXPECT_TRUE(std::holds_alternative<bridge::DeviceStatusUpdate>(out[2]));
  compass_msg_DeviceStatus ds{};
  mapper.fill_status(ds);
  EXPECT_EQ(ds.device_uptime_us, uptime);
  EXPECT_STREQ(ds.firmware_version, "1.2.3+abcdef01");
}

TEST(DeviceTime, UnwrapsAcrossTheWrapAndToleratesSmallStepsBack) {
  protocol::DeviceTimeUnwrapper u;
  u.restart(0xFFFF0000u);
  EXPECT_EQ(u.unwrap(0xFFFFF000u), 0xFFFFF000ull);
  EXPECT_EQ(u.unwrap(0x00000100u), 0x100000100ull);  // wrapped
  EXPECT_EQ(u.unwrap(0xFFFFFF00u), 0xFFFFFF00ull);   // an older sample after the wrap
  EXPECT_EQ(u.unwrap(0x00001000u), 0x100001000ull);
  EXPECT_EQ(u.state().wraps, 1u);
  for (uint64_t t = 0x100001000ull; t < 0x500000000ull; t += 0x20000000ull) {
    ASSERT_EQ(u.unwrap(static_cast<uint32_t>(t)), t);
  }
  u.anchor(0x7'0000'0010ull);  // STATUS says otherwise: trust it
  EXPECT_EQ(u.state().reanchors, 1u);
  EXPECT_EQ(u.unwrap(0x20u), 0x7'0000'0020ull);
  u.restart(5);  // reboot
  EXPECT_EQ(u.unwrap(10), 10u);
}

TEST(Mapping, CalibrationModelIsAppliedToTheMagnetometer) {
  Pipeline p;
  p.one<compass_msg_DeviceInfo>(test_info(), 1);
  Calibration cal;
  cal.model.calibration_id = 42;
  cal.model.hard_iron_ut[0] = 5.0f;
  cal.model.soft_iron[0] = 2.0f;  // x doubled
  const float c = std::sqrt(0.5f);
  cal.model.mag_to_imu_wxyz[0] = c;  // +90° about z: x -> y
  cal.model.mag_to_imu_wxyz[3] = c;
  auto published = p.one<compass_msg_Calibration>(cal, 2);
  EXPECT_EQ(published.calibration_id, 42u);
  EXPECT_EQ(published.hard_iron_ut[0], 5.0);
  RawMag mag;
  mag.mag_counts[0] = 450;  // 15 µT
  mag.mag_counts[2] = 300;  // 10 µT
  auto m = p.one<compass_msg_RawMag>(mag, 3);
  EXPECT_TRUE(m.calibrated);
  // (15 - 5) * 2 = 20 on x, rotated onto +y.
  EXPECT_NEAR(m.field_calibrated_ut[0], 0.0, 1e-5);
  EXPECT_NEAR(m.field_calibrated_ut[1], 20.0, 1e-5);
  EXPECT_NEAR(m.field_calibrated_ut[2], 10.0, 1e-5);
}

// compass/calibration says the state of the model it carries, from what the device did before it
// sent CALIBRATION, and again when a later STATUS changes it; a run under way or failed does not.
TEST(Mapping, CalibrationTopicCarriesTheStateOfItsModel) {
  Pipeline p;
  p.one<compass_msg_DeviceInfo>(test_info(), 1, kHeaderFlagSeqRestart);
  auto status = [&](CalibrationState state, uint32_t t) {
    Status st;
    st.uptime_us = t;
    st.calibration_state = state;
    p.one<bridge::DeviceStatusUpdate>(st, t);
  };
  auto calibration = [&](uint32_t id, uint32_t t) {
    Calibration cal;
    cal.model.calibration_id = id;
    return p.one<compass_msg_Calibration>(cal, t);
  };
  auto set_calibration_acked = [&](uint32_t t) {
    p.one<bridge::CommandAnswer>(Ack{7, MessageType::kSetCalibration, ResultCode::kOk}, t, kHeaderFlagReply);
  };
  EXPECT_EQ(calibration(42, 2).state, compass_msg_LOADED) << "at boot: the stored model";
  EXPECT_FALSE(p.mapper_.device_collecting()) << "no STATUS yet";
  status(CalibrationState::kLoaded, 3);
  EXPECT_FALSE(p.mapper_.take_calibration_update());
  EXPECT_FALSE(p.mapper_.device_collecting());

  status(CalibrationState::kCollecting, 4);  // a run on the device
  EXPECT_FALSE(p.mapper_.take_calibration_update()) << "the model in use has not changed";
  EXPECT_TRUE(p.mapper_.device_collecting());
  EXPECT_EQ(calibration(43, 5).state, compass_msg_FITTED);
  status(CalibrationState::kFitted, 6);
  EXPECT_FALSE(p.mapper_.device_collecting());
  EXPECT_FALSE(p.mapper_.take_calibration_update());
  status(CalibrationState::kLoaded, 7);  // CALIBRATION_STORE
  const auto stored = p.mapper_.take_calibration_update();
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->state, compass_msg_LOADED);
  EXPECT_EQ(stored->calibration_id, 43u);
  EXPECT_EQ(stored->device_time_us, 7u);
  EXPECT_FALSE(p.mapper_.take_calibration_update()) << "once per change";

  set_calibration_acked(8);
  EXPECT_EQ(calibration(44, 9).state, compass_msg_RECEIVED);
  status(CalibrationState::kFailed, 10);
  EXPECT_FALSE(p.mapper_.take_calibration_update());
  status(CalibrationState::kNone, 11);  // not about a model with an id: ignored
  EXPECT_FALSE(p.mapper_.take_calibration_update());
  set_calibration_acked(12);
  EXPECT_EQ(calibration(0, 13).state, compass_msg_NONE);
}

TEST(Mapping, CalibrationTopicCarriesTheProtocol11Fields) {
  Pipeline p;
  p.one<compass_msg_DeviceInfo>(test_info(), 1);
  Calibration cal;
  cal.model.calibration_id = 43;
  for (int i = 0; i < 9; ++i) {
    cal.model.acc_misalignment[i] = (i % 4 == 0 ? 1.0f : 0.0f) + 0.001f * float(i);
    cal.model.gyro_matrix[i] = (i % 4 == 0 ? 1.0f : 0.0f) - 0.002f * float(i);
  }
  for (int i = 0; i < 3; ++i) {
    cal.model.acc_bias_tempco_m_s2_per_c[i] = 0.001f * float(i + 1);
    cal.model.gyro_bias_tempco_rad_s_per_c[i] = -1e-5f * float(i + 1);
  }
  cal.model.reference_temperature_c = 31.5f;
  auto published = p.one<compass_msg_Calibration>(cal, 2);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(published.accel_misalignment[i], double(cal.model.acc_misalignment[i])) << i;
    EXPECT_EQ(published.gyro_matrix[i], double(cal.model.gyro_matrix[i])) << i;
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(published.accel_bias_tempco_m_s2_per_c[i], double(cal.model.acc_bias_tempco_m_s2_per_c[i]));
    EXPECT_EQ(published.gyro_bias_tempco_rad_s_per_c[i], double(cal.model.gyro_bias_tempco_rad_s_per_c[i]));
  }
  EXPECT_EQ(published.reference_temperature_c, 31.5);
}

TEST(Mapping, AttitudeAnglesFollowTheOwnConventions) {
  Pipeline p;
  p.one<compass_msg_DeviceInfo>(test_info(), 1);
  protocol::Attitude a;
  // Heading 30° clockwise from north: -30° about up.
  const double h = -30.0 * M_PI / 180.0 / 2;
  a.q_counts[0] = static_cast<int16_t>(std::lround(std::cos(h) * 16384));
  a.q_counts[3] = static_cast<int16_t>(std::lround(std::sin(h) * 16384));
  a.heading_accuracy_counts = 1745;  // 0.1745 rad ~ 10°
  a.flags = core::kFlagAtRest;
  auto s = p.one<compass_msg_Attitude>(a, 2);
  EXPECT_EQ(s.source, compass_msg_DEVICE);
  EXPECT_NEAR(s.heading_magnetic_deg, 30.0, 0.01);
  EXPECT_NEAR(s.roll_deg, 0.0, 1e-9);
  EXPECT_NEAR(s.pitch_deg, 0.0, 1e-9);
  EXPECT_NEAR(s.heading_accuracy_deg, 0.1745 * 180 / M_PI, 1e-6);
  EXPECT_TRUE(std::isnan(s.heading_true_deg));
  EXPECT_EQ(s.flags, static_cast<uint32_t>(compass_msg_ATTITUDE_AT_REST));
  const double n = std::hypot(std::hypot(s.q_body_to_enu[0], s.q_body_to_enu[1]), std::hypot(s.q_body_to_enu[2], s.q_body_to_enu[3]));
  EXPECT_NEAR(n, 1.0, 1e-12);

  p.mapper_.set_declination_deg(-35.0);
  a.heading_accuracy_counts = kHeadingAccuracyUnknown;
  s = p.one<compass_msg_Attitude>(a, 3);
  EXPECT_NEAR(s.heading_magnetic_deg, 30.0, 0.01);
  EXPECT_NEAR(s.heading_true_deg, 355.0, 0.01);
  EXPECT_TRUE(s.flags & compass_msg_ATTITUDE_TRUE_HEADING);
  // The quaternion is true-north ENU too: its heading is the true one.
  EXPECT_NEAR(bridge::euler_from_quaternion(s.q_body_to_enu).heading_deg, 355.0, 0.01);
  EXPECT_GE(s.q_body_to_enu[0], 0.0);
  EXPECT_TRUE(std::isnan(s.heading_accuracy_deg));
}

TEST(Mapping, EulerAnglesOfKnownRotations) {
  auto q_axis = [](double ax, double ay, double az, double deg) {
    const double h = deg * M_PI / 180 / 2;
    return std::array<double, 4>{std::cos(h), ax * std::sin(h), ay * std::sin(h), az * std::sin(h)};
  };
  auto e = bridge::euler_from_quaternion(q_axis(0, 1, 0, 20).data());  // right side down 20°
  EXPECT_NEAR(e.roll_deg, 20, 1e-9);
  EXPECT_NEAR(e.pitch_deg, 0, 1e-9);
  EXPECT_NEAR(e.heading_deg, 0, 1e-9);
  e = bridge::euler_from_quaternion(q_axis(1, 0, 0, 15).data());  // nose up 15°
  EXPECT_NEAR(e.pitch_deg, 15, 1e-9);
  EXPECT_NEAR(e.roll_deg, 0, 1e-9);
  e = bridge::euler_from_quaternion(q_axis(0, 0, 1, 90).data());  // +90° about up: facing west
  EXPECT_NEAR(e.heading_deg, 270, 1e-9);
  EXPECT_EQ(bridge::wrap_360(-0.0), 0.0);
  EXPECT_EQ(bridge::wrap_360(720.0), 0.0);
}

TEST(LinkDecoder, CountsDamageAndReportsEachKindOnce) {
  Encoder enc;
  bridge::LinkDecoder dec;
  uint8_t buf[kMaxWireSize];
  size_t frames = 0;
  auto sink = [&](const Message&) { ++frames; };
  for (int i = 0; i < 3; ++i) {
    const size_t n = enc.encode(RawImu{}, static_cast<uint32_t>(i), buf, sizeof buf);
    if (i == 1) buf[5] ^= 0x40;  // damage the second frame
    dec.feed(std::span<const uint8_t>(buf, n), 0, sink);
  }
  EXPECT_EQ(frames, 2u);
  EXPECT_EQ(dec.resyncs(), 1u);
  auto first = dec.take_new_error();
  ASSERT_TRUE(first.has_value());
  EXPECT_FALSE(dec.take_new_error().has_value());  // nothing new
  // A second CRC error is counted, but not reported again.
  const size_t n = enc.encode(RawImu{}, 9, buf, sizeof buf);
  buf[6] ^= 0x01;
  dec.feed(std::span<const uint8_t>(buf, n), 0, sink);
  EXPECT_EQ(dec.counters().crc_errors + dec.counters().cobs_errors + dec.counters().short_frames, 2u);
  compass_msg_DeviceStatus st{};
  dec.fill_status(st, 0);
  EXPECT_EQ(st.frames_ok, 2u);
  EXPECT_EQ(st.resyncs, 2u);
  EXPECT_GT(st.bytes_received, 0u);
  EXPECT_NE(std::string(st.last_error), "");
  dec.reconnected();
  EXPECT_EQ(dec.reconnects(), 1u);
}

TEST(LinkDecoder, LinkLoadIsBytesPerSecondOverLineCapacity) {
  bridge::LinkDecoderSettings s;
  s.baud = 230400;
  s.load_window_ns = 1'000'000'000;
  bridge::LinkDecoder dec(s);
  std::vector<uint8_t> zeros(2304, 0);  // delimiters only: no frames
  for (int i = 0; i < 5; ++i) dec.feed(zeros, i * 200'000'000LL, [](const Message&) {});
  // 5 × 2304 bytes within the last second = 11520 B/s of 23040 B/s.
  EXPECT_NEAR(dec.link_load(800'000'000LL), 0.5, 1e-9);
}

}  // namespace
}  // namespace compass

namespace compass {
namespace {

TEST(Mapping, WithStampsFromTheCallerNothingIsUnwrappedOrHeldBack) {
  bridge::SampleMapper mapper(Pipeline::settings());
  Message raw{};
  raw.set(RawImu{});
  raw.header.t_dev_us = 5;  // ignored: the caller's stamps win
  EXPECT_TRUE(std::holds_alternative<std::monostate>(mapper.map(raw, bridge::SampleStamps{1, 2, 3})));
  EXPECT_EQ(mapper.counters().dropped_no_device_info, 1u);
  Message info{};
  info.set(test_info());
  EXPECT_TRUE(std::holds_alternative<compass_msg_DeviceInfo>(mapper.map(info, bridge::SampleStamps{1, 2, 3})));
  raw.payload.raw_imu.acc_counts[2] = 16384;
  const auto out = mapper.map(raw, bridge::SampleStamps{9'000'000'000ULL, 20, 30});
  ASSERT_TRUE(std::holds_alternative<compass_msg_RawImu>(out));
  const auto& s = std::get<compass_msg_RawImu>(out);
  EXPECT_EQ(s.device_time_us, 9'000'000'000ULL);
  EXPECT_EQ(s.host_receive_time_ns, 20);
  EXPECT_EQ(s.sample_time_ns, 30);
  EXPECT_NEAR(s.accel_m_s2[2], 9.80665, 1e-6);
  EXPECT_STREQ(s.device_id, "hostA/sim0");
}

}  // namespace
}  // namespace compass

namespace compass {
namespace {

// Decoded frames are outside input: any bit pattern a valid CRC lets through must map without
// undefined behaviour (this runs under UBSan too) and give values a reader can recognise as bad.
TEST(Mapping, HostileValuesMapWithoutUndefinedBehaviour) {
  bridge::SampleMapper mapper(Pipeline::settings());
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  protocol::DeviceInfo d = test_info();
  d.acc_m_s2_per_count = nan;
  d.gyro_rad_s_per_count = inf;
  d.mag_ut_per_count = -0.0f;
  d.pressure_pa_per_count = std::numeric_limits<float>::max();
  d.reset_cause = static_cast<ResetCause>(200);
  d.estimator_id = static_cast<core::EstimatorId>(250);
  Message m{};
  m.set(d);
  ASSERT_TRUE(std::holds_alternative<compass_msg_DeviceInfo>(mapper.map(m, bridge::SampleStamps{})));

  RawImu imu;
  imu.acc_counts[0] = -32768;
  imu.gyro_counts[0] = 32767;
  m.set(imu);
  auto i = std::get<compass_msg_RawImu>(mapper.map(m, bridge::SampleStamps{}));
  EXPECT_TRUE(std::isnan(i.accel_m_s2[0]));
  EXPECT_TRUE(std::isinf(i.gyro_rad_s[0]));

  protocol::Environment env;
  env.pressure_counts = std::numeric_limits<int32_t>::min();
  env.valid = 0xFF;
  m.set(env);
  auto e = std::get<compass_msg_Environment>(mapper.map(m, bridge::SampleStamps{}));
  EXPECT_TRUE(std::isnan(e.altitude_m));  // negative pressure has no altitude

  protocol::Attitude a;
  for (auto& q : a.q_counts) q = 0;  // not a rotation at all
  a.flags = 0xFFFF;
  m.set(a);
  auto att = std::get<compass_msg_Attitude>(mapper.map(m, bridge::SampleStamps{}));
  EXPECT_EQ(att.q_body_to_enu[0], 1.0);  // replaced by identity
  for (auto& q : a.q_counts) q = -32768;
  m.set(a);
  att = std::get<compass_msg_Attitude>(mapper.map(m, bridge::SampleStamps{}));
  EXPECT_NEAR(att.q_body_to_enu[0], 0.5, 1e-12);  // normalised, w >= 0
  EXPECT_GE(att.heading_magnetic_deg, 0.0);
  EXPECT_LT(att.heading_magnetic_deg, 360.0);

  Status st;
  st.calibration_state = static_cast<protocol::CalibrationState>(77);
  m.set(st);
  mapper.map(m, bridge::SampleStamps{});
  compass_msg_DeviceStatus ds{};
  mapper.fill_status(ds);
  EXPECT_EQ(ds.calibration_state, compass_msg_FAILED);  // unknown state reported as FAILED, not cast

  Calibration cal;
  cal.model.calibration_id = 1;
  for (auto& q : cal.model.mag_to_imu_wxyz) q = 0;  // zero quaternion: treated as identity
  cal.model.soft_iron[0] = nan;
  m.set(cal);
  mapper.map(m, bridge::SampleStamps{});
  RawMag mag;
  mag.mag_counts[1] = 300;
  m.set(mag);
  auto rm = std::get<compass_msg_RawMag>(mapper.map(m, bridge::SampleStamps{}));
  EXPECT_TRUE(rm.calibrated);
  EXPECT_TRUE(std::isnan(rm.field_calibrated_ut[0]));

  Text t;
  t.length = 255;  // longer than the buffer: clipped
  m.set(t);
  auto txt = std::get<bridge::DeviceText>(mapper.map(m, bridge::SampleStamps{}));
  EXPECT_EQ(txt.text.size(), protocol::kMaxTextSize);
}

}  // namespace
}  // namespace compass

#include "bridge/command_mapping.hpp"
#include "bridge/enum_names.hpp"

namespace compass {
namespace {

// Every command kind becomes its protocol message here (compassd sends what this returns).
TEST(CommandMapping, EachKindBecomesItsProtocolMessage) {
  compass_msg_CommandRequest r{};
  std::string why;
  r.kind = compass_msg_SET_RATES;
  r.imu_rate_hz = 224.2;
  r.mag_rate_hz = 100;
  r.attitude_rate_hz = 50.004;  // rounded to centi-Hz
  r.environment_rate_hz = 1000;  // beyond 16 bits of centi-Hz: clamped
  r.status_rate_hz = 0;
  auto m = bridge::command_message(r, 0, &why);
  ASSERT_TRUE(m && m->get<protocol::SetRates>());
  const protocol::Rates& rates = m->get<protocol::SetRates>()->rates;
  EXPECT_EQ(rates.imu_rate_chz, 22420);
  EXPECT_EQ(rates.mag_rate_chz, 10000);
  EXPECT_EQ(rates.attitude_rate_chz, 5000);
  EXPECT_EQ(rates.environment_rate_chz, 65535);
  EXPECT_EQ(rates.status_rate_chz, 0);
  EXPECT_EQ(rates.info_period_ms, 5000);

  r = {};
  r.kind = compass_msg_SET_ESTIMATOR;
  r.estimator_id = 1;
  m = bridge::command_message(r, 0, &why);
  ASSERT_TRUE(m && m->get<protocol::SetEstimator>());
  EXPECT_EQ(m->get<protocol::SetEstimator>()->estimator_id, protocol::EstimatorId::kThesis);
  r.estimator_id = 3;
  EXPECT_FALSE(bridge::command_message(r, 0, &why));
  EXPECT_EQ(why, "estimator_id must be 0 (none), 1 (thesis) or 2 (ahrs)");

  r = {};
  r.kind = compass_msg_CALIBRATION_START;
  r.calibration_kind = 2;
  r.calibration_duration_s = 30;
  m = bridge::command_message(r, 0, &why);
  ASSERT_TRUE(m && m->get<protocol::StartCalibration>());
  EXPECT_EQ(m->get<protocol::StartCalibration>()->kind, protocol::CalibrationKind::kGyroBias);
  EXPECT_EQ(m->get<protocol::StartCalibration>()->duration_s, 30);
  for (uint8_t bad : {uint8_t{0}, uint8_t{4}}) {
    r.calibration_kind = bad;
    EXPECT_FALSE(bridge::command_message(r, 0, &why));
    EXPECT_EQ(why, "calibration_kind must be 1, 2 or 3");
  }

  r = {};
  r.kind = compass_msg_TIME_SYNC;
  m = bridge::command_message(r, 1'700'000'000'123'456ULL, &why);
  ASSERT_TRUE(m && m->get<protocol::TimeSync>());
  EXPECT_EQ(m->get<protocol::TimeSync>()->host_time_us, 1'700'000'000'123'456ULL);

  const std::pair<compass_msg_CommandKind, protocol::MessageType> plain[] = {
      {compass_msg_GET_INFO, protocol::MessageType::kGetInfo},
      {compass_msg_CALIBRATION_STORE, protocol::MessageType::kSaveParams},
      {compass_msg_REBOOT, protocol::MessageType::kReboot}};
  for (const auto& [kind, type] : plain) {
    r = {};
    r.kind = kind;
    m = bridge::command_message(r, 0, &why);
    ASSERT_TRUE(m) << bridge::enum_name(kind);
    EXPECT_EQ(m->type(), type) << bridge::enum_name(kind);
  }

  r = {};
  r.kind = compass_msg_SET_CALIBRATION;  // all zero: not a unit quaternion
  EXPECT_FALSE(bridge::command_message(r, 0, &why));
  EXPECT_EQ(why.rfind("calibration model refused: ", 0), 0u) << why;

  r.kind = static_cast<compass_msg_CommandKind>(42);
  EXPECT_FALSE(bridge::command_message(r, 0, &why));
  EXPECT_EQ(why, "unknown command kind 42");
}

TEST(CommandMapping, SetCalibrationRoundTripsAndRefusesInsaneModels) {
  protocol::CalibrationModel m;
  m.calibration_id = 77;
  m.hard_iron_ut[1] = -12.5f;
  m.soft_iron[4] = 1.25f;
  m.mag_to_imu_wxyz[0] = std::sqrt(0.5f);
  m.mag_to_imu_wxyz[3] = std::sqrt(0.5f);
  m.fit_residual_ut = std::numeric_limits<float>::quiet_NaN();
  m.coverage = 0.9f;
  compass_msg_CommandRequest r{};
  bridge::set_calibration_request(m, r);
  EXPECT_EQ(r.kind, compass_msg_SET_CALIBRATION);
  std::string why;
  auto back = bridge::calibration_from_request(r, &why);
  ASSERT_TRUE(back.has_value()) << why;
  EXPECT_EQ(back->calibration_id, 77u);
  EXPECT_EQ(back->hard_iron_ut[1], -12.5f);
  EXPECT_EQ(back->soft_iron[4], 1.25f);
  EXPECT_EQ(back->mag_to_imu_wxyz[3], std::sqrt(0.5f));
  EXPECT_TRUE(std::isnan(back->fit_residual_ut));

  auto bad = r;
  bad.soft_iron[0] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(bridge::calibration_from_request(bad, &why));
  EXPECT_EQ(why, "calibration model has a non-finite value");
  bad = r;
  bad.mag_to_imu_wxyz[0] = 0.0;
  EXPECT_FALSE(bridge::calibration_from_request(bad, &why));
  bad = r;
  bad.coverage = 1.5;
  EXPECT_FALSE(bridge::calibration_from_request(bad, &why));
  bad = r;
  bad.kind = compass_msg_REBOOT;
  EXPECT_FALSE(bridge::calibration_from_request(bad, &why));
}

TEST(CommandMapping, SetCalibrationCarriesTheProtocol11Fields) {
  protocol::CalibrationModel m;
  m.calibration_id = 78;
  for (int i = 0; i < 9; ++i) {
    m.acc_misalignment[i] = (i % 4 == 0 ? 1.0f : 0.0f) + 0.003f * float(i);
    m.gyro_matrix[i] = (i % 4 == 0 ? 1.0f : 0.0f) - 0.004f * float(i);
  }
  for (int i = 0; i < 3; ++i) {
    m.acc_bias_tempco_m_s2_per_c[i] = 0.002f * float(i + 1);
    m.gyro_bias_tempco_rad_s_per_c[i] = -2e-5f * float(i + 1);
  }
  m.reference_temperature_c = 18.75f;
  compass_msg_CommandRequest r{};
  bridge::set_calibration_request(m, r);
  std::string why;
  auto back = bridge::calibration_from_request(r, &why);
  ASSERT_TRUE(back.has_value()) << why;
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(back->acc_misalignment[i], m.acc_misalignment[i]) << i;
    EXPECT_EQ(back->gyro_matrix[i], m.gyro_matrix[i]) << i;
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(back->acc_bias_tempco_m_s2_per_c[i], m.acc_bias_tempco_m_s2_per_c[i]);
    EXPECT_EQ(back->gyro_bias_tempco_rad_s_per_c[i], m.gyro_bias_tempco_rad_s_per_c[i]);
  }
  EXPECT_EQ(back->reference_temperature_c, 18.75f);

  // A client that knows only the 1.0 fields leaves the new ones zero: identity and 25 °C reach the device.
  compass_msg_CommandRequest old{};
  old.kind = compass_msg_SET_CALIBRATION;
  old.calibration_id = 5;
  old.soft_iron[0] = old.soft_iron[4] = old.soft_iron[8] = 1;
  old.mag_to_imu_wxyz[0] = 1;
  old.accel_scale[0] = old.accel_scale[1] = old.accel_scale[2] = 1;
  auto legacy = bridge::calibration_from_request(old, &why);
  ASSERT_TRUE(legacy.has_value()) << why;
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(legacy->acc_misalignment[i], i % 4 == 0 ? 1.0f : 0.0f) << i;
    EXPECT_EQ(legacy->gyro_matrix[i], i % 4 == 0 ? 1.0f : 0.0f) << i;
  }
  EXPECT_EQ(legacy->reference_temperature_c, 25.0f);
  EXPECT_TRUE(bridge::only_protocol10_terms(*legacy));
  EXPECT_FALSE(bridge::only_protocol10_terms(*back));
  protocol::CalibrationModel tempco_only{};
  tempco_only.acc_bias_tempco_m_s2_per_c[1] = 0.001f;
  EXPECT_FALSE(bridge::only_protocol10_terms(tempco_only));

  auto bad = r;
  bad.gyro_matrix[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bridge::calibration_from_request(bad, &why));
  EXPECT_EQ(why, "calibration model has a non-finite value");
  bad = r;
  bad.accel_misalignment[0] = 1.2;
  EXPECT_FALSE(bridge::calibration_from_request(bad, &why));
  EXPECT_EQ(why, "accel_misalignment beyond 0.1 of identity");
  bad = r;
  bad.gyro_matrix[4] = -1.0;  // a mirrored axis
  EXPECT_FALSE(bridge::calibration_from_request(bad, &why));
  bad = r;
  bad.accel_bias_tempco_m_s2_per_c[1] = 0.5;
  EXPECT_FALSE(bridge::calibration_from_request(bad, &why));
  bad = r;
  bad.gyro_bias_tempco_rad_s_per_c[0] = 0.02;
  EXPECT_FALSE(bridge::calibration_from_request(bad, &why));
  bad = r;
  bad.reference_temperature_c = 300;
  EXPECT_FALSE(bridge::calibration_from_request(bad, &why));
  EXPECT_EQ(why, "reference_temperature_c outside -60..125");
}

}  // namespace
}  // namespace compass
