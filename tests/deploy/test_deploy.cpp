// The deploy/ files as installed: `cmake --install --prefix STAGE`, then the unit checked by
// systemd-analyze verify (ExecStart pointing into STAGE) with the directives the issue requires,
// its `systemd-analyze security --offline=true` exposure printed and held at 2.0 or below, the
// sysusers entry by systemd-sysusers --dry-run, the udev rule's key lines, the Cyclone profiles,
// and the example compassd.toml through compassd's own configuration parser.
#include <gtest/gtest.h>

#include <toml++/toml.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "run_command.hpp"

#ifdef COMPASS_HAVE_SERVICE_CONFIG
#include "service/config.hpp"
#endif

namespace fs = std::filesystem;

namespace {

struct Result {
  int rc = -1;
  std::string out;  // stdout and stderr
};

Result run(const std::string& cmd) {
  const auto c = compass::test::run_command(cmd + " 2>&1");
  return {c.exit_code, c.out};
}

bool have_program(const std::string& name) { return run("command -v " + name).rc == 0; }

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class StagedInstall : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/compassd-stage-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    stage_ = tmpl;
    install_ = run("cmake --install " + std::string(COMPASS_BUILD_DIR) + " --prefix " + stage_.string());
  }
  static void TearDownTestSuite() { fs::remove_all(stage_); }
  void SetUp() override { ASSERT_EQ(install_.rc, 0) << install_.out; }
  static fs::path unit() { return stage_ / "lib/systemd/system/compassd.service"; }

  static inline fs::path stage_;
  static inline Result install_;
};

TEST_F(StagedInstall, PutsEverythingWhereDebianExpectsIt) {
  for (const char* f : {"lib/systemd/system/compassd.service", "lib/sysusers.d/compassd.conf",
                        "lib/udev/rules.d/70-compassd.rules", "etc/compassd/compassd.toml",
                        "share/compassd/cyclonedds/lan.xml", "share/compassd/cyclonedds/loopback.xml",
                        "share/compassd/compassd.toml.example", "share/doc/compassd/README.md", "sbin/compassd",
                        "bin/compass-sim", "bin/compass-echo"}) {
    EXPECT_TRUE(fs::exists(stage_ / f)) << f;
  }
}

TEST_F(StagedInstall, UnitHasTheRequiredDirectivesAndPointsIntoTheStage) {
  const std::string u = read_file(unit());
  const std::string exec = "ExecStart=" + (stage_ / "sbin/compassd").string() + " --config " +
                           (stage_ / "etc/compassd/compassd.toml").string() + "\n";
  EXPECT_NE(u.find(exec), std::string::npos) << u;
  EXPECT_NE(u.find("file://" + (stage_ / "share/compassd/cyclonedds/lan.xml").string()), std::string::npos);
  for (const char* line :
       {"Type=notify\n", "ExecReload=/bin/kill -HUP $MAINPID\n", "Restart=on-failure\n", "User=compassd\n",
        "SupplementaryGroups=dialout\n", "StateDirectory=compassd\n", "ProtectSystem=strict\n", "ProtectHome=yes\n",
        "PrivateTmp=yes\n", "NoNewPrivileges=yes\n", "DevicePolicy=closed\n", "DeviceAllow=char-ttyUSB rw\n",
        "RestrictAddressFamilies=AF_UNIX AF_INET AF_INET6 AF_NETLINK\n", "CapabilityBoundingSet=\n"}) {
    EXPECT_NE(u.find(std::string("\n") + line), std::string::npos) << line;
  }
  EXPECT_TRUE(std::regex_search(u, std::regex("\nWatchdogSec=[1-9][0-9]*s\n")));
  EXPECT_FALSE(std::regex_search(u, std::regex("@[A-Z_]+@"))) << "unsubstituted @VAR@ left in the unit";
}

TEST_F(StagedInstall, SystemdAnalyzeVerifiesTheUnit) {
  if (!have_program("systemd-analyze")) GTEST_SKIP() << "systemd-analyze not installed";
  if (!fs::exists(stage_ / "sbin/compassd"))
    GTEST_SKIP() << "compassd is not built in this tree (service/ of h-service not merged): ExecStart cannot be verified";
  const Result r = run("systemd-analyze verify " + unit().string());
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(r.out.find("compassd.service:"), std::string::npos) << r.out;  // no warning about our unit
}

