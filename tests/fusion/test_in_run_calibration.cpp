// In-run calibration: learns a hard iron from the rotation history (CONVERGING -> CONVERGED), learns
// a new one after a change of iron (a step at rest included), refuses a field one hard iron cannot explain (REJECTED), does
// not learn a world-fixed disturbance as iron, and never overwrites the stored calibration.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "bridge/fusion/host_fusion.hpp"
#include "bridge/fusion/in_run_calibration.hpp"

using namespace compass::fusion;

namespace {

const Eigen::Vector3d kField(0.0, 20.0, -44.0);  // world, µT (|B| 48 µT, dip 66°)

// A smooth tumble: body rate about an axis that wanders; body -> world at time t (s).
class Tumble {
 public:
  explicit Tumble(unsigned seed) : rng_(seed) {}
  Eigen::Quaterniond step(double dt) {
    std::normal_distribution<double> n(0, 1);
    axis_ = (axis_ + 0.05 * Eigen::Vector3d(n(rng_), n(rng_), n(rng_))).normalized();
    q_ = (q_ * Eigen::Quaterniond(Eigen::AngleAxisd(0.9 * dt, axis_))).normalized();  // ~50 deg/s
    return q_;
  }

 private:
  std::mt19937 rng_;
  Eigen::Vector3d axis_{0.3, 0.5, 0.8};
  Eigen::Quaterniond q_{Eigen::Quaterniond::Identity()};
};

// Held still at the attitude a tumble left it in.
struct Still {
  Eigen::Quaterniond q;
  Eigen::Quaterniond step(double) const { return q; }
};

Vec3d a3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

struct Seen {
  InRunCalibrationOutput last{};
  bool saw_converging{false}, saw_hold{false};
};

// Feeds [t0, t1) s at 50 Hz: field = S (R^T (kField + world_extra)) + hard_iron + noise.
template <typename Motion>
void feed(InRunCalibration& irc, Motion& tumble, double t0, double t1, const Eigen::Vector3d& hard_iron,
          Seen& run, const Eigen::Vector3d& world_extra = Eigen::Vector3d::Zero(),
          const Eigen::Matrix3d& soft = Eigen::Matrix3d::Identity(), unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.2);
  for (double t = t0; t < t1; t += 0.02) {
    const Eigen::Quaterniond q = tumble.step(0.02);
    const Eigen::Vector3d m = soft * (q.conjugate() * (kField + world_extra)) + hard_iron +
                              Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const double qa[4] = {q.w(), q.x(), q.y(), q.z()};
    run.last = irc.update(std::uint64_t(std::llround(t * 1e6)), a3(m), qa);
    if (irc.state() == InRunCalibrationState::kConverging) run.saw_converging = true;
    if (run.last.hold_heading) run.saw_hold = true;
  }
}

double dist(const Vec3d& a, const Eigen::Vector3d& b) {
  return std::sqrt((a[0] - b.x()) * (a[0] - b.x()) + (a[1] - b.y()) * (a[1] - b.y()) + (a[2] - b.z()) * (a[2] - b.z()));
}

}  // namespace

TEST(InRunCalibration, UncalibratedConvergesToTheHardIron) {
  InRunCalibration irc;
  irc.reset(false, InRunCalibrationMode::kHost);
  EXPECT_EQ(irc.state(), InRunCalibrationState::kConverging);
  Tumble tumble(1);
  Seen run;
  const Eigen::Vector3d h(25, -18, 9);
  feed(irc, tumble, 0, 2, h, run);
  EXPECT_EQ(irc.state(), InRunCalibrationState::kConverging);  // not enough rotation yet
  feed(irc, tumble, 2, 90, h, run);
  EXPECT_EQ(irc.state(), InRunCalibrationState::kConverged);
  // Refined only by changes beyond update_threshold (0.02 |B| ~ 1 µT): within that of the truth.
  EXPECT_LT(dist(irc.hard_iron_ut(), h), 1.0);
  EXPECT_GE(irc.generation(), 1u);
  EXPECT_FALSE(run.last.hold_heading);
  EXPECT_TRUE(std::isfinite(irc.heading_sigma_rad(20.0)));
}

