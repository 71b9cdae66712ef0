// compass-eval thermal on the simulated unit: the chamber run's fit recovers the unit's drawn
// tempcos, and another noise realisation of the same unit gives other noise but the same unit.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../common/eval_run.hpp"

namespace {

constexpr double kMg = 9.80665e-3;
constexpr double kDps = 3.14159265358979323846 / 180.0;
using eval_common::EvalRun;
using eval_common::run;

}  // namespace

TEST(EvalThermal, ChamberFitRecoversTheUnitsTempcos) {
  const EvalRun r = run("thermal --seed 1 --json --pipeline models");
  ASSERT_EQ(r.status, 0);
  ASSERT_TRUE(r.summary.is_object());
  EXPECT_TRUE(r.summary["pass"].get<bool>());
  EXPECT_EQ(r.summary["rests"].get<int>(), 18);  // level and upside down at 9 temperatures
  EXPECT_DOUBLE_EQ(r.summary["span_c"].get<double>(), 80.0);
  EXPECT_DOUBLE_EQ(r.summary["reference_temperature_c"].get<double>(), 25.0);
  ASSERT_EQ(r.axes.size(), 3u);
  for (const auto& a : r.axes) {
    // The drawn acc tempcos are up to 0.2 mg/°C; the fit is good to better than 0.005 mg/°C.
    EXPECT_NEAR(a["acc_tempco_m_s2_per_c"].get<double>(), a["acc_tempco_true_m_s2_per_c"].get<double>(), 0.005 * kMg)
        << a["axis"];
    // Gyro tempcos up to 0.05 °/s/°C; the bias random walk over the 36 min run limits the fit.
    EXPECT_NEAR(a["gyro_tempco_rad_s_per_c"].get<double>(), a["gyro_tempco_true_rad_s_per_c"].get<double>(),
                0.002 * kDps)
        << a["axis"];
    EXPECT_FALSE(a["acc_quadratic_warranted"].get<bool>());  // the simulator's model is linear
  }
}

TEST(EvalThermal, AnotherNoiseRealisationIsTheSameUnitWithOtherNoise) {
  const EvalRun a = run("thermal --seed 3 --json --pipeline models --noise-realisation 1");
  const EvalRun b = run("thermal --seed 3 --json --pipeline models --noise-realisation 2");
  const EvalRun c = run("thermal --seed 3 --json --pipeline models --noise-realisation 1");
  ASSERT_EQ(a.rests.size(), b.rests.size());
  ASSERT_EQ(a.rests.size(), c.rests.size());
  ASSERT_EQ(a.axes.size(), 3u);
  ASSERT_EQ(b.axes.size(), 3u);
  int differ = 0;
  for (std::size_t i = 0; i < a.rests.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double x = a.rests[i]["acc_mean_m_s2"][k].get<double>(), y = b.rests[i]["acc_mean_m_s2"][k].get<double>();
      EXPECT_EQ(x, c.rests[i]["acc_mean_m_s2"][k].get<double>());  // deterministic
      if (x != y) ++differ;
      EXPECT_NEAR(x, y, 0.2 * kMg);  // the same unit: only the noise of a mean differs
    }
  }
  EXPECT_GT(differ, int(a.rests.size()));
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(a.axes[k]["acc_tempco_true_m_s2_per_c"], b.axes[k]["acc_tempco_true_m_s2_per_c"]);
    EXPECT_NE(a.axes[k]["acc_tempco_m_s2_per_c"], b.axes[k]["acc_tempco_m_s2_per_c"]);
  }
}

TEST(EvalThermal, RejectsBadArguments) {
  EXPECT_EQ(run("thermal --noise-realisation x").status, 2);
  EXPECT_EQ(run("thermal --bogus").status, 2);
}
