// compass-ctl calibration save/load against compassd --simulate: the saved file holds the model the
// device publishes; a changed model loaded back is checked, sent, stored and then reported by the
// device; an implausible one is refused before anything is sent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "test_env.hpp"

using namespace compass::test;
using namespace std::chrono_literals;

namespace {
struct Ctl {
  int status;
  std::string out, err;
};

Ctl ctl(const std::string& dir, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {kBin + "/compass-ctl", "--timeout", "10"};
  argv.insert(argv.end(), args.begin(), args.end());
  ChildProcess p(argv, dir + "/ctl.out", dir + "/ctl.err", {{"CYCLONEDDS_URI", kLoopback}});
  const auto st = p.wait(30s);
  return {st ? WEXITSTATUS(*st) : -1, read_file(dir + "/ctl.out"), read_file(dir + "/ctl.err")};
}
}  // namespace

TEST(CtlCalibrationFile, SaveLoadRoundTripThroughTheDevice) {
  const std::string dir = scratch_dir("ctl-calibration");
  const std::string host = "ctl" + std::to_string(getpid());  // apart from other runs on the domain
  ChildProcess daemon({kBin + "/compassd", "--simulate", "1", "--commands", "--hostname", host}, dir + "/compassd.out",
                      dir + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
  ASSERT_GT(daemon.pid(), 0);

  const Ctl saved = ctl(dir, {"calibration", "save", host + "/sim0", dir + "/a.json"});
  ASSERT_EQ(saved.status, 0) << saved.out << saved.err << read_file(dir + "/compassd.err");
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir + "/a.json"));
  EXPECT_EQ(j["format"], "compassd-calibration-1");
  EXPECT_EQ(j["device_id"], host + "/sim0");
  ASSERT_EQ(j["model"]["soft_iron"].size(), 9u);

  // An implausible model never reaches the device.
  j["model"]["coverage"] = 7;
  std::ofstream(dir + "/bad.json") << j.dump();
  const Ctl bad = ctl(dir, {"calibration", "load", "sim0", dir + "/bad.json", "--yes"});
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("not fit to send: coverage"), std::string::npos) << bad.err;
  EXPECT_EQ(bad.out.find("ACK"), std::string::npos) << bad.out;

  // A changed model goes in, is stored and is what the device then reports (by name, too).
  j["model"]["coverage"] = 0.9;
  j["model"]["hard_iron_ut"] = {3.25, -1.5, 0.75};
  j["calibration_id"] = "00c0ffee";
  std::ofstream(dir + "/b.json") << j.dump();
  const Ctl load = ctl(dir, {"calibration", "load", "sim0", dir + "/b.json", "--yes"});
  ASSERT_EQ(load.status, 0) << load.out << load.err;
  EXPECT_NE(load.out.find("calibration 00c0ffee in use and stored on the device"), std::string::npos) << load.out;

  const Ctl again = ctl(dir, {"calibration", "save", "sim0", dir + "/c.json"});
  ASSERT_EQ(again.status, 0) << again.err;
  const nlohmann::json c = nlohmann::json::parse(std::ifstream(dir + "/c.json"));
  EXPECT_EQ(c["calibration_id"], "00c0ffee");
  EXPECT_DOUBLE_EQ(c["model"]["hard_iron_ut"][0].get<double>(), 3.25);  // float on the wire, exact here
  EXPECT_DOUBLE_EQ(c["model"]["hard_iron_ut"][1].get<double>(), -1.5);

  // Without --yes and without a terminal nothing is sent.
  const Ctl asked = ctl(dir, {"calibration", "load", "sim0", dir + "/a.json"});
  EXPECT_EQ(asked.status, 1);
  EXPECT_NE(asked.err.find("use --yes"), std::string::npos) << asked.err;
  std::filesystem::remove_all(dir);
}
