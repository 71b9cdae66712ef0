// compass-eval calibration and turntable on the simulated unit: the JSON is what the issue asks
// for, the ellipsoid fit beats min/max, and with the accelerometer cross-axis error switched off
// (the figure that dominates) the Table 5.1 target of 0.2° holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sys/wait.h>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../common/eval_run.hpp"

using eval_common::EvalRun;
using eval_common::run;

TEST(EvalCalibration, Table51RowsAndSummary) {
  const EvalRun r = run("calibration --seed 1 --json");
  ASSERT_FALSE(r.lines.empty());
  int minmax = 0, ellipsoid = 0;
  double worst_before = 0, worst_mm = 0, worst_el = 0;
  for (const auto& j : r.lines) {
    if (j.contains("summary")) continue;
    ASSERT_TRUE(j.contains("method") && j.contains("heading_deg") && j.contains("error_before_deg") &&
                j.contains("error_after_deg"));
    const double after = std::abs(j["error_after_deg"].get<double>());
    worst_before = std::max(worst_before, std::abs(j["error_before_deg"].get<double>()));
    if (j["method"] == "minmax") {
      ++minmax;
      worst_mm = std::max(worst_mm, after);
    } else {
      ++ellipsoid;
      worst_el = std::max(worst_el, after);
    }
  }
  EXPECT_EQ(minmax, 12);
  EXPECT_EQ(ellipsoid, 12);
  EXPECT_GT(worst_before, 5.0);      // the simulated distortion matters
  EXPECT_LT(worst_el, worst_mm);     // the ellipsoid + alignment beats the thesis's method
  EXPECT_LT(worst_el, 2.0);
  const auto& s = r.lines.back();
  ASSERT_TRUE(s.contains("pass") && s.contains("reasons"));
  EXPECT_EQ(s["pass"].get<bool>(), r.status == 0);
  EXPECT_GT(s["ellipsoid"]["coverage"].get<double>(), 0.7);
  EXPECT_LT(s["ellipsoid"]["residual_ut"].get<double>(), 0.5);
}

TEST(EvalCalibration, MeetsTheTargetWithoutTheAccelerometerCrossAxis) {
  const EvalRun r = run("calibration --seed 2 --json --without acc_cross_axis");
  ASSERT_FALSE(r.lines.empty());
  EXPECT_EQ(r.status, 0);
  EXPECT_TRUE(r.lines.back()["pass"].get<bool>());
  EXPECT_LT(r.lines.back()["max_abs_error_after_ellipsoid_deg"].get<double>(), 0.2);
}

TEST(EvalCalibration, TurntableRowsForEveryEstimator) {
  const EvalRun r = run("turntable --profile static12 --repetitions 1 --json");
  ASSERT_FALSE(r.lines.empty());
  std::map<std::string, int> rows;
  double thesis_heading = 0, host_heading = 0;
  for (const auto& j : r.lines) {
    if (j.contains("summary")) continue;
    ASSERT_TRUE(j.contains("profile") && j.contains("estimator") && j.contains("axis") && j.contains("position_deg") &&
                j.contains("rms_err_deg"));
    ++rows[j["estimator"].get<std::string>()];
    // Heading is left out at |pitch| = 90°.
    if (j["sweep"] == "pitch" && j["position_deg"] == -90) {
      EXPECT_NE(j["axis"], "heading");
    }
  }
  EXPECT_GT(rows["thesis"], 30);
  EXPECT_EQ(rows["device"], rows["host"]);
  const auto& s = r.lines.back();
  thesis_heading = s["max_rms_err_deg"]["thesis"]["heading"].get<double>();
  host_heading = s["max_rms_err_deg"]["host"]["heading"].get<double>();
  EXPECT_LT(host_heading, thesis_heading);
  EXPECT_LT(std::abs(s["max_rms_err_deg"]["device"]["heading"].get<double>() - host_heading), 0.05);
}

TEST(EvalCalibration, RejectsBadArguments) {
  EXPECT_EQ(run("turntable --profile nosuch 2>/dev/null").status, 2);
  EXPECT_EQ(run("calibration --seed x 2>/dev/null").status, 2);
  EXPECT_EQ(run("calibration --without nosuch 2>/dev/null").status, 2);
}
