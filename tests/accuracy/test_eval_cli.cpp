// compass-eval as a user runs it: JSON lines on stdout, exit codes.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

namespace {
struct CliResult {
  int status;
  std::string out;
};
CliResult run_eval(const std::string& args) {
  const std::string cmd = std::string(COMPASS_BIN_DIR) + "/compass-eval " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  CliResult r{-1, {}};
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}
}  // namespace

TEST(EvalCli, WmmPrintsOneJsonLine) {
  const CliResult r = run_eval("wmm -33 109 51000 2025.0");  // height in metres
  ASSERT_EQ(r.status, 0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["declination_deg"].get<double>(), -5.49, 0.006);  // NCEI test row
  EXPECT_NEAR(j["inclination_deg"].get<double>(), -67.50, 0.006);
  EXPECT_NEAR(j["z_nt"].get<double>(), -52710.003920, 0.1);
  EXPECT_TRUE(j.contains("declination_uncertainty_deg"));
  EXPECT_DOUBLE_EQ(j["height_m"].get<double>(), 51000.0);
  EXPECT_FALSE(j.contains("warning"));
}

TEST(EvalCli, WmmWarnsNearThePoleAndRejectsDates) {
  const CliResult pole = run_eval("wmm 89 -121 28000 2025.0");
  ASSERT_EQ(pole.status, 0);
  EXPECT_TRUE(nlohmann::json::parse(pole.out).contains("warning"));
  EXPECT_EQ(run_eval("wmm 45 10 0 2031.0").status, 2);
  EXPECT_EQ(run_eval("wmm 45 10 0 2024.5").status, 2);
  EXPECT_EQ(run_eval("wmm 45 ten 0 2026").status, 2);
  EXPECT_EQ(run_eval("nonsense").status, 2);
}

TEST(EvalCli, BroadRejectsUnknownEstimator) {
  EXPECT_EQ(run_eval("broad x.csv --estimator kalman").status, 2);
  EXPECT_EQ(run_eval("broad").status, 2);
}

TEST(EvalCli, EverySubcommandHasItsOwnHelp) {
  for (const char* sub : {"broad", "calibration", "thermal", "turntable", "wmm"}) {
    const CliResult r = run_eval(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_NE(r.out.find(std::string("compass-eval ") + sub), std::string::npos) << sub << "\n" << r.out;
  }
  EXPECT_NE(run_eval("turntable --help").out.find("--profile"), std::string::npos);
  EXPECT_NE(run_eval("wmm --help").out.find("HEIGHT_M"), std::string::npos);
}

TEST(EvalCli, VersionAndEqualsValues) {
  const CliResult v = run_eval("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.out.rfind("compass-eval ", 0), 0u) << v.out;
  EXPECT_EQ(run_eval("broad x.csv --estimator=kalman").status, 2);
  EXPECT_EQ(run_eval("turntable --profile=nosuch").status, 2);
}
