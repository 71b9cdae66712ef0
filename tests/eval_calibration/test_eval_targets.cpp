// Issue 5's targets, as compass-eval judges them (its exit status and summary `pass`): Table 5.1
// after calibration, and the four turntable tests for host and device, on the default unit
// (seed 1, 20 repetitions), plus the dynamic test, the tightest, on four more units.
#include <gtest/gtest.h>

#include <string>

#include "../common/eval_run.hpp"

namespace {

using eval_common::run;

std::string reasons_of(const eval_common::EvalRun& r) {
  if (!r.summary.contains("reasons")) return "(no summary)";
  std::string out;
  for (const auto& why : r.summary["reasons"]) out += "\n  " + why.get<std::string>();
  return out;
}

void expect_pass(const std::string& args) {
  const eval_common::EvalRun r = run(args + " --json");
  ASSERT_TRUE(r.summary.contains("pass")) << args;
  EXPECT_TRUE(r.summary["pass"].get<bool>()) << args << reasons_of(r);
  EXPECT_EQ(r.status, 0) << args;
}

TEST(EvalTargets, CalibrationTable51) { expect_pass("calibration"); }
TEST(EvalTargets, TurntableStatic) { expect_pass("turntable --profile static12"); }
TEST(EvalTargets, TurntableDynamic) { expect_pass("turntable --profile dynamic12"); }
TEST(EvalTargets, TurntableStability) { expect_pass("turntable --profile stability60"); }
TEST(EvalTargets, TurntableTemperature) { expect_pass("turntable --profile tempsweep"); }

TEST(EvalTargets, DynamicOnOtherUnits) {
  for (int seed = 2; seed <= 5; ++seed)
    expect_pass("turntable --profile dynamic12 --repetitions 5 --seed " + std::to_string(seed));
}

}  // namespace
