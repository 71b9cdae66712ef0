// compass-eval as a user runs it: JSON lines on stdout, exit codes.
#include <gtest/gtest.h>

#include "run_command.hpp"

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
  const auto r = compass::test::run_command(std::string(COMPASS_BIN_DIR) + "/compass-eval " + args + " 2>/dev/null");
  return {r.exit_code, r.out};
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

namespace {
double total_rmse_of_first_row(const CliResult& r) {
  const auto line = r.out.substr(0, r.out.find('\n'));
  return nlohmann::json::parse(line).at("total_rmse_deg").get<double>();
}
}  // namespace

// A magnet added to a real trial's field (8 µT along x, attached while the compass is at rest
// before it moves): without any test that sees it, the heading bends by about atan(8 / 15.8); the
// step test at rest learns it. The window that holds no sample changes nothing.
TEST(EvalCli, BroadAddsAMagnetToARealTrialAndTheStepAtRestLearnsIt) {
  const std::string trial = std::string(COMPASS_SHARED_DIR) + "/data/broad/01_undisturbed_slow_rotation_A.csv.gz";
  const CliResult plain = run_eval("broad " + trial + " --estimator host");
  ASSERT_EQ(plain.status, 0) << plain.out;
  const double none = total_rmse_of_first_row(plain);
  const std::string magnet = " --add-hard-iron=-8,0,0 --hard-iron-window=15,140";
  const CliResult unseen = run_eval("broad " + trial + " --estimator host --in-run step_threshold=1e9" + magnet);
  ASSERT_EQ(unseen.status, 0) << unseen.out;
  EXPECT_GT(total_rmse_of_first_row(unseen), none + 10.0);
  const CliResult learned = run_eval("broad " + trial + " --estimator host" + magnet);
  ASSERT_EQ(learned.status, 0) << learned.out;
  EXPECT_LT(total_rmse_of_first_row(learned), none + 3.0);
  const CliResult empty = run_eval("broad " + trial + " --estimator host --add-hard-iron=-8,0,0 --hard-iron-window=0,0");
  ASSERT_EQ(empty.status, 0);
  EXPECT_DOUBLE_EQ(total_rmse_of_first_row(empty), none);
}

TEST(EvalCli, BroadRefusesAMalformedMagnet) {
  EXPECT_EQ(run_eval("broad x.csv --add-hard-iron=1,2").status, 2);
  EXPECT_EQ(run_eval("broad x.csv --add-hard-iron=1,2,x").status, 2);
  EXPECT_EQ(run_eval("broad x.csv --hard-iron-window=0,10").status, 2);  // no magnet to window
}
