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

DisturbanceSource attached_magnet(double distance_m, double on_s, double off_s) {
  DisturbanceSource s;
  s.kind = SourceKind::kMagnet;
  s.frame = SourceFrame::kBody;
  s.position_m = distance_m * kAttachedDirection;
  s.moment_am2 = kAttachedMoment_am2 * kAttachedMomentDirection;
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

constexpr std::uint32_t kCount = 15;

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
      tumbling("magnet_4cm_throughout", "magnet at 4 cm from power-up to the end: iron the calibration never saw",
               one(attached_magnet(0.04, 0.0, 1e12))),
      tumbling("attached_iron", "steel sphere (8 mm) attached at 25 mm at 60 s, removed at 150 s: soft iron",
               one(attached_iron())),
      still("still_magnet", "still compass, magnet (0.3 A m2) put 15 cm away at 40 s, taken away at 120 s",
            one(world_magnet())),
      still("still_iron", "still compass, steel sphere (3 cm) put 8 cm away at 40 s, taken away at 120 s",
            one(world_iron())),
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
