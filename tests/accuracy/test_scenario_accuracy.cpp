// The host fusion on the simulator's scenarios, through compass-eval as a user runs it: an
// uncalibrated compass converges in run and then states an honest 1-sigma, and a magnet attached
// at 3 cm (a change of iron the norm and dip checks let through) is learned.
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
  ASSERT_FALSE(events.empty());
  for (const auto& e : events) EXPECT_LT(e["excess_deg"].get<double>(), 1.0) << e.dump();  // was +7.6 on attach
}