TEST(InRunCalibration, OffStaysOff) {
  InRunCalibration irc;
  irc.reset(false, InRunCalibrationMode::kOff);
  Tumble tumble(2);
  Seen run;
  feed(irc, tumble, 0, 60, Eigen::Vector3d(25, -18, 9), run);
  EXPECT_EQ(irc.state(), InRunCalibrationState::kOff);
  EXPECT_EQ(irc.generation(), 0u);
  EXPECT_EQ(dist(irc.hard_iron_ut(), Eigen::Vector3d::Zero()), 0.0);
}

TEST(InRunCalibration, AMagnetAttachedLaterIsDetectedHeldAndLearned) {
  InRunCalibration irc;
  irc.reset(true, InRunCalibrationMode::kHost);  // on top of a good stored calibration
  Tumble tumble(3);
  Seen before;
  feed(irc, tumble, 0, 60, Eigen::Vector3d::Zero(), before);
  EXPECT_EQ(irc.state(), InRunCalibrationState::kConverged);
  EXPECT_EQ(irc.generation(), 0u);  // the stored calibration stands: nothing added
  EXPECT_LT(dist(irc.hard_iron_ut(), Eigen::Vector3d::Zero()), 1e-12);
  EXPECT_FALSE(before.saw_hold);
  const Eigen::Vector3d magnet(14, -9, 8);  // attached at t = 60 s
  Seen after;
  feed(irc, tumble, 60, 150, magnet, after, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), 8);
  EXPECT_TRUE(after.saw_hold);        // the field moved with the compass: heading on the gyroscope
  EXPECT_TRUE(after.saw_converging);  // learning again
  EXPECT_EQ(irc.state(), InRunCalibrationState::kConverged);
  EXPECT_EQ(irc.generation(), 1u);
  EXPECT_LT(dist(irc.hard_iron_ut(), magnet), 0.7);
  EXPECT_FALSE(after.last.hold_heading);
}

// A magnet too weak for any test while turning (2.5 µT, half the change a stored calibration
// otherwise yields to) attached while the compass is held still: the step is seen at rest, the
// heading held, and the fit over the turns that follow finds the same step and learns it. With
// the step test off the same run learns nothing.
TEST(InRunCalibration, ASmallMagnetAttachedWhileStillIsLearnedFromTheStep) {
  const Eigen::Vector3d magnet(1.5, -1.6, 1.2);
  for (const bool step_test : {true, false}) {
    SCOPED_TRACE(step_test ? "step test on" : "step test off");
    InRunCalibrationSettings settings;
    if (!step_test) settings.step_threshold = 1e9;
    InRunCalibration irc(settings);
    irc.reset(true, InRunCalibrationMode::kHost);
    Tumble tumble(10);
    Seen before;
    feed(irc, tumble, 0, 60, Eigen::Vector3d::Zero(), before);
    EXPECT_EQ(irc.generation(), 0u);
    Still still{tumble.step(0.0)};
    Seen at_rest;
    feed(irc, still, 60, 65, Eigen::Vector3d::Zero(), at_rest, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), 11);
    EXPECT_FALSE(at_rest.saw_hold);  // nothing changed yet: the sensor's noise is no step
    Seen attached;
    feed(irc, still, 65, 70, magnet, attached, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), 12);
    EXPECT_EQ(attached.saw_hold, step_test);
    Seen turning;
    feed(irc, tumble, 70, 160, magnet, turning, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), 13);
    EXPECT_EQ(irc.state(), InRunCalibrationState::kConverged);
    if (step_test) {
      EXPECT_EQ(irc.generation(), 1u);
      EXPECT_LT(dist(irc.hard_iron_ut(), magnet), 0.6);
      EXPECT_FALSE(turning.last.hold_heading);
    } else {
      EXPECT_EQ(irc.generation(), 0u);
    }
  }
}

