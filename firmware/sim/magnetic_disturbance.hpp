// Magnetic disturbances near a simulated compass: permanent magnets (point dipoles) and pieces of
// iron (high-permeability spheres, magnetised by the field they sit in), either fixed to the
// compass's body (they turn with it: a change of hard or soft iron) or fixed in the world (the
// compass turns in place, the source stays where it is). Each source is present during a time
// window and is brought in and taken away over a short ramp, as a hand would.
//
// Field of a point dipole of moment m (A·m²) at displacement r (m) from it:
//   B = µ0/(4π r³) · (3 (m·r̂) r̂ − m),  µ0/4π = 1e-7 T·m/A = 0.1 µT·m/A.
// A sphere of radius a with µr ≫ 1 in a field B0 carries the induced moment 4π a³ B0 / µ0, so its
// field is (a/r)³ · (3 (B0·r̂) r̂ − B0): a soft-iron term, linear in the field it is magnetised by.
#pragma once

#include <cstdint>

#include "sim/sim_math.hpp"

namespace compass::sim {

inline constexpr double kMu0Over4Pi_ut_m_per_a = 0.1;  // µ0/4π in µT·m/A

// Field (µT) at displacement r_m from a point dipole of moment moment_am2; zero at r = 0.
inline V3 dipole_field_ut(V3 moment_am2, V3 r_m) {
  const double r = norm(r_m);
  if (r <= 0.0) return {};
  const V3 u = (1.0 / r) * r_m;
  return (kMu0Over4Pi_ut_m_per_a / (r * r * r)) * (3.0 * dot(moment_am2, u) * u - moment_am2);
}

// Field (µT) at displacement r_m from the centre of a high-permeability sphere of radius radius_m
// sitting in the uniform field b0_ut; zero inside the sphere (the model holds outside only).
inline V3 iron_sphere_field_ut(double radius_m, V3 b0_ut, V3 r_m) {
  const double r = norm(r_m);
  if (r <= radius_m) return {};
  const V3 u = (1.0 / r) * r_m;
  const double k = (radius_m / r) * (radius_m / r) * (radius_m / r);
  return k * (3.0 * dot(b0_ut, u) * u - b0_ut);
}

enum class SourceKind : std::uint8_t {
  kMagnet,  // permanent dipole: moment_am2
  kIron,    // soft-iron sphere: radius_m, magnetised by the Earth's field
};

enum class SourceFrame : std::uint8_t {
  kBody,   // position and moment in body axes: the source turns with the compass
  kWorld,  // position and moment in ENU: the compass turns in place, the source stays
};

struct DisturbanceSource {
  SourceKind kind{SourceKind::kMagnet};
  SourceFrame frame{SourceFrame::kBody};
  V3 position_m{};      // of the source's centre, relative to the sensor (body axes or ENU)
  V3 moment_am2{};      // kMagnet (body axes or ENU, as position)
  double radius_m{0};   // kIron
  double on_s{0};       // brought in from here ...
  double off_s{1e12};   // ... taken away from here (taken away at once: never present if off <= on)
  double ramp_s{1.0};   // time to bring it in from far away (and to take it away)
  // Where the ramp starts (and the removal ends), as a multiple of the final distance; the field
  // falls with its cube (at 5× distance: 1/125), so the jump at the ends of the window is small.
  double approach_factor{5.0};
  bool present(double t_s) const { return t_s >= on_s && t_s < off_s + ramp_s && off_s > on_s; }
  // Distance scale at t: 1 while fully there, up to approach_factor at the ends of the window.
  double distance_scale(double t_s) const {
    double f = 1.0;  // 0 far away .. 1 in place (raised cosine)
    if (ramp_s > 0) {
      if (t_s < on_s + ramp_s) f = 0.5 - 0.5 * std::cos(kPi * (t_s - on_s) / ramp_s);
      else if (t_s >= off_s) f = 0.5 + 0.5 * std::cos(kPi * (t_s - off_s) / ramp_s);
    }
    return 1.0 + (approach_factor - 1.0) * (1.0 - f);
  }
};

// Every source near one compass (a fixed number, no heap).
struct MagneticScene {
  static constexpr std::uint32_t kMaxSources = 4;
  DisturbanceSource sources[kMaxSources]{};
  std::uint32_t count{0};
  bool add(const DisturbanceSource& s) {
    if (count >= kMaxSources) return false;
    sources[count++] = s;
    return true;
  }
  // Field of every present source at the sensor, body axes (µT). q: body → ENU; earth_enu_ut: the
  // Earth's field that magnetises the iron (interaction between sources is neglected).
  V3 field_body_ut(double t_s, Q4 q, V3 earth_enu_ut) const {
    V3 sum{};
    for (std::uint32_t i = 0; i < count; ++i) {
      const DisturbanceSource& s = sources[i];
      if (!s.present(t_s)) continue;
      const V3 r = -s.distance_scale(t_s) * s.position_m;  // from the source to the sensor
      if (s.frame == SourceFrame::kBody) {
        sum = sum + (s.kind == SourceKind::kMagnet ? dipole_field_ut(s.moment_am2, r)
                                                   : iron_sphere_field_ut(s.radius_m, rotate_inverse(q, earth_enu_ut), r));
      } else {
        const V3 b = s.kind == SourceKind::kMagnet ? dipole_field_ut(s.moment_am2, r)
                                                   : iron_sphere_field_ut(s.radius_m, earth_enu_ut, r);
        sum = sum + rotate_inverse(q, b);
      }
    }
    return sum;
  }
};

}  // namespace compass::sim
