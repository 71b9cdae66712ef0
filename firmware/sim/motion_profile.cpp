#include "sim/motion_profile.hpp"

#include <cstring>

#include "sim/rng.hpp"

namespace compass::sim {

namespace {
struct NamedProfile {
  const char* name;
  ProfileId id;
};
constexpr NamedProfile kProfiles[] = {
    {"static12", ProfileId::kStatic12},       {"dynamic12", ProfileId::kDynamic12},
    {"stability60", ProfileId::kStability60}, {"tempsweep", ProfileId::kTempSweep},
    {"calibration", ProfileId::kCalibration}, {"random", ProfileId::kRandom},
    {"thermal", ProfileId::kThermal},         {"fastbreaks", ProfileId::kFastBreaks},
    {"restrandom", ProfileId::kRestRandom},
};
constexpr std::uint32_t kRandomWaypoints = 0x7FFFFFFF;  // effectively endless
// calibration: six faces, then a tumble with short rests (see the header).
constexpr std::uint32_t kCalibrationFaces = 6;
constexpr std::uint32_t kCalibrationTumble = 24;
constexpr double kRandomSlot_s = 4.0;
constexpr double kRestFirst_s = 40.0;  // restrandom: at rest this long before the tumbles
// thermal: three waypoints per temperature step (level, upside down, level again).
constexpr std::uint32_t kThermalSteps = 9;
constexpr double kThermalFirst_c = -30.0, kThermalStep_c = 10.0;
// fastbreaks: one rest, then fast moves, per block (see the header).
constexpr std::uint32_t kFastBlockWaypoints = 12;
constexpr double kFastBreak_s = 6.0, kFastMove_s = 0.6;
constexpr double kFastBlock_s = kFastBreak_s + kFastBlockWaypoints * kFastMove_s;

// The 36 static/dynamic positions: 12 headings, 12 rolls, 12 pitches.
Q4 twelve_position(std::uint32_t k) {
  const std::uint32_t group = k / 12, i = k % 12;
  if (group == 0) return from_heading_pitch_roll(30.0 * i * kDegToRad, 0, 0);
  if (group == 1) return from_heading_pitch_roll(0, 0, (-180.0 + 30.0 * i) * kDegToRad);
  return from_heading_pitch_roll(0, (-90.0 + 15.0 * i) * kDegToRad, 0);
}

// dynamic12: heading 0..360 (13 waypoints), roll −180..180 (13), pitch −90..75 (12).
Q4 turntable_position(std::uint32_t k) {
  if (k <= 12) return from_heading_pitch_roll(30.0 * k * kDegToRad, 0, 0);
  if (k <= 25) return from_heading_pitch_roll(0, 0, (-180.0 + 30.0 * (k - 13)) * kDegToRad);
  return from_heading_pitch_roll(0, (-90.0 + 15.0 * (k - 26)) * kDegToRad, 0);
}

// Unit quaternion uniformly distributed on S³ (Shoemake), from a per-waypoint stream.
Q4 random_orientation(std::uint64_t seed, std::uint32_t k) {
  Rng rng(seed * 0x9E3779B97F4A7C15ull + k);
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return {a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2), b * std::sin(2 * kPi * u3), b * std::cos(2 * kPi * u3)};
}
// Face k of the calibration: a body axis straight up (+z, +y, +x, -z, -y, -x: 90° apart in turn),
// each at its own heading so the faces also see the field from different sides.
Q4 calibration_face(std::uint32_t k) {
  const V3 axis[6] = {{1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const double angle_deg[6] = {0, 90, -90, 180, -90, 90};
  const double heading_deg[6] = {0, 45, 100, 160, 220, 290};
  return axis_angle({0, 0, 1}, -heading_deg[k] * kDegToRad) * axis_angle(axis[k], angle_deg[k] * kDegToRad);
}

// Tumble orientation j: uniformly random from a fixed stream, but with gravity at least 12° from
// every body axis, so that no tumble rest can pass for one of the faces.
Q4 calibration_tumble(std::uint32_t j) {
  const double limit = std::cos(12.0 * kDegToRad);
  Q4 q{};
  for (std::uint32_t attempt = 0; attempt < 64; ++attempt) {
    q = random_orientation(0xCA11B2A7E5ull, j * 64 + attempt);
    const V3 up = rotate_inverse(q, {0, 0, 1});
    if (std::fabs(up.x) < limit && std::fabs(up.y) < limit && std::fabs(up.z) < limit) break;
  }
  return q;
}
}  // namespace

bool parse_profile(const char* name, ProfileId& out) {
  for (const auto& p : kProfiles) {
    if (std::strcmp(p.name, name) == 0) {
      out = p.id;
      return true;
    }
  }
  return false;
}

const char* profile_name(ProfileId id) {
  for (const auto& p : kProfiles) {
    if (p.id == id) return p.name;
  }
  return "?";
}

MotionProfile::MotionProfile(ProfileId id, std::uint64_t seed, double ambient_temperature_c)
    : id_(id), seed_(seed), ambient_c_(ambient_temperature_c) {}

std::uint32_t MotionProfile::waypoint_count() const {
  switch (id_) {
    case ProfileId::kStatic12: return 36;
    case ProfileId::kDynamic12: return 38;
    case ProfileId::kStability60: return 1;
    case ProfileId::kTempSweep: return 7;
    case ProfileId::kCalibration: return kCalibrationFaces + kCalibrationTumble;
    case ProfileId::kRandom:
    case ProfileId::kRestRandom:
    case ProfileId::kFastBreaks: return kRandomWaypoints;
    case ProfileId::kThermal: return 3 * kThermalSteps;
  }
  return 1;
}

MotionProfile::Waypoint MotionProfile::waypoint(std::uint32_t k) const {
  Waypoint w;
  w.temperature_c = ambient_c_;
  switch (id_) {
    case ProfileId::kStatic12: w.q = twelve_position(k); break;
    case ProfileId::kDynamic12: w.q = turntable_position(k); break;
    case ProfileId::kStability60: break;
    case ProfileId::kTempSweep: w.temperature_c = -20.0 + 10.0 * k; break;
    case ProfileId::kCalibration:
      // The six faces, then a fixed tumble through well-spread orientations (the same for every
      // unit): every body axis points along and against the field at some time, as a sphere fit or
      // min/max needs, and the gyroscope turns about every axis between rests.
      w.q = k < kCalibrationFaces ? calibration_face(k) : calibration_tumble(k - kCalibrationFaces);
      break;
    case ProfileId::kRandom:
    case ProfileId::kRestRandom: w.q = random_orientation(seed_, k); break;
    case ProfileId::kFastBreaks: w.q = random_orientation(seed_ ^ 0xFA57B4EA5ull, k); break;
    case ProfileId::kThermal:
      w.temperature_c = kThermalFirst_c + kThermalStep_c * (k / 3);
      if (k % 3 == 1) w.q = from_heading_pitch_roll(0, 0, kPi);  // upside down: roll 180°
      break;
  }
  return w;
}

MotionProfile::Slot MotionProfile::slot(std::uint32_t k) const {
  switch (id_) {
    case ProfileId::kStatic12: return {5.0, 3.0, false};
    case ProfileId::kDynamic12:
      // 30°/s through each sweep (1 s per 30° heading/roll step, 0.5 s per 15° pitch step); a 2 s
      // pause and a smooth 6 s (4 s back to level) transfer between the axes.
      if (k == 12 || k == 25) return {0.0, 6.0, false};
      if (k == 37) return {0.0, 4.0, false};
      if (k == 0 || k == 13 || k == 26) return {2.0, k == 26 ? 0.5 : 1.0, true};
      return {0.0, k > 26 ? 0.5 : 1.0, true};
    case ProfileId::kStability60: return {1e12, 0.0, false};
    case ProfileId::kTempSweep: return {120.0, 60.0, false};
    case ProfileId::kCalibration:
      // 4 s on each face, 2.5 s between faces; 1.5 s rests and 1.5 s moves through the tumble.
      return k < kCalibrationFaces ? Slot{4.0, 2.5, false} : Slot{1.5, 1.5, false};
    case ProfileId::kRandom:
    case ProfileId::kRestRandom: {
      Rng rng(seed_ * 0xD1B54A32D192ED03ull + k);
      const double move = rng.uniform(1.0, 3.5);
      return {kRandomSlot_s - move, move, false};
    }
    case ProfileId::kFastBreaks: return {k % kFastBlockWaypoints == 0 ? kFastBreak_s : 0.0, kFastMove_s, false};
    case ProfileId::kThermal:
      // Level hold, flip, upside-down hold, flip back, ramp (the last ramp returns to the start).
      if (k % 3 == 2) return {0.0, 60.0, false};
      return {90.0, 4.0, false};
  }
  return {1.0, 0.0, false};
}

bool MotionProfile::endless() const {
  return id_ == ProfileId::kRandom || id_ == ProfileId::kRestRandom || id_ == ProfileId::kFastBreaks;
}

double MotionProfile::cycle_s() const {
  if (id_ == ProfileId::kStability60 || endless()) return 0.0;
  double total = 0;
  for (std::uint32_t k = 0; k < waypoint_count(); ++k) total += slot(k).hold_s + slot(k).move_s;
  return total;
}

MotionState MotionProfile::at(double t_s) const {
  if (t_s < 0) t_s = 0;
  if (id_ == ProfileId::kRestRandom) {
    // At rest where random starts, then random's own timeline.
    if (t_s < kRestFirst_s) {
      MotionState out;
      out.q_body_to_enu = waypoint(0).q;
      out.temperature_c = ambient_c_;
      out.holding = true;
      return out;
    }
    t_s -= kRestFirst_s;
  }
  std::uint32_t k = 0;
  double tau = t_s;
  if (id_ == ProfileId::kStability60) {
    k = 0;
  } else if (id_ == ProfileId::kRandom || id_ == ProfileId::kRestRandom) {
    k = static_cast<std::uint32_t>(t_s / kRandomSlot_s);
    tau = t_s - k * kRandomSlot_s;
  } else if (id_ == ProfileId::kFastBreaks) {
    const auto block = static_cast<std::uint32_t>(t_s / kFastBlock_s);
    tau = t_s - block * kFastBlock_s;
    k = block * kFastBlockWaypoints;
    while (k + 1 < (block + 1) * kFastBlockWaypoints && tau >= slot(k).hold_s + slot(k).move_s) {
      tau -= slot(k).hold_s + slot(k).move_s;
      ++k;
    }
  } else {
    const double cycle = cycle_s();
    tau = t_s - cycle * std::floor(t_s / cycle);
    while (k + 1 < waypoint_count() && tau >= slot(k).hold_s + slot(k).move_s) {
      tau -= slot(k).hold_s + slot(k).move_s;
      ++k;
    }
  }
  const Slot s = slot(k);
  const std::uint32_t next = (endless() || k + 1 < waypoint_count()) ? k + 1 : 0;
  const Waypoint a = waypoint(k);
  MotionState out;
  out.position_index = k;
  if (tau < s.hold_s || s.move_s <= 0.0) {
    out.q_body_to_enu = a.q;
    out.temperature_c = a.temperature_c;
    out.holding = true;
    return out;
  }
  const Waypoint b = waypoint(next);
  const double u = (tau - s.hold_s) / s.move_s;  // 0..1 through the move
  // Position along the move and its time derivative: linear for a turntable at constant rate,
  // otherwise a raised cosine (rate starts and ends at zero).
  double f, df_dt;
  if (s.constant_rate) {
    f = u;
    df_dt = 1.0 / s.move_s;
  } else {
    f = 0.5 - 0.5 * std::cos(kPi * u);
    df_dt = 0.5 * kPi * std::sin(kPi * u) / s.move_s;
  }
  // Rotation from a to b about a fixed body axis. For the turntable's full turns the step is the
  // 30° one; for dynamic12's pitch return the long way (165°) is the direct one too.
  const V3 r = rotation_vector(conj(a.q) * b.q);
  const double angle = norm(r);
  out.q_body_to_enu = normalized(a.q * axis_angle(r, f * angle));
  out.gyro_rad_s = df_dt * r;
  out.temperature_c = a.temperature_c + f * (b.temperature_c - a.temperature_c);
  out.holding = false;
  return out;
}

}  // namespace compass::sim
