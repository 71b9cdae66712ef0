// compass-eval turntable --profile tempsweep with the chamber's temperature calibration first:
// the error no longer follows the temperature, and with the accelerometer cross-axis terms (another
// fit's job) aside, issue 5's 0.3° target over -20..40 °C holds for host and device.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "../common/eval_run.hpp"

namespace {

// Per estimator and axis: the RMS error at each temperature of the tempsweep test.
struct Sweep {
  int status{-1};
  std::map<std::string, std::map<std::string, std::vector<double>>> rms;  // [estimator][axis]
};

Sweep tempsweep(const std::string& extra) {
  Sweep s;
  const eval_common::EvalRun r = eval_common::run("turntable --profile tempsweep --json " + extra);
  s.status = r.status;
  for (const auto& j : r.axes)
    if (j.contains("temperature_c"))
      s.rms[j["estimator"].get<std::string>()][j["axis"].get<std::string>()].push_back(j["rms_err_deg"].get<double>());
  return s;
}

double spread(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end()); }
double worst(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

}  // namespace

TEST(EvalThermal, TempsweepErrorNoLongerFollowsTheTemperature) {
  const Sweep with = tempsweep(""), without = tempsweep("--no-thermal");
  for (const char* est : {"host", "device"}) {
    for (const char* axis : {"heading", "roll", "pitch"}) {
      const auto& w = with.rms.at(est).at(axis);
      ASSERT_EQ(w.size(), 7u) << est << " " << axis;  // -20..40 °C
      // What is left is the same at every temperature (the accelerometer cross-axis terms).
      EXPECT_LT(spread(w), 0.06) << est << " " << axis;
    }
    EXPECT_GT(spread(without.rms.at(est).at("heading")), 0.3) << est;
  }
}

TEST(EvalThermal, TempsweepMeetsTheTargetOnceCrossAxisIsAside) {
  // Issue 5's -20..40 °C target of 0.3°: the tempcos are this branch's, the cross-axis terms
  // another fit's, so they are switched off here.
  const Sweep with = tempsweep("--without acc_cross_axis"), without = tempsweep("--without acc_cross_axis --no-thermal");
  EXPECT_EQ(with.status, 0);
  for (const char* axis : {"heading", "roll", "pitch"}) {
    EXPECT_LE(worst(with.rms.at("host").at(axis)), 0.3) << axis;
    EXPECT_LE(worst(with.rms.at("device").at(axis)), 0.3) << axis;
  }
  EXPECT_GT(worst(without.rms.at("host").at("heading")), 0.3);
}