// The same step made by iron placed near the still compass (fixed in the world): held while it
// is still, never learned as iron once it turns.
TEST(InRunCalibration, AFieldStepAtRestThatStaysInTheWorldIsNotLearned) {
  InRunCalibration irc;
  irc.reset(true, InRunCalibrationMode::kHost);
  Tumble tumble(14);
  Seen run;
  feed(irc, tumble, 0, 60, Eigen::Vector3d::Zero(), run);
  Still still{tumble.step(0.0)};
  const Eigen::Vector3d world_iron(1.5, -1.6, 1.2);
  Seen at_rest;
  feed(irc, still, 60, 65, Eigen::Vector3d::Zero(), at_rest, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), 17);
  EXPECT_FALSE(at_rest.saw_hold);
  Seen attached;
  feed(irc, still, 65, 70, Eigen::Vector3d::Zero(), attached, world_iron, Eigen::Matrix3d::Identity(), 15);
  EXPECT_TRUE(attached.saw_hold);
  Seen turning;
  feed(irc, tumble, 70, 160, Eigen::Vector3d::Zero(), turning, world_iron, Eigen::Matrix3d::Identity(), 16);
  EXPECT_EQ(irc.state(), InRunCalibrationState::kConverged);
  EXPECT_EQ(irc.generation(), 0u);
  EXPECT_LT(dist(irc.hard_iron_ut(), Eigen::Vector3d::Zero()), 1e-12);
  EXPECT_FALSE(turning.last.hold_heading);
}

// A stored calibration as good as a field calibration gets (BROAD's calibrated magnetometer
// keeps about 0.6 µT of hard iron and 1.6 % soft iron per element, 1-sigma): its residual is not
// learned as iron, the fit that learns a magnet attached later is not refused for the misfit the
// residual adds (with a limit of 1.0 µT it was: REJECTED, the magnet never learned), and the
// magnet is learned.
TEST(InRunCalibration, AMagnetOnTopOfAnImperfectStoredCalibrationIsLearned) {
  InRunCalibration irc;
  irc.reset(true, InRunCalibrationMode::kHost);
  Tumble tumble(6);
  Eigen::Matrix3d soft;
  soft << 1.035, -0.025, 0.03, -0.025, 0.97, 0.03, 0.03, 0.03, 1.02;  // about 2 sigma of BROAD's
  const Eigen::Vector3d residual(0.6, -0.5, 0.7);
  Seen before;
  feed(irc, tumble, 0, 60, residual, before, Eigen::Vector3d::Zero(), soft);
  EXPECT_EQ(irc.state(), InRunCalibrationState::kConverged);
  EXPECT_EQ(irc.generation(), 0u);  // the stored calibration's own residual is not iron
  const Eigen::Vector3d magnet(14, -9, 8);
  Seen after;
  feed(irc, tumble, 60, 150, residual + magnet, after, Eigen::Vector3d::Zero(), soft, 8);
  EXPECT_TRUE(after.saw_hold);
  EXPECT_EQ(irc.state(), InRunCalibrationState::kConverged);
  EXPECT_GE(irc.generation(), 1u);
  EXPECT_LT(dist(irc.hard_iron_ut(), residual + magnet), 1.5);
}

TEST(InRunCalibration, AWorldFixedDisturbanceIsNotLearnedAsIron) {
  InRunCalibration irc;
  irc.reset(true, InRunCalibrationMode::kHost);
  Tumble tumble(4);
  Seen run;
  feed(irc, tumble, 0, 60, Eigen::Vector3d::Zero(), run);
  // Iron near the place: the world field changes by a constant, the compass keeps tumbling.
  feed(irc, tumble, 60, 150, Eigen::Vector3d::Zero(), run, Eigen::Vector3d(12, -6, 9), Eigen::Matrix3d::Identity(), 9);
  EXPECT_EQ(irc.state(), InRunCalibrationState::kConverged);
  EXPECT_EQ(irc.generation(), 0u);
  EXPECT_LT(dist(irc.hard_iron_ut(), Eigen::Vector3d::Zero()), 1e-12);
}

