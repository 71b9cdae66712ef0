// The host fusion on the simulator's scenarios, through compass-eval as a user runs it: an
// uncalibrated compass converges in run and then states an honest 1-sigma, a magnet attached at
// 2 or 3 cm (a change of iron the norm and dip checks let through) is learned on top of a stored
// calibration that, like a real one, keeps a residual.
#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "run_command.hpp"

namespace {
std::map<std::string, nlohmann::json> run_scenarios(const std::string& args) {
  const auto r = compass::test::run_command(std::string(COMPASS_BIN_DIR) +
                                            "/compass-eval scenarios --json --estimator host " + args + " 2>/dev/null");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::map<std::string, nlohmann::json> rows;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    const auto j = nlohmann::json::parse(line);
    rows[j["trial"].get<std::string>()] = j;
  }
  return rows;
}
}  // namespace

TEST(ScenarioAccuracy, UncalibratedConvergesAndStatesAnHonestAccuracy) {
  const auto rows = run_scenarios("--scenario uncalibrated_sim0 --scenario uncalibrated_sim1");
  for (const char* name : {"uncalibrated_sim0", "uncalibrated_sim1"}) {
    ASSERT_TRUE(rows.count(name)) << name;
    const auto& j = rows.at(name);
    // Without the in-run estimate sim0 is 17 deg off (heading RMSE); converged it is a few.
    EXPECT_LT(j["tail_heading_rmse_deg"].get<double>(), 4.0) << name;
    const double within = j["tail_heading_within_1sigma"].get<double>();
    EXPECT_GE(within, 0.55) << name;
    EXPECT_LE(within, 0.85) << name;
  }
}

TEST(ScenarioAccuracy, AMagnetAttachedAtThreeCentimetresIsLearned) {
  const auto rows = run_scenarios("--scenario attached_3cm");
  ASSERT_TRUE(rows.count("attached_3cm"));
  const auto& events = rows.at("attached_3cm")["events"];
  ASSERT_EQ(events.size(), 2u);
  // Attached: learned (+0.2 deg; +1.7 without the in-run calibration, +7.6 before it on seed 13).
  EXPECT_EQ(events[0]["event"], "attach");
  EXPECT_LT(events[0]["excess_deg"].get<double>(), 1.0) << events[0].dump();
}

TEST(ScenarioAccuracy, AMagnetAttachedAtTwoCentimetresIsLearnedOnTopOfAnImperfectCalibration) {
  const auto on = run_scenarios("--scenario attached_2cm");
  const auto off = run_scenarios("--scenario attached_2cm --in-run-calibration off");
  ASSERT_TRUE(on.count("attached_2cm") && off.count("attached_2cm"));
  // 27 uT that turns with the compass: learned it costs a fraction of what it does unlearned
  // (1.5 against 4.0 deg heading RMSE over the run).
  EXPECT_LT(on.at("attached_2cm")["heading_rmse_deg"].get<double>(),
            0.5 * off.at("attached_2cm")["heading_rmse_deg"].get<double>());
}

TEST(ScenarioAccuracy, ACalibratedUnitKeepsARealisticResidual) {
  // The stored calibration of a simulated unit misses its drawn errors as much as a good field
  // calibration does (BROAD's undisturbed slow trials: 0.7 to 1.5 deg heading RMSE); an exact
  // one (0.06 deg) would let thresholds be frozen on a field no real compass shows.
  const auto rows = run_scenarios("--scenario reference --in-run-calibration off");
  ASSERT_TRUE(rows.count("reference"));
  const double heading = rows.at("reference")["heading_rmse_deg"].get<double>();
  EXPECT_GT(heading, 0.3);
  EXPECT_LT(heading, 2.5);
}
