// The true orientation trajectory of a simulated compass, by name (the thesis's tests and two more):
//   static12     heading 0..330° (30° steps, level), roll −180..150° (30°), pitch −90..75° (15°),
//                holding 5 s at each position, 3 s smooth moves between them; repeats.
//   dynamic12    the same positions passed through by continuous constant-rate turntable rotation
//                (30°/s about z, y, then x), 2 s pauses between the axes; repeats.
//   stability60  still at 0/0/0 (the thesis's 60 s stability test; holds for ever).
//   tempsweep    still and level while the temperature steps −20..40 °C by 10 °C (60 s ramp, 120 s hold).
//   calibration  what a user does to calibrate (111 s, the same for every unit): the six faces on a
//                level table (each body axis exactly up, 4 s each, 2.5 s moves between them), then
//                a tumble through 24 fixed, well-spread orientations (gravity >= 12° from every body
//                axis) with 1.5 s rests between 1.5 s moves; ends back at the first face (level).
//   random       seeded tumbles: a uniformly random orientation every 4 s, reached in 1..3.5 s.
//   restrandom   40 s at rest, then random's tumbles (the same ones, 40 s later): BROAD's trials
//                start at rest, and its magnets go on there.
//   thermal      a chamber run for the temperature calibration: at -30..50 °C in 10 °C steps, 90 s
//                level, a 4 s flip, 90 s upside down (body z down: z's bias tempco apart from its
//                sensitivity's), a 4 s flip back, then a 60 s ramp to the next step, still and level.
//   fastbreaks   fast rotation with breaks: 6 s at rest, then 12 fast moves of 0.6 s each through
//                seeded random orientations (raised-cosine rate, peaks up to 470 °/s), repeated
//                every 13.2 s.
// Every segment is computed from its index alone (random access), so models may look at any time.
#pragma once

#include <cstdint>

#include "sim/sim_math.hpp"

namespace compass::sim {

enum class ProfileId : std::uint8_t { kStatic12, kDynamic12, kStability60, kTempSweep, kCalibration, kRandom,
                                       kThermal, kFastBreaks, kRestRandom };

// Parse a profile name; false if unknown.
bool parse_profile(const char* name, ProfileId& out);
const char* profile_name(ProfileId id);

struct MotionState {
  Q4 q_body_to_enu{};
  V3 gyro_rad_s{};        // true angular rate, body frame
  double temperature_c{25.0};
  std::uint32_t position_index{0};  // which waypoint (for the truth file)
  bool holding{true};               // at rest at a waypoint
};

class MotionProfile {
 public:
  MotionProfile(ProfileId id, std::uint64_t seed, double ambient_temperature_c = 25.0);
  MotionState at(double t_s) const;
  ProfileId id() const { return id_; }
  // Length of one pass through the profile (s); 0 for profiles that hold for ever.
  double cycle_s() const;
  // Waypoints without end (random, restrandom, fastbreaks): never wraps round.
  bool endless() const;

 private:
  struct Waypoint {
    Q4 q{};
    double temperature_c{25.0};
  };
  struct Slot {
    double hold_s;  // time at the waypoint
    double move_s;  // time to the next waypoint
    bool constant_rate;
  };
  std::uint32_t waypoint_count() const;
  Waypoint waypoint(std::uint32_t k) const;  // k < waypoint_count() for finite profiles
  Slot slot(std::uint32_t k) const;

  ProfileId id_;
  std::uint64_t seed_;
  double ambient_c_;
};

}  // namespace compass::sim