TEST(InRunCalibration, AFieldOneHardIronCannotExplainIsRejected) {
  InRunCalibration irc;
  irc.reset(false, InRunCalibrationMode::kHost);
  Tumble tumble(5);
  Seen run;
  Eigen::Matrix3d soft = Eigen::Matrix3d::Identity();
  soft.diagonal() << 1.4, 0.7, 1.0;  // strong soft iron: no sphere fits it
  feed(irc, tumble, 0, 120, Eigen::Vector3d(10, 5, -3), run, Eigen::Vector3d::Zero(), soft);
  EXPECT_EQ(irc.state(), InRunCalibrationState::kRejected);
  EXPECT_LT(dist(irc.hard_iron_ut(), Eigen::Vector3d::Zero()), 1e-12);  // the stored calibration alone
}

TEST(InRunCalibration, ComposeFoldsTheEstimateIntoTheStoredModel) {
  CalibrationModel stored;
  stored.id = 42;
  stored.mag_hard_iron_ut = {3, -2, 1};
  stored.mag_soft_iron = {{{1.05, 0.02, 0}, {0.02, 0.97, 0.01}, {0, 0.01, 1.0}}};
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) stored.mag_to_imu[r][c] = rot(r, c);
  const Vec3d h{4, -7, 2};
  const CalibrationModel both = InRunCalibration::compose(stored, h);
  const Vec3d raw{20, -30, 40};
  const Vec3d a = apply_mag(stored, raw), b = apply_mag(both, raw);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b[i], a[i] - h[i], 1e-9);
  EXPECT_EQ(stored.mag_hard_iron_ut[0], 3.0);  // the input is untouched
}

// Through the host fusion: an uncalibrated compass tumbling with a large hard iron converges,
// the stored calibration is never replaced, and the stated accuracy is wide until it converges.
TEST(InRunCalibration, HostFusionNeverOverwritesTheStoredCalibration) {
  HostFusion f;  // in_run_calibration defaults to kHost; identity calibration
  const CalibrationModel stored = f.calibration();
  Tumble tumble(6);
  const Eigen::Vector3d h(30, -20, 12);
  std::uint64_t t = 0;
  double accuracy_before = 0;
  Eigen::Quaterniond prev = Eigen::Quaterniond::Identity();
  for (int i = 0; i < 200 * 120; ++i) {
    t += 5000;
    const Eigen::Quaterniond q = tumble.step(0.005);
    const Eigen::Quaterniond dq = prev.conjugate() * q;
    prev = q;
    const Eigen::AngleAxisd aa(dq);
    const Eigen::Vector3d w = aa.axis() * aa.angle() / 0.005;  // the body rate of this step
    const Eigen::Vector3d acc = q.conjugate() * Eigen::Vector3d(0, 0, 9.80665);
    if (i % 2 == 0) f.feed_mag(t, a3(q.conjugate() * kField + h));
    f.feed_imu(t, a3(acc), a3(w));
    if (i == 200 * 5) accuracy_before = f.attitude().heading_accuracy_deg;
  }
  const InRunCalibrationStatus s = f.in_run_calibration();
  EXPECT_EQ(s.state, InRunCalibrationState::kConverged);
  EXPECT_GE(s.generation, 1u);
  EXPECT_NEAR(s.estimate.mag_hard_iron_ut[0], h.x(), 1.0);
  EXPECT_NEAR(s.estimate.mag_hard_iron_ut[1], h.y(), 1.0);
  EXPECT_NEAR(s.estimate.mag_hard_iron_ut[2], h.z(), 1.0);
  EXPECT_EQ(f.calibration().id, stored.id);
  EXPECT_EQ(f.calibration().mag_hard_iron_ut, stored.mag_hard_iron_ut);
  EXPECT_GT(accuracy_before, 20.0);  // uncalibrated, not converged: a wide claim
  EXPECT_LT(f.attitude().heading_accuracy_deg, 10.0);
}