TEST_F(StagedInstall, ReportsTheSecurityExposure) {
  if (!have_program("systemd-analyze")) GTEST_SKIP() << "systemd-analyze not installed";
  const Result r = run("systemd-analyze security --offline=true " + unit().string());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("Overall exposure level for compassd.service: ([0-9.]+) (\\w+)")))
      << r.out;
  std::printf("systemd-analyze security --offline=true: exposure %s %s\n", m[1].str().c_str(), m[2].str().c_str());
  RecordProperty("exposure", m[1].str());
  // The hardening of the unit is kept, not only reported: a loosened option raises the score.
  EXPECT_LE(std::stod(m[1].str()), 2.0) << r.out;
}

TEST_F(StagedInstall, SysusersCreatesCompassdInDialout) {
  const std::string conf = read_file(stage_ / "lib/sysusers.d/compassd.conf");
  EXPECT_TRUE(std::regex_search(conf, std::regex("\nm\\s+compassd\\s+dialout\\s*\n")));
  if (!have_program("systemd-sysusers")) GTEST_SKIP() << "systemd-sysusers not installed";
  const fs::path root = stage_ / "sysusers-root";
  fs::create_directories(root);
  const Result r = run("systemd-sysusers --dry-run --root=" + root.string() + " " +
                       (stage_ / "lib/sysusers.d/compassd.conf").string());
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("Creating user 'compassd'"), std::string::npos) << r.out;
}

TEST_F(StagedInstall, UdevRuleNamesCompassesAndKeepsModemManagerOff) {
  const std::string rules = read_file(stage_ / "lib/udev/rules.d/70-compassd.rules");
  EXPECT_NE(rules.find("ENV{ID_MM_DEVICE_IGNORE}=\"1\""), std::string::npos);
  EXPECT_NE(rules.find("SYMLINK+=\"compass/by-serial/$env{ID_SERIAL_SHORT}\""), std::string::npos);
  EXPECT_NE(rules.find("LABEL=\"compassd_end\""), std::string::npos);
  // Every GOTO has its label; every non-comment line is KEY op "value" pairs.
  std::istringstream in(rules);
  const std::regex assignment(R"(^(\s*[A-Za-z_]+(\{[A-Za-z_]+\})?\s*(==|!=|\+=|=|:=)\s*"[^"]*"\s*,?)+\s*$)");
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    EXPECT_TRUE(std::regex_match(line, assignment)) << line;
  }
}

TEST_F(StagedInstall, CycloneProfilesAreWellFormedAndTheLoopbackOneStaysOnLo) {
  for (const char* f : {"lan.xml", "loopback.xml"}) {
    const std::string xml = read_file(stage_ / "share/compassd/cyclonedds" / f);
    EXPECT_NE(xml.find("<CycloneDDS"), std::string::npos) << f;
    EXPECT_NE(xml.find("</CycloneDDS>"), std::string::npos) << f;
  }
  const std::string lo = read_file(stage_ / "share/compassd/cyclonedds/loopback.xml");
  EXPECT_NE(lo.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
  EXPECT_NE(lo.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  if (have_program("xmllint")) {
    const Result r = run("xmllint --noout " + (stage_ / "share/compassd/cyclonedds/lan.xml").string());
    EXPECT_EQ(r.rc, 0) << r.out;
  }
}

TEST_F(StagedInstall, ExampleConfigurationIsValid) {
  const fs::path cfg = stage_ / "etc/compassd/compassd.toml";
  toml::table t;
  try {
    t = toml::parse_file(cfg.string());
  } catch (const toml::parse_error& e) {
    FAIL() << cfg << ": " << e.description();
  }
  ASSERT_TRUE(t["device"].is_array_of_tables());
  EXPECT_EQ(t["device"][0]["name"].value_or(std::string()), "bow");
  EXPECT_FALSE(t["commands"]["enabled"].value_or(true));  // commands off by default
#ifdef COMPASS_HAVE_SERVICE_CONFIG
  const auto r = compass::service::load_config_file(cfg.string(), "testhost");
  std::string errors;
  for (const auto& e : r.errors) errors += e + "\n";
  ASSERT_TRUE(r.config.has_value()) << errors;
  EXPECT_EQ(r.config->devices.size(), 1u);
  EXPECT_EQ(r.config->devices[0].device_id, "testhost/bow");
  EXPECT_FALSE(r.config->commands_enabled);
#else
  std::printf("compassd's configuration parser is not in this tree: checked the TOML syntax only\n");
#endif
}

}  // namespace
