// compass-calibrate on recorded samples (--from: compass-echo --json lines): a good tumble passes
// and recovers the distortion, a level turn fails with its reason, hostile lines are counted.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../fusion/synthetic.hpp"

#include "run_command.hpp"

namespace {

struct CmdResult {
  int status{-1};
  std::string out;
};

CmdResult run(const std::string& args) {
  const auto c = compass::test::run_command(std::string(COMPASS_BIN_DIR) + "/compass-calibrate " + args + " 2>/dev/null");
  CmdResult r;
  r.status = c.exit_code;
  r.out = c.out;
  return r;
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "compass_calibrate_" + std::to_string(::getpid()) + "_" + name;
}

void write_echo_lines(const std::string& path, const synth::Recording& rec, bool garbage) {
  std::ofstream f(path);
  std::size_t j = 0;
  for (const auto& s : rec.imu) {
    while (j < rec.mag.size() && rec.mag[j].time_us <= s.time_us) {
      nlohmann::json m{{"topic", "raw_mag"}, {"device_id", "host/sim0"}, {"device_time_us", rec.mag[j].time_us},
                       {"field_measured_ut", rec.mag[j].mag_ut}, {"calibrated", false}};
      f << m.dump() << "\n";
      ++j;
    }
    nlohmann::json i{{"topic", "raw_imu"}, {"device_id", "host/sim0"}, {"device_time_us", s.time_us},
                     {"accel_m_s2", s.acc_m_s2}, {"gyro_rad_s", s.gyro_rad_s}};
    f << i.dump() << "\n";
  }
  if (garbage) {
    f << "not json\n{\"topic\":\"raw_mag\",\"device_id\":\"host/sim0\",\"device_time_us\":1}\n";
    nlohmann::json other{{"topic", "raw_mag"}, {"device_id", "host/other"}, {"device_time_us", 5},
                         {"field_measured_ut", {1e6, 0, 0}}};
    f << other.dump() << "\n";
  }
}

}  // namespace

TEST(CompassCalibrate, ATumbleFromAFilePassesAndRecoversTheDistortion) {
  const Eigen::Vector3d hard(25, -14, 40), bias(0.003, -0.004, 0.002);
  const synth::Recording rec = synth::tumble_recording(90, synth::distortion(), hard, bias, 0.1, 41);
  const std::string file = temp_path("tumble.jsonl"), svg = temp_path("plot.svg"), saved = temp_path("model.json");
  write_echo_lines(file, rec, true);
  const CmdResult r = run("--from " + file + " --device sim0 --json --plot " + svg + " --save " + saved);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["pass"].get<bool>());
  EXPECT_EQ(j["device_id"], "sim0");
  EXPECT_EQ(j["mag_samples"].get<std::size_t>(), rec.mag.size());  // host/other and bad lines not used
  const auto hi = j["model"]["hard_iron_ut"];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(hi[std::size_t(i)].get<double>(), hard[i], 0.2);
  EXPECT_GT(j["heading_change_rms_deg"].get<double>(), 1.0);
  EXPECT_LT(j["residual_ut"].get<double>(), 0.3);
  // A hand tumble has no six faces: the report says so and names the faces missing.
  EXPECT_EQ(j["accelerometer_method"], "tumble rests");
  EXPECT_FALSE(j["six_face_missing"].empty());
  EXPECT_TRUE(j["gyro_matrix_fitted"].is_boolean());
  std::ifstream p(svg);
  std::stringstream ss;
  ss << p.rdbuf();
  EXPECT_EQ(ss.str().rfind("<?xml", 0), 0u);
  EXPECT_NE(ss.str().find("<svg"), std::string::npos);
  EXPECT_NE(ss.str().find("</svg>"), std::string::npos);
  std::ifstream m(saved);
  const auto model = nlohmann::json::parse(m);
  EXPECT_EQ(model["calibration_id"], j["model"]["calibration_id"]);
  // The protocol 1.1 terms are in the saved model under their IDL names (identity/zero here: this
  // recording's fit does not estimate them).
  ASSERT_EQ(model["accel_misalignment"].size(), 9u);
  ASSERT_EQ(model["gyro_matrix"].size(), 9u);
  ASSERT_EQ(model["accel_bias_tempco_m_s2_per_c"].size(), 3u);
  ASSERT_EQ(model["gyro_bias_tempco_rad_s_per_c"].size(), 3u);
  EXPECT_TRUE(model["reference_temperature_c"].is_number());
  EXPECT_EQ(model["accel_misalignment"], j["model"]["accel_misalignment"]);
  std::remove(file.c_str());
  std::remove(svg.c_str());
  std::remove(saved.c_str());
}

TEST(CompassCalibrate, ALevelTurnFailsWithItsReason) {
  synth::Recording level;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(-i * 0.0025, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const std::uint64_t t = std::uint64_t(i + 1) * 5000;
    level.imu.push_back({t, {0, 0, 9.80665}, {0, 0, 0.5}});
    if (i % 2 == 0) level.mag.push_back({t, synth::a3(synth::distortion() * (r.transpose() * Eigen::Vector3d(0, 20, -44)))});
  }
  const std::string file = temp_path("level.jsonl");
  write_echo_lines(file, level, false);
  const CmdResult r = run("--from " + file + " --json");
  EXPECT_EQ(r.status, 1);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["pass"].get<bool>());
  bool plane = false;
  for (const auto& why : j["reasons"]) plane |= why.get<std::string>().find("plane") != std::string::npos;
  EXPECT_TRUE(plane) << r.out;
  EXPECT_EQ(j["applied"], "not applied: the quality check failed");
  std::remove(file.c_str());
}

TEST(CompassCalibrate, BadArguments) {
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("--from /nonexistent/file.jsonl").status, 2);
}
