// Magnetic disturbances (dipoles, iron spheres, body- or world-fixed, with their timing), the
// fastbreaks profile and the scenario table of the simulator.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "sim/magnetic_disturbance.hpp"
#include "sim/motion_profile.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"

using namespace compass::sim;

namespace {
constexpr double kDeg = 180.0 / kPi;

void expect_near(V3 a, V3 b, double tol, const char* what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

// Magnetic scalar potential of a dipole (µT·m): B = −∇ψ, ψ = µ0/4π · (m·r)/r³.
double dipole_potential(V3 m, V3 r) {
  const double n = norm(r);
  return kMu0Over4Pi_ut_m_per_a * dot(m, r) / (n * n * n);
}
V3 minus_gradient(V3 m, V3 r) {
  const double h = 1e-7;
  V3 g;
  for (int i = 0; i < 3; ++i) {
    V3 a = r, b = r;
    a[i] += h;
    b[i] -= h;
    g[i] = -(dipole_potential(m, a) - dipole_potential(m, b)) / (2 * h);
  }
  return g;
}

DisturbanceSource magnet(SourceFrame frame, V3 position_m, V3 moment_am2) {
  DisturbanceSource s;
  s.kind = SourceKind::kMagnet;
  s.frame = frame;
  s.position_m = position_m;
  s.moment_am2 = moment_am2;
  s.ramp_s = 0;
  return s;
}
}  // namespace

TEST(Dipole, AxialAndEquatorialValues) {
  const V3 m{0, 0, 1e-3};  // 1e-3 A·m² along z
  // On the axis at 1 cm: 2 · 0.1 µT·m/A · 1e-3 A·m² / (1e-2 m)³ = 200 µT, along m.
  expect_near(dipole_field_ut(m, {0, 0, 0.01}), {0, 0, 200.0}, 1e-9, "axis");
  expect_near(dipole_field_ut(m, {0, 0, -0.01}), {0, 0, 200.0}, 1e-9, "axis, other side");
  // In the equatorial plane: half as strong, against m.
  expect_near(dipole_field_ut(m, {0.01, 0, 0}), {0, 0, -100.0}, 1e-9, "equator");
  expect_near(dipole_field_ut(m, {0, -0.01, 0}), {0, 0, -100.0}, 1e-9, "equator");
  expect_near(dipole_field_ut(m, {0, 0, 0}), {0, 0, 0}, 0, "at the dipole");
}

TEST(Dipole, IsMinusTheGradientOfItsPotentialAnywhere) {
  const V3 m{0.3e-3, -0.8e-3, 0.5e-3};
  for (const V3 r : {V3{0.012, 0.02, -0.007}, V3{-0.03, 0.001, 0.04}, V3{0.05, -0.05, 0.05}}) {
    const V3 b = dipole_field_ut(m, r), g = minus_gradient(m, r);
    expect_near(b, g, 1e-5 * norm(b), "B = -grad psi");
  }
}

TEST(Dipole, FallsWithTheCubeOfTheDistance) {
  const V3 m{1e-3, 2e-3, -0.5e-3};
  const V3 r{0.01, -0.004, 0.006};
  const V3 near = dipole_field_ut(m, r);
  for (double k : {2.0, 3.0, 5.0}) {
    const V3 far = dipole_field_ut(m, k * r);
    expect_near(k * k * k * far, near, 1e-9 * norm(near), "1/r^3");
  }
}

TEST(IronSphere, IsTheDipoleOfItsInducedMoment) {
  // A µr → ∞ sphere in B0 carries m = 4π a³ B0 / µ0 = a³ B0 / (µ0/4π).
  const V3 b0{20.0, 5.0, -45.0};
  const double a = 0.008;
  const V3 m = (a * a * a / kMu0Over4Pi_ut_m_per_a) * b0;
  for (const V3 r : {V3{0.025, 0, 0}, V3{-0.01, 0.02, 0.015}}) {
    expect_near(iron_sphere_field_ut(a, b0, r), dipole_field_ut(m, r), 1e-12, "induced dipole");
  }
  // At the pole (along B0) the field adds 2 (a/r)³ B0.
  const V3 u = (1.0 / norm(b0)) * b0;
  expect_near(iron_sphere_field_ut(a, b0, 0.02 * u), 2 * std::pow(a / 0.02, 3) * b0, 1e-9, "pole");
  expect_near(iron_sphere_field_ut(a, b0, 0.5 * a * u), {}, 0, "inside");
}

TEST(MagneticScene, AnAttachedMagnetTurnsWithTheBodyAWorldOneDoesNot) {
  const EnvironmentSettings env;
  const MotionProfile tumbling(ProfileId::kRandom, 5);
  MagneticScene body, world;
  body.add(magnet(SourceFrame::kBody, {0.03, 0.0, 0.01}, {0, 2e-3, 0}));
  world.add(magnet(SourceFrame::kWorld, {0.1, 0.05, 0.0}, {0.1, 0, 0.2}));
  const World wb(tumbling, env, &body), ww(tumbling, env, &world), plain(tumbling, env);
  const V3 b_body = dipole_field_ut({0, 2e-3, 0}, {-0.03, 0.0, -0.01});
  const V3 b_world = dipole_field_ut({0.1, 0, 0.2}, {-0.1, -0.05, 0.0});
  double turned_deg = 0;
  for (double t = 0.5; t < 40; t += 1.3) {
    const Truth a = wb.at(t), b = ww.at(t), c = plain.at(t);
    expect_near(a.disturbance_ut, b_body, 1e-9, "body-fixed: constant in body axes");
    expect_near(rotate(b.q_body_to_enu, b.disturbance_ut), b_world, 1e-9, "world-fixed: constant in ENU");
    expect_near(a.mag_ut, c.mag_ut + a.disturbance_ut, 1e-9, "Earth's field plus the magnet's");
    expect_near(b.mag_ut, c.mag_ut + b.disturbance_ut, 1e-9, "Earth's field plus the magnet's");
    turned_deg = std::fmax(turned_deg, 2 * std::acos(std::fmin(1.0, std::fabs(a.q_body_to_enu.w))) * kDeg);
  }
  EXPECT_GT(turned_deg, 90.0);  // the body really turned
  // The world-fixed magnet, seen from the body, changes as the body turns.
  const V3 d0 = ww.at(0.5).disturbance_ut, d1 = ww.at(6.5).disturbance_ut;
  EXPECT_GT(norm(d0 - d1), 0.1 * norm(d0));
}

TEST(MagneticScene, AttachedIronIsMagnetisedByTheEarthsFieldInBodyAxes) {
  const EnvironmentSettings env;
  const MotionProfile tumbling(ProfileId::kRandom, 9);
  MagneticScene scene;
  DisturbanceSource iron;
  iron.kind = SourceKind::kIron;
  iron.frame = SourceFrame::kBody;
  iron.position_m = {0, 0.02, -0.01};
  iron.radius_m = 0.006;
  iron.ramp_s = 0;
  scene.add(iron);
  const World w(tumbling, env, &scene);
  const V3 earth = earth_field_enu_ut(env);
  for (double t = 1; t < 30; t += 3.7) {
    const Truth tr = w.at(t);
    const V3 earth_body = rotate_inverse(tr.q_body_to_enu, earth);
    expect_near(tr.disturbance_ut, iron_sphere_field_ut(0.006, earth_body, {0, -0.02, 0.01}), 1e-9, "induced");
    expect_near(tr.mag_ut, earth_body + tr.disturbance_ut, 1e-9, "sum");
  }
}

TEST(MagneticScene, SourcesComeAndGoOnTheirSchedule) {
  DisturbanceSource s = magnet(SourceFrame::kBody, {0.04, 0, 0}, {0, 0, 2e-3});
  s.on_s = 10;
  s.off_s = 20;
  s.ramp_s = 1;
  MagneticScene scene;
  scene.add(s);
  const Q4 level{};
  const V3 earth{0, 20, -40};
  const V3 full = dipole_field_ut(s.moment_am2, -1.0 * s.position_m);
  expect_near(scene.field_body_ut(9.99, level, earth), {}, 0, "before");
  expect_near(scene.field_body_ut(11.0, level, earth), full, 1e-12, "in place after the ramp");
  expect_near(scene.field_body_ut(19.99, level, earth), full, 1e-12, "until taken away");
  expect_near(scene.field_body_ut(21.0, level, earth), {}, 0, "gone");
  // Brought in from 5x the distance: 1/125 of the field at the start, growing monotonically.
  EXPECT_NEAR(norm(scene.field_body_ut(10.0, level, earth)), norm(full) / 125.0, 1e-9);
  double last = 0;
  for (double t = 10.0; t <= 11.0; t += 0.05) {
    const double n = norm(scene.field_body_ut(t, level, earth));
    EXPECT_GE(n, last - 1e-12) << t;
    last = n;
  }
  // A world without a scene sees no disturbance at all.
  const World plain(MotionProfile(ProfileId::kStability60, 1), EnvironmentSettings{});
  expect_near(plain.at(15).disturbance_ut, {}, 0, "no scene");
}

TEST(FastBreaks, FastMovesAndStillBreaks) {
  ProfileId id{};
  ASSERT_TRUE(parse_profile("fastbreaks", id));
  EXPECT_STREQ(profile_name(id), "fastbreaks");
  const MotionProfile p(id, 31);
  double peak_dps = 0;
  std::size_t still_samples = 0, samples = 0;
  const double dt = 0.002;
  for (double t = 0; t < 3 * 13.2; t += dt) {
    const MotionState a = p.at(t), b = p.at(t + dt);
    const double rate_dps = norm(a.gyro_rad_s) * kDeg;
    peak_dps = std::fmax(peak_dps, rate_dps);
    ++samples;
    if (rate_dps == 0.0) ++still_samples;
    // The rate is the orientation's derivative: q(t+dt) ≈ q(t) ⊗ exp(ω dt / 2).
    const V3 step = rotation_vector(conj(a.q_body_to_enu) * b.q_body_to_enu);
    const V3 mid = 0.5 * (a.gyro_rad_s + b.gyro_rad_s);
    EXPECT_LT(norm(step - dt * mid), 2e-4) << t;
  }
  EXPECT_GT(peak_dps, 200.0);
  EXPECT_LT(peak_dps, 1024.0 * 0.6);  // inside the gyro's ±1024 dps range with margin
  // 6 s of every 13.2 s at rest.
  EXPECT_NEAR(double(still_samples) / double(samples), 6.0 / 13.2, 0.01);
  const MotionProfile same(id, 31), other(id, 32);
  EXPECT_DOUBLE_EQ(same.at(20.3).q_body_to_enu.x, p.at(20.3).q_body_to_enu.x);
  EXPECT_NE(other.at(20.3).q_body_to_enu.x, p.at(20.3).q_body_to_enu.x);
}

// BROAD's trials start at rest: restrandom holds still for 40 s, then tumbles exactly as random
// does from its start.
TEST(RestRandom, StillFirstThenRandomsOwnTumbles) {
  ProfileId id{};
  ASSERT_TRUE(parse_profile("restrandom", id));
  EXPECT_STREQ(profile_name(id), "restrandom");
  const MotionProfile rest(id, 11), tumbles(ProfileId::kRandom, 11);
  for (double t = 0; t < 40.0; t += 0.5) {
    const MotionState s = rest.at(t);
    EXPECT_TRUE(s.holding) << t;
    EXPECT_EQ(norm(s.gyro_rad_s), 0.0) << t;
    EXPECT_DOUBLE_EQ(s.q_body_to_enu.w, tumbles.at(0).q_body_to_enu.w) << t;
  }
  double turned = 0;
  for (double t = 40.0; t < 100.0; t += 0.01) {
    const MotionState a = rest.at(t), b = tumbles.at(t - 40.0);
    EXPECT_DOUBLE_EQ(a.q_body_to_enu.x, b.q_body_to_enu.x) << t;
    EXPECT_DOUBLE_EQ(a.gyro_rad_s.z, b.gyro_rad_s.z) << t;
    turned += norm(a.gyro_rad_s) * 0.01;
  }
  EXPECT_GT(turned, 10.0);  // rad: it does tumble
}

TEST(Scenarios, NamedUniqueWithEventsInsideTheRun) {
  std::set<std::string> names;
  ASSERT_GE(scenario_count(), 10u);
  bool attached[6] = {};
  for (std::uint32_t i = 0; i < scenario_count(); ++i) {
    const Scenario& s = scenario(i);
    EXPECT_TRUE(names.insert(s.name).second) << s.name;
    EXPECT_EQ(find_scenario(s.name), &s);
    EXPECT_GT(s.duration_s, s.score_from_s);
    ScenarioEvent ev[8];
    const std::uint32_t n = scenario_events(s, ev, 8);
    for (std::uint32_t k = 0; k < n; ++k) {
      EXPECT_LE(ev[k].t_s + kEventSettle_s + kEventWindow_s, s.duration_s + 1e-9) << s.name << " window ends in the run";
      if (k > 0) {
        EXPECT_LE(ev[k - 1].t_s, ev[k].t_s);
        EXPECT_GE(ev[k].t_s, ev[k - 1].t_s + kEventSettle_s + kEventWindow_s) << s.name << ": windows overlap the next event";
      }
    }
    const std::string name = s.name;
    if (name.rfind("attached_", 0) == 0 && name.size() == 12 && name.substr(10) == "cm") {
      const int cm = name[9] - '0';
      ASSERT_TRUE(cm >= 1 && cm <= 5) << name;
      attached[cm] = true;
      ASSERT_EQ(s.scene.count, 1u);
      EXPECT_EQ(s.scene.sources[0].frame, SourceFrame::kBody);
      EXPECT_NEAR(norm(s.scene.sources[0].position_m), 0.01 * cm, 1e-3) << name;
      EXPECT_EQ(n, 2u) << name << ": attached, then removed";
      // The same unit and motion as the reference, so the reference run is the same run without it.
      EXPECT_EQ(s.seed, find_scenario("reference")->seed);
      EXPECT_EQ(s.profile, find_scenario("reference")->profile);
      EXPECT_EQ(s.duration_s, find_scenario("reference")->duration_s);
    }
  }
  for (int cm = 1; cm <= 5; ++cm) EXPECT_TRUE(attached[cm]) << cm << " cm";
  EXPECT_EQ(find_scenario("no such scenario"), nullptr);
  ASSERT_NE(find_scenario("uncalibrated_sim0"), nullptr);
  EXPECT_EQ(find_scenario("uncalibrated_sim0")->calibration, ScenarioCalibration::kNone);
  ASSERT_NE(find_scenario("fast_breaks"), nullptr);
  EXPECT_EQ(find_scenario("fast_breaks")->profile, ProfileId::kFastBreaks);
}

TEST(Scenarios, AttachedMagnetsSpanStrongToModerate) {
  // Strong at 1 cm (several Earth fields), a few per cent of it at 4..5 cm, never clipping the
  // magnetometer's ±2 G range (±273 µT per axis) together with the Earth's field.
  const EnvironmentSettings env;
  const double earth = env.field_ut;
  double at_cm[6] = {};
  for (int cm = 1; cm <= 5; ++cm) {
    const Scenario& s = *find_scenario(("attached_" + std::to_string(cm) + "cm").c_str());
    const World w(MotionProfile(s.profile, s.seed), env, &s.scene);
    const Truth t = w.at(100.0);  // attached
    at_cm[cm] = norm(t.disturbance_ut);
    for (int i = 0; i < 3; ++i) EXPECT_LT(std::fabs(t.mag_ut[i]), 273.0 - 3 * 8.0) << cm;
    EXPECT_DOUBLE_EQ(norm(w.at(30.0).disturbance_ut), 0.0) << "not yet attached";
    EXPECT_DOUBLE_EQ(norm(w.at(200.0).disturbance_ut), 0.0) << "removed";
  }
  EXPECT_GT(at_cm[1], 3 * earth);
  EXPECT_LT(at_cm[4], 0.08 * earth);
  EXPECT_LT(at_cm[5], 0.04 * earth);
  EXPECT_GT(at_cm[5], 0.02 * earth);
  for (int cm = 2; cm <= 5; ++cm) EXPECT_NEAR(at_cm[cm] * cm * cm * cm, at_cm[1], 1e-9 * at_cm[1]);
}

TEST(Scenarios, DeterministicForASeed) {
  const Scenario& s = *find_scenario("attached_3cm");
  const World a(MotionProfile(s.profile, s.seed), EnvironmentSettings{}, &s.scene);
  const World b(MotionProfile(s.profile, s.seed), EnvironmentSettings{}, &s.scene);
  const World other(MotionProfile(s.profile, s.seed + 1), EnvironmentSettings{}, &s.scene);
  bool differs = false;
  for (double t = 0; t < s.duration_s; t += 0.77) {
    const Truth x = a.at(t), y = b.at(t), z = other.at(t);
    EXPECT_EQ(x.mag_ut.x, y.mag_ut.x);
    EXPECT_EQ(x.mag_ut.y, y.mag_ut.y);
    EXPECT_EQ(x.q_body_to_enu.w, y.q_body_to_enu.w);
    differs = differs || z.q_body_to_enu.w != x.q_body_to_enu.w;
  }
  EXPECT_TRUE(differs);
}

namespace {
// Integrates the world's true body rate from t0 to t1 (midpoint rule) onto its orientation at t0.
Q4 integrate_gyro(const World& w, double t0, double t1, double dt = 2e-5) {
  Q4 q = w.at(t0).q_body_to_enu;
  for (double t = t0; t < t1 - 1e-12; t += dt) {
    const double h = std::fmin(dt, t1 - t);
    const V3 omega = w.at(t + h / 2).gyro_rad_s;
    q = normalized(q * axis_angle(omega, norm(omega) * h));
  }
  return q;
}
double angle_between(Q4 a, Q4 b) {
  const double d = std::fabs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
  return 2.0 * std::acos(std::fmin(1.0, d));
}
}  // namespace

TEST(MechanicalScene, TapsFallOnTheirScheduleWithAnImpulseAndARecoilTheGyroSees) {
  const Scenario& s = *find_scenario("tapping");
  ASSERT_TRUE(s.scene.count == 0 && !s.shaking.empty());
  const MechanicalScene& m = s.shaking;
  std::vector<MechanicalScene::Tap> taps;
  for (MechanicalScene::Tap t{}; m.tap(std::uint32_t(taps.size()), taps.empty() ? m.taps.on_s : taps.back().t_s, t);)
    taps.push_back(t);
  // BROAD's trial 24: 23 taps in 105 s, 3..7 s apart.
  ASSERT_GE(taps.size(), 15u);
  ASSERT_LE(taps.size(), 37u);
  for (std::size_t k = 0; k < taps.size(); ++k) {
    EXPECT_GE(taps[k].t_s, m.taps.on_s);
    EXPECT_LT(taps[k].t_s, m.taps.off_s);
    if (k == 0) continue;
    EXPECT_GE(taps[k].t_s - taps[k - 1].t_s, m.taps.interval_min_s);
    EXPECT_LE(taps[k].t_s - taps[k - 1].t_s, m.taps.interval_max_s);
  }
  const World shaken(MotionProfile(s.profile, s.seed), EnvironmentSettings{}, nullptr, &m);
  const World calm(MotionProfile(s.profile, s.seed), EnvironmentSettings{});
  for (std::size_t k : {std::size_t(0), taps.size() / 2, taps.size() - 1}) {
    const MechanicalScene::Tap& tap = taps[k];
    // The impulse: the specific force jumps by the drawn peak, and is gone 10 ring times later.
    const V3 jump = shaken.at(tap.t_s).acc_m_s2 - shaken.at(tap.t_s - 1e-7).acc_m_s2;
    EXPECT_NEAR(norm(jump), tap.peak_m_s2, 1e-6 * tap.peak_m_s2) << k;
    EXPECT_GE(tap.peak_m_s2, 60.0);
    EXPECT_LE(tap.peak_m_s2, 150.0);
    // No impulse is left 10 ring times later: gravity alone (in the body the recoil turned).
    EXPECT_NEAR(norm(shaken.at(tap.t_s + 10 * m.taps.ring_tau_s + 0.001).acc_m_s2), kGravity_m_s2, 1e-9) << k;
    // The recoil turns the case by the drawn angle, and the true rate integrates to the true
    // orientation across it (the gyroscope sees a real rotation, as on BROAD).
    const double t0 = tap.t_s - 0.01, t1 = tap.t_s + m.taps.recoil_delay_s + m.taps.recoil_s + 0.01;
    EXPECT_LT(angle_between(integrate_gyro(shaken, t0, t1), shaken.at(t1).q_body_to_enu), 1e-4) << k;
    EXPECT_GT(angle_between(integrate_gyro(calm, t0, t1), shaken.at(t1).q_body_to_enu), 0.5 * tap.angle_rad) << k;
    // The field the magnetometer sees is the Earth's in the turned body, nothing more.
    EXPECT_NEAR(norm(shaken.at(t1).mag_ut), EnvironmentSettings{}.field_ut, 1e-9) << k;
  }
}

TEST(MechanicalScene, VibrationHasTheMeasuredLevelsAndLeavesTheOrientationAlone) {
  const Scenario& s = *find_scenario("vibration");
  const MechanicalScene& m = s.shaking;
  ASSERT_TRUE(m.vibration.off_s > m.vibration.on_s);
  const World shaken(MotionProfile(s.profile, s.seed), EnvironmentSettings{}, nullptr, &m);
  const World calm(MotionProfile(s.profile, s.seed), EnvironmentSettings{});
  double acc[3] = {}, gyro[3] = {};
  std::size_t n = 0;
  for (double t = 50.0; t < 60.0; t += 0.00137, ++n) {
    const Truth a = shaken.at(t), b = calm.at(t);
    ASSERT_EQ(a.q_body_to_enu.w, b.q_body_to_enu.w);
    ASSERT_EQ(a.mag_ut.x, b.mag_ut.x);
    const V3 da = a.acc_m_s2 - b.acc_m_s2, dg = a.gyro_rad_s - b.gyro_rad_s;
    for (int i = 0; i < 3; ++i) {
      acc[i] += da[i] * da[i];
      gyro[i] += dg[i] * dg[i];
    }
  }
  // BROAD's trial 26 while still: 3.1 / 3.1 / 1.5 m/s² and 0.096 / 0.058 / 0.044 rad/s RMS.
  const double acc_rms[3] = {3.1, 3.1, 1.5}, gyro_rms[3] = {0.096, 0.058, 0.044};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(std::sqrt(acc[i] / double(n)), acc_rms[i], 0.03 * acc_rms[i]) << i;
    EXPECT_NEAR(std::sqrt(gyro[i] / double(n)), gyro_rms[i], 0.03 * gyro_rms[i]) << i;
  }
  const Truth before = shaken.at(40.0), after = shaken.at(170.0);
  EXPECT_EQ(before.acc_m_s2.x, calm.at(40.0).acc_m_s2.x) << "off before 45 s";
  EXPECT_EQ(after.gyro_rad_s.y, calm.at(170.0).gyro_rad_s.y) << "off after 165 s";
  // The phone scenario is the same motor plus the phone's own field, fixed to the body.
  const Scenario& phone = *find_scenario("phone_vibration");
  EXPECT_EQ(phone.shaking.vibration.frequency_hz, m.vibration.frequency_hz);
  ASSERT_EQ(phone.scene.count, 1u);
  EXPECT_EQ(phone.scene.sources[0].frame, SourceFrame::kBody);
  const World w(MotionProfile(phone.profile, phone.seed), EnvironmentSettings{}, &phone.scene);
  EXPECT_NEAR(norm(w.at(1.0).disturbance_ut), 4.7, 1e-6);
  EXPECT_NEAR(norm(w.at(100.0).disturbance_ut), 4.7, 1e-6);
}

TEST(Scenarios, BroadsAttachedMagnetKeepsItsShareOfTheHorizontalField) {
  // Trial 32's 58.3 uT at "1 cm" on BROAD's 15.8 uT horizontal field, scaled by 1/d^3 and to this
  // place's horizontal field.
  const EnvironmentSettings env;
  const double h = env.field_ut * std::cos(env.inclination_deg * kPi / 180.0);
  for (int cm : {4, 5}) {
    const Scenario& s = *find_scenario(("attached_broad_" + std::to_string(cm) + "cm").c_str());
    ASSERT_EQ(s.scene.count, 1u);
    const World w(MotionProfile(s.profile, s.seed), env, &s.scene);
    const double share = norm(w.at(100.0).disturbance_ut) / h;
    EXPECT_NEAR(share, 58.3 / 15.84 / (cm * cm * cm), 0.03 * share) << cm;
    EXPECT_DOUBLE_EQ(norm(w.at(30.0).disturbance_ut), 0.0);
    EXPECT_EQ(s.seed, find_scenario("reference")->seed);
  }
}
