// Runs build/bin/compass-decode on a stream made of the golden vectors (plus garbage in front and
// a cut-off frame at the end) and checks stdout, stderr and the exit codes against the issue's
// contract and against the library decoder on the same bytes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "golden.hpp"

namespace {

using namespace compass::protocol;
using namespace compass::protocol::testing;
using nlohmann::json;

const std::string kDecode = std::string(COMPASS_BIN_DIR) + "/compass-decode";

struct DecodeRun {
  int exit_code = -1;
  std::vector<std::string> out_lines;
  std::string err;
};

std::vector<std::string> lines_of(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

DecodeRun run(const std::string& args) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string out = (dir / ("decode_out_" + std::to_string(::getpid()))).string();
  const std::string err = (dir / ("decode_err_" + std::to_string(::getpid()))).string();
  DecodeRun r;
  const int status = std::system((kDecode + " " + args + " >" + out + " 2>" + err).c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out_lines = lines_of(out);
  r.err = read_all(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

class CompassDecode : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(std::filesystem::exists(kDecode)) << kDecode;
    std::string error;
    golden_ = read_golden(golden_path(), &error);
    ASSERT_TRUE(error.empty()) << error;
    stream_ = {'x', 'y', 'z'};  // bytes before the first delimiter
    for (const auto& g : golden_) stream_.insert(stream_.end(), g.wire.begin(), g.wire.end());
    const auto& last = golden_.front().wire;  // a cut-off DEVICE_INFO at the end
    stream_.insert(stream_.end(), last.begin(), last.begin() + 20);
    path_ = (std::filesystem::temp_directory_path() / ("golden_stream_" + std::to_string(::getpid()) + ".bin")).string();
    std::ofstream(path_, std::ios::binary).write(reinterpret_cast<const char*>(stream_.data()), stream_.size());
  }
  void TearDown() override { std::filesystem::remove(path_); }

  std::vector<GoldenVector> golden_;
  std::vector<std::uint8_t> stream_;
  std::string path_;
};

TEST_F(CompassDecode, OneJsonLinePerAcceptedMessageWithProtocolNames) {
  const DecodeRun r = run(path_);
  EXPECT_EQ(r.exit_code, 0);
  std::vector<std::string> want_types;
  for (const auto& g : golden_)
    if (g.expect == "ok") {
      Decoder dec;
      dec.feed(g.wire.data(), g.wire.size(), [&](const Message& m) { want_types.push_back(message_type_name(m.type())); });
    }
  ASSERT_EQ(r.out_lines.size(), want_types.size());
  const std::set<std::string> header = {"type", "proto_major", "proto_minor", "seq", "flags", "t_dev_us"};
  for (std::size_t i = 0; i < r.out_lines.size(); ++i) {
    const json j = json::parse(r.out_lines[i]);  // throws (fails the test) on anything but JSON
    ASSERT_TRUE(j.is_object());
    EXPECT_EQ(j.at("type"), want_types[i]);
    for (const auto& k : header) EXPECT_TRUE(j.contains(k)) << k << " in " << r.out_lines[i];
    EXPECT_TRUE(j.contains("recv_offset"));
  }
}

TEST_F(CompassDecode, CountersOnStderrMatchTheLibraryDecoder) {
  const DecodeRun r = run(path_);
  ASSERT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  const json c = json::parse(r.err);
  Decoder dec;
  dec.feed(stream_.data(), stream_.size(), [](const Message&) {});
  dec.finish();
  const auto& want = dec.counters();
  EXPECT_EQ(c.at("bytes"), want.bytes);
  EXPECT_EQ(c.at("frames_ok"), want.frames_ok);
  EXPECT_EQ(c.at("crc_errors"), want.crc_errors);
  EXPECT_EQ(c.at("cobs_errors"), want.cobs_errors);
  EXPECT_EQ(c.at("short_frames"), want.short_frames);
  EXPECT_EQ(c.at("oversize"), want.oversize);
  EXPECT_EQ(c.at("unknown_type"), want.unknown_type);
  EXPECT_EQ(c.at("bad_version"), want.bad_version);
  EXPECT_EQ(c.at("seq_gaps"), want.seq_gaps);
  EXPECT_EQ(c.at("frames_lost"), want.frames_lost);
  EXPECT_EQ(c.at("skipped_bytes"), 3u);
  EXPECT_EQ(c.at("truncated_tail"), 1u);
  // The golden file's bad vectors, one each (four short ones: SHORT_PAYLOAD, SHORT_FRAME and the
  // two short CALIBRATION payloads of 1.1).
  EXPECT_EQ(c.at("crc_errors"), 1u);
  EXPECT_EQ(c.at("cobs_errors"), 1u);
  EXPECT_EQ(c.at("short_frames"), 4u);
  EXPECT_EQ(c.at("unknown_type"), 1u);
  EXPECT_EQ(c.at("bad_version"), 1u);
  EXPECT_EQ(c.size(), 12u);
  int with_crc = 0;
  for (const auto& [key, value] : c.items()) with_crc += key.find("crc") != std::string::npos;
  EXPECT_EQ(with_crc, 1);
}

TEST_F(CompassDecode, StdinDashAndNoArgumentReadTheSameStream) {
  const DecodeRun file = run(path_);
  const DecodeRun dash = run("- < " + path_);
  const DecodeRun none = run("< " + path_);
  EXPECT_EQ(dash.exit_code, 0);
  EXPECT_EQ(dash.out_lines, file.out_lines);
  EXPECT_EQ(none.out_lines, file.out_lines);
  EXPECT_EQ(dash.err, file.err);
}

TEST_F(CompassDecode, SiValuesOnlyAfterDeviceInfoAndFloatsRoundTrip) {
  // RAW_IMU before any DEVICE_INFO: counts only. Then DEVICE_INFO, then RAW_IMU again: SI too.
  auto find = [&](const std::string& name) {
    for (const auto& g : golden_)
      if (g.name == name) return g.wire;
    return std::vector<std::uint8_t>{};
  };
  std::vector<std::uint8_t> s;
  for (const char* name : {"RAW_IMU", "ATTITUDE", "DEVICE_INFO", "RAW_IMU", "RAW_MAG", "ENVIRONMENT", "ATTITUDE",
                           "ATTITUDE_EDGE", "CALIBRATION_EDGE", "CALIBRATION_MINOR0"}) {
    const auto w = find(name);
    s.insert(s.end(), w.begin(), w.end());
  }
  const std::string path = path_ + ".si";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(s.data()), s.size());
  const DecodeRun r = run(path);
  std::filesystem::remove(path);
  ASSERT_EQ(r.out_lines.size(), 10u);
  std::vector<json> j;
  for (const auto& l : r.out_lines) j.push_back(json::parse(l));
  EXPECT_FALSE(j[0].contains("acc_m_s2"));
  EXPECT_FALSE(j[1].contains("q_wxyz"));
  EXPECT_TRUE(j[0].contains("acc_counts"));
  const DeviceInfo info = sample_device_info();
  ASSERT_TRUE(j[3].contains("acc_m_s2"));
  EXPECT_EQ(j[3]["acc_m_s2"][0].get<double>(), -32768.0 * static_cast<double>(info.acc_m_s2_per_count));
  EXPECT_EQ(j[3]["gyro_rad_s"][2].get<double>(), 256.0 * static_cast<double>(info.gyro_rad_s_per_count));
  EXPECT_DOUBLE_EQ(j[3]["temp_c"].get<double>(), 25.5);
  EXPECT_EQ(j[4]["mag_ut"][1].get<double>(), -1203.0 * static_cast<double>(info.mag_ut_per_count));
  EXPECT_DOUBLE_EQ(j[5]["pressure_pa"].get<double>(), 101325.0);
  EXPECT_NEAR(j[6]["q_wxyz"][0].get<double>(), std::sqrt(0.5), 1e-4);
  EXPECT_TRUE(j[7]["heading_accuracy_rad"].is_null());  // 0xFFFF = unknown -> NaN -> null
  // Floats round-trip: the printed DEVICE_INFO scale parses back to the very same float.
  EXPECT_EQ(static_cast<float>(j[2]["gyro_rad_s_per_count"].get<double>()), info.gyro_rad_s_per_count);
  EXPECT_EQ(static_cast<float>(j[2]["mag_ut_per_count"].get<double>()), info.mag_ut_per_count);
  const CalibrationModel edge = sample_calibration(true);
  EXPECT_TRUE(j[8]["fit_residual_ut"].is_null());  // NaN
  EXPECT_EQ(static_cast<float>(j[8]["hard_iron_ut"][1].get<double>()), edge.hard_iron_ut[1]);  // denormal
  EXPECT_EQ(static_cast<float>(j[8]["soft_iron"][0].get<double>()), edge.soft_iron[0]);
  // The 1.1 fields: printed as sent, and a 1.0 frame shows the defaults the codec filled in.
  EXPECT_EQ(static_cast<float>(j[8]["acc_misalignment"][1].get<double>()), edge.acc_misalignment[1]);
  EXPECT_TRUE(j[8]["gyro_matrix"][4].is_null());  // NaN
  EXPECT_EQ(static_cast<float>(j[8]["gyro_bias_tempco_rad_s_per_c"][0].get<double>()), edge.gyro_bias_tempco_rad_s_per_c[0]);
  EXPECT_EQ(j[9]["proto_minor"], 0);
  ASSERT_EQ(j[9]["gyro_matrix"].size(), 9u);
  EXPECT_EQ(j[9]["gyro_matrix"][0].get<double>(), 1.0);
  EXPECT_EQ(j[9]["gyro_matrix"][1].get<double>(), 0.0);
  EXPECT_EQ(j[9]["acc_bias_tempco_m_s2_per_c"][2].get<double>(), 0.0);
  EXPECT_EQ(j[9]["reference_temperature_c"].get<double>(), 25.0);
  // Receiver state is only under recv_* keys: everything else is a pure function of the frame,
  // so the same frame decoded at another offset prints the same non-recv_ fields.
  auto strip = [](json x) {
    for (auto it = x.begin(); it != x.end();)
      it = it.key().rfind("recv_", 0) == 0 ? x.erase(it) : std::next(it);
    return x;
  };
  EXPECT_NE(j[6]["recv_offset"], j[1]["recv_offset"]);
  json a = strip(j[6]), b = strip(j[1]);
  a.erase("q_wxyz");
  a.erase("heading_accuracy_rad");
  EXPECT_EQ(a, b);  // same ATTITUDE frame: identical apart from the SI fields gained from DEVICE_INFO
}

TEST_F(CompassDecode, ExitCodes) {
  EXPECT_EQ(run("/nonexistent/compass.bin").exit_code, 2);
  EXPECT_EQ(run(std::filesystem::temp_directory_path().string()).exit_code, 2);  // a directory
  EXPECT_EQ(run("a b").exit_code, 64);
  EXPECT_EQ(run("--bogus").exit_code, 64);
  const DecodeRun empty = run("< /dev/null");
  EXPECT_EQ(empty.exit_code, 0);
  EXPECT_TRUE(empty.out_lines.empty());
  EXPECT_EQ(json::parse(empty.err).at("bytes"), 0u);
  // Pure garbage is stream content too: exit 0, counted.
  const std::string junk = path_ + ".junk";
  std::ofstream(junk, std::ios::binary) << std::string(1000, '\x55') << '\0' << std::string(400, '\x66') << '\0';
  const DecodeRun g = run(junk);
  std::filesystem::remove(junk);
  EXPECT_EQ(g.exit_code, 0);
  EXPECT_TRUE(g.out_lines.empty());
  const json c = json::parse(g.err);
  EXPECT_EQ(c.at("skipped_bytes"), 1000u);
  EXPECT_EQ(c.at("oversize"), 1u);
}

}  // namespace
