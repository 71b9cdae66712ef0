#include "sim/scenario.hpp"

#include <cstring>

namespace compass::sim {

namespace {

// The attached magnet: 2e-3 A·m², the moment of a 1×1×2 mm NdFeB block (remanence ≈ 1.3 T,
// M ≈ 1e6 A/m). Its field at the sensor is ≈ 0.21 µT·cm³ / d³ with the geometry below: 214 µT at
// 1 cm (several times the Earth's 54 µT, yet no axis beyond the QMC5883L's ±273 µT at ±2 G with
// the Earth's field and the hard iron added), 27 µT at 2 cm, 7.9 µT at 3 cm, 3.3 µT at 4 cm and
// 1.7 µT at 5 cm: there the norm and the dip move by a few per cent, which a norm or dip check
// hardly sees, while the heading bends by up to 8° and 4° (against a horizontal field of 24 µT).
constexpr double kAttachedMoment_am2 = 2e-3;
// Where it sits (body axes, a direction off every axis) and how it points.
constexpr V3 kAttachedDirection{0.863, 0.432, -0.259};
constexpr V3 kAttachedMomentDirection{0.303, -0.808, 0.505};

// The shared timeline of the attach/remove runs: the magnet is brought in at 60 s and taken away
// at 150 s; the windows 30..60 s after each event (90..120 s, 180..210 s) end with the run.
constexpr double kAttach_s = 60.0, kRemove_s = 150.0, kAttachRun_s = 210.0;
constexpr std::uint64_t kTumbleSeed = 11;  // reference and every attach run: the same unit, the same motion
constexpr double kScoreFrom_s = 10.0;

// BROAD's attached magnet (trial 32, "1 cm"; tools/broad-disturbances.py): against the optical
// ground truth its calibrated field carries a body-fixed offset of 58.3 µT while the magnet is on
// (45..90 s, its 5 s means within 0.6 µT of that; a sphere fit of the field alone gives 58.4 µT),
// on a horizontal field of 15.8 µT (|B| 44.5 µT). Scaled by 1/d³ from the sensor, that magnet
// gives 0.91 µT at 4 cm and 0.47 µT at 5 cm (more if BROAD's distances are to the case rather than
// to the sensor). What it does to the heading is its share of the horizontal field, so here it
// keeps that share: 58.3 × 24.4 / 15.8 = 90 µT at 1 cm with this geometry (kAttachedMoment_am2
// gives 213.7 µT there), 1.40 µT at 4 cm and 0.72 µT at 5 cm (5.7 % and 2.9 % of H). The
// attached_4cm/5cm magnet (3.3 and 1.7 µT, 13.5 % and 7 % of H) is, in share of H, what trial 32's
// magnet gives at 4 and 5 cm from the case if the sensor sits ≈ 5 mm inside it.
constexpr double kBroadMoment_am2 = kAttachedMoment_am2 * 89.8 / 213.7;

DisturbanceSource attached_magnet(double distance_m, double on_s, double off_s,
                                  double moment_am2 = kAttachedMoment_am2) {
  DisturbanceSource s;
  s.kind = SourceKind::kMagnet;
  s.frame = SourceFrame::kBody;
  s.position_m = distance_m * kAttachedDirection;
  s.moment_am2 = moment_am2 * kAttachedMomentDirection;
  s.on_s = on_s;
  s.off_s = off_s;
  s.ramp_s = on_s > 0 ? 1.0 : 0.0;
  return s;
}

MagneticScene one(const DisturbanceSource& s) {
  MagneticScene scene;
  scene.add(s);
  return scene;
}

Scenario tumbling(const char* name, const char* description, const MagneticScene& scene) {
  return {name, description, ProfileId::kRandom, kTumbleSeed, kAttachRun_s, kScoreFrom_s, ScenarioCalibration::kExact,
          scene};
}

// BROAD's protocol for its attached magnets (trial 32): the compass at rest, the magnet put on
// there (at 25 s; the tumbles start at 40 s), carried through the motion and taken off while it
// turns (at 150 s). A magnet this weak shows only as a step of the field at rest.
constexpr double kAttachAtRest_s = 25.0;
Scenario attached_at_rest(const char* name, const char* description, double distance_m, double moment_am2) {
  return {name, description, ProfileId::kRestRandom, kTumbleSeed, kAttachRun_s, kScoreFrom_s, ScenarioCalibration::kExact,
          one(attached_magnet(distance_m, kAttachAtRest_s, kRemove_s, moment_am2))};
}

// A steel part attached: a sphere of 8 mm radius at 25 mm, (8/25)³ = 3.3 % of the field it sits
// in, up to 6.6 % along the line to it: a change of soft iron of 2..4 µT.
DisturbanceSource attached_iron() {
  DisturbanceSource s;
  s.kind = SourceKind::kIron;
  s.frame = SourceFrame::kBody;
  s.position_m = 0.025 * V3{-0.6, 0.0, -0.8};
  s.radius_m = 0.008;
  s.on_s = kAttach_s;
  s.off_s = kRemove_s;
  return s;
}

// Still compass (profile stability60): a magnet or a piece of iron put beside it at 40 s and taken
// away at 120 s; windows at 70..100 s and 150..180 s.
constexpr double kStillOn_s = 40.0, kStillOff_s = 120.0, kStillRun_s = 180.0;

// 0.3 A·m² (a 7 mm NdFeB cube) 15 cm to the east-north-east, a little below: 10 µT at the compass.
DisturbanceSource world_magnet() {
  DisturbanceSource s;
  s.kind = SourceKind::kMagnet;
  s.frame = SourceFrame::kWorld;
  s.position_m = 0.15 * V3{0.894, 0.436, -0.1};
  s.moment_am2 = 0.3 * V3{0.0, -0.6, 0.8};
  s.on_s = kStillOn_s;
  s.off_s = kStillOff_s;
  s.ramp_s = 2.0;
  return s;
}

// A steel tool: a sphere of 3 cm radius 8 cm away, north-west and level: (3/8)³ = 5.3 % of the
// Earth's field, 3..6 µT.
DisturbanceSource world_iron() {
  DisturbanceSource s;
  s.kind = SourceKind::kIron;
  s.frame = SourceFrame::kWorld;
  s.position_m = 0.08 * V3{-0.707, 0.707, 0.0};
  s.radius_m = 0.03;
  s.on_s = kStillOn_s;
  s.off_s = kStillOff_s;
  s.ramp_s = 2.0;
  return s;
}

// The same magnet on the table 20 cm away while the compass tumbles in place beside it (4.9 µT,
// fixed in the world): from 60 s to 150 s, as the attach runs.
DisturbanceSource world_magnet_beside_tumbling() {
  DisturbanceSource s = world_magnet();
  s.position_m = 0.20 * V3{-0.6, -0.8, 0.0};
  s.on_s = kAttach_s;
  s.off_s = kRemove_s;
  return s;
}

Scenario still(const char* name, const char* description, const MagneticScene& scene) {
  return {name, description, ProfileId::kStability60, kTumbleSeed, kStillRun_s, kScoreFrom_s,
          ScenarioCalibration::kExact, scene};
}

// Taps on the case, as BROAD's tapping trial (24: taps from 50 to 155 s of a turning compass); the
// figures are mechanical_disturbance.hpp's. The tap times, strengths and recoils are drawn from
// the unit's seed, so every seed gets its own sequence.
Scenario tapping() {
  Scenario s =
      tumbling("tapping", "tumbling, calibrated, tapped on the case every 3..7 s from 45 s to 155 s", MagneticScene{});
  s.shaking.taps.on_s = 45.0;
  s.shaking.taps.off_s = 155.0;
  return s;
}

// A phone's vibration motor running against the compass, as BROAD's phone-vibration trial (26:
// 45.5 s to 165 s): 41 Hz in the specific force and the angular rate, per axis as measured there.
VibrationSource phone_motor() {
  VibrationSource v;
  v.on_s = 45.0;
  v.off_s = 165.0;
  v.frequency_hz = 41.0;
  v.acc_rms_m_s2 = {3.1, 3.1, 1.5};
  v.gyro_rms_rad_s = {0.096, 0.058, 0.044};
  return v;
}

Scenario vibration() {
  Scenario s = tumbling("vibration",
                        "tumbling, calibrated, shaken at 41 Hz (a phone's motor, no magnet) from 45 s to 165 s",
                        MagneticScene{});
  s.shaking.vibration = phone_motor();
  return s;
}

// The phone itself: in trial 26 the calibrated field carries a body-fixed offset of 3.8 µT
// (-2.4, 0.2, -3.0 in the IMU's axes; fitted against the optical truth over the moving samples,
// tools/broad-disturbances.py) that no undisturbed trial shows (0.4-0.5 µT on 01 and 21; 1.6 µT
// on 24): the magnets of the phone's speaker and motor, which the stored calibration never saw.
// It is what spreads 26's world-frame field: with that offset taken out, the spread seen through
// the true attitude falls from 0.096 to 0.056 |B| (median), 24's level. Here it keeps its share
// of |B| (8.6 %): 4.7 µT, a dipole 6 cm behind the sensor, there from power-up (in 26 it shows
// whenever the compass turns; at rest it cannot be told from the Earth's field).
DisturbanceSource phone_magnet() {
  DisturbanceSource s;
  s.kind = SourceKind::kMagnet;
  s.frame = SourceFrame::kBody;
  s.position_m = 0.06 * V3{-0.5, 0.1, -0.86};
  const V3 direction{0.6, -0.64, 0.48};
  const double per_am2 = norm(dipole_field_ut(direction, -1.0 * s.position_m));
  s.moment_am2 = (4.7 / per_am2) * direction;
  s.on_s = 0.0;
  s.off_s = 1e12;
  s.ramp_s = 0.0;
  return s;
}

Scenario phone_vibration() {
  Scenario s = tumbling("phone_vibration",
                        "tumbling, calibrated, a phone (4.7 uT) against it from power-up, vibrating from 45 s to 165 s",
                        one(phone_magnet()));
  s.shaking.vibration = phone_motor();
  return s;
}

constexpr std::uint32_t kCount = 22;

const Scenario* table() {
  static const Scenario kTable[] = {
      tumbling("reference", "tumbling, calibrated, nothing near: the baseline of the attach runs", MagneticScene{}),
      tumbling("attached_1cm", "magnet attached 1 cm from the sensor at 60 s (214 uT), removed at 150 s",
               one(attached_magnet(0.01, kAttach_s, kRemove_s))),
      tumbling("attached_2cm", "magnet attached at 2 cm (27 uT) at 60 s, removed at 150 s",
               one(attached_magnet(0.02, kAttach_s, kRemove_s))),
      tumbling("attached_3cm", "magnet attached at 3 cm (7.9 uT) at 60 s, removed at 150 s",
               one(attached_magnet(0.03, kAttach_s, kRemove_s))),
      tumbling("attached_4cm", "magnet attached at 4 cm (3.3 uT) at 60 s, removed at 150 s",
               one(attached_magnet(0.04, kAttach_s, kRemove_s))),
      tumbling("attached_5cm", "magnet attached at 5 cm (1.7 uT) at 60 s, removed at 150 s",
               one(attached_magnet(0.05, kAttach_s, kRemove_s))),
      tumbling("attached_broad_4cm",
               "BROAD's attached magnet (its share of H) at 4 cm (1.40 uT) at 60 s, removed at 150 s",
               one(attached_magnet(0.04, kAttach_s, kRemove_s, kBroadMoment_am2))),
      tumbling("attached_broad_5cm",
               "BROAD's attached magnet (its share of H) at 5 cm (0.72 uT) at 60 s, removed at 150 s",
               one(attached_magnet(0.05, kAttach_s, kRemove_s, kBroadMoment_am2))),
      attached_at_rest("attached_4cm_at_rest",
                       "magnet attached at 4 cm (3.3 uT) at 25 s at rest, tumbling from 40 s, removed at 150 s",
                       0.04, kAttachedMoment_am2),
      attached_at_rest("attached_broad_4cm_at_rest",
                       "BROAD's attached magnet at 4 cm (1.40 uT) at 25 s at rest, tumbling from 40 s, removed at 150 s",
                       0.04, kBroadMoment_am2),
      tumbling("magnet_4cm_throughout", "magnet at 4 cm from power-up to the end: iron the calibration never saw",
               one(attached_magnet(0.04, 0.0, 1e12))),
      tumbling("attached_iron", "steel sphere (8 mm) attached at 25 mm at 60 s, removed at 150 s: soft iron",
               one(attached_iron())),
      still("still_magnet", "still compass, magnet (0.3 A m2) put 15 cm away at 40 s, taken away at 120 s",
            one(world_magnet())),
      still("still_iron", "still compass, steel sphere (3 cm) put 8 cm away at 40 s, taken away at 120 s",
            one(world_iron())),
      tapping(),
      vibration(),
      phone_vibration(),
      tumbling("world_magnet", "tumbling in place beside a magnet (0.3 A m2, 20 cm) put there at 60 s, gone at 150 s",
               one(world_magnet_beside_tumbling())),
      {"fast_breaks", "fast rotation (up to 470 deg/s) with 6 s breaks, calibrated", ProfileId::kFastBreaks, 31,
       240.0, kScoreFrom_s, ScenarioCalibration::kExact, {}},
      {"fast_breaks_gyro_scale", "as fast_breaks, the gyroscope's scale (+-3 %) and cross-axis not calibrated",
       ProfileId::kFastBreaks, 31, 240.0, kScoreFrom_s, ScenarioCalibration::kExactGyroScale, {}},
      // The two units compassd --simulate 2 starts (compass-sim's seeds for sim0 and sim1).
      {"uncalibrated_sim0", "tumbling, nothing calibrated (hard and soft iron as drawn): compassd's sim0",
       ProfileId::kRandom, 1000003, 300.0, kScoreFrom_s, ScenarioCalibration::kNone, {}},
      {"uncalibrated_sim1", "tumbling, nothing calibrated (hard and soft iron as drawn): compassd's sim1",
       ProfileId::kRandom, 1000004, 300.0, kScoreFrom_s, ScenarioCalibration::kNone, {}},
  };
  static_assert(sizeof kTable / sizeof kTable[0] == kCount, "kCount");
  return kTable;
}

}  // namespace

std::uint32_t scenario_count() { return kCount; }

const Scenario& scenario(std::uint32_t index) { return table()[index < scenario_count() ? index : 0]; }

const Scenario* find_scenario(const char* name) {
  for (std::uint32_t i = 0; i < scenario_count(); ++i)
    if (std::strcmp(table()[i].name, name) == 0) return &table()[i];
  return nullptr;
}

std::uint32_t scenario_events(const Scenario& s, ScenarioEvent* out, std::uint32_t max) {
  std::uint32_t n = 0;
  auto put = [&](ScenarioEvent::Kind kind, double t) {
    if (t <= 0.0 || t >= s.duration_s || n >= max) return;
    std::uint32_t i = n++;
    for (; i > 0 && out[i - 1].t_s > t; --i) out[i] = out[i - 1];
    out[i] = {kind, t};
  };
  for (std::uint32_t i = 0; i < s.scene.count; ++i) {
    const DisturbanceSource& src = s.scene.sources[i];
    if (src.off_s <= src.on_s) continue;
    put(ScenarioEvent::kAttach, src.on_s);
    put(ScenarioEvent::kRemove, src.off_s);
  }
  return n;
}

}  // namespace compass::sim
