// compass-eval turntable --profile static12|dynamic12|stability60|tempsweep [--seed S]
//                        [--repetitions N] [--json] [--without ERROR_SOURCE]...
// The thesis's turntable chapter in simulation: one simulated unit (h-device's datasheet-based
// error models) is calibrated on a tumble by each pipeline's own method (min/max for `thesis`,
// the full procedure for `device` and `host`: six-face accelerometer matrix, ellipsoid + alignment,
// gyro bias and matrix, on the user's calibration recording (calibration_recording.hpp)), then runs the
// profile; errors against the simulator's truth use BROAD's quaternion heading formula (signed)
// and the Euler roll/pitch differences; heading and roll are left out at |pitch| = 90°.
// --pipeline firmware (default): models -> the real firmware core (Device: drivers, float ahrs,
// SET_CALIBRATION) -> protocol frames -> host; `device` is the firmware's own ATTITUDE stream.
// --pipeline models: the drivers read the models directly and `device` is the float ahrs emulated.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "bridge/fusion/calibration_procedure.hpp"
#include "calibration_recording.hpp"
#include "command_registry.hpp"
#include "sim/motion_profile.hpp"
#include "sim_pipeline.hpp"
#include "device_loop.hpp"
#include "turntable_pipelines.hpp"
#include "thermal_calibration.hpp"
#include "bridge/fusion/calibration_wire.hpp"
#include "core/estimator.hpp"

namespace compass::eval {
namespace {

const char* const kAxes[3] = {"heading", "roll", "pitch"};

struct Rms {
  double ss{0};
  std::size_t n{0};
  void add(double e) {
    ss += e * e;
    ++n;
  }
  double value() const { return n ? std::sqrt(ss / double(n)) : NAN; }
};

// Per pipeline, per axis, per position.
struct Table {
  std::map<int, Rms> cell[3][3];  // [pipeline][axis][position key]
  std::map<int, double> range_max[3][3];  // stability only: largest jitter range of a window
};

struct Errors {
  double e[3];     // heading, roll, pitch (degrees, estimate - truth)
  bool valid[3];
};

Errors errors_of(const double q_est[4], const double q_truth[4]) {
  Errors out{};
  const Hpr t = hpr_deg(q_truth), e = hpr_deg(q_est);
  const bool vertical = std::fabs(std::fabs(t.pitch_deg) - 90.0) < 1.0;
  out.e[0] = signed_heading_error_deg(q_est, q_truth);
  out.e[1] = std::remainder(e.roll_deg - t.roll_deg, 360.0);
  out.e[2] = e.pitch_deg - t.pitch_deg;
  out.valid[0] = out.valid[1] = !vertical;
  out.valid[2] = true;
  return out;
}

// The swept angle of a static12/dynamic12 position and which axis it sweeps.
void position_of(sim::ProfileId p, std::uint32_t k, int& sweep, int& position_deg, bool& scored) {
  scored = true;
  if (p == sim::ProfileId::kStatic12) {
    sweep = int(k / 12);
    const int i = int(k % 12);
    position_deg = sweep == 0 ? 30 * i : sweep == 1 ? -180 + 30 * i : -90 + 15 * i;
    return;
  }
  // dynamic12: 0..12 heading (12 = 360, not scored), 13..25 roll (25 = 180, not scored), 26..37 pitch.
  if (k <= 12) {
    sweep = 0;
    position_deg = 30 * int(k);
    scored = k < 12;
  } else if (k <= 25) {
    sweep = 1;
    position_deg = -180 + 30 * int(k - 13);
    scored = k < 25;
  } else {
    sweep = 2;
    position_deg = -90 + 15 * int(k - 26);
  }
}

struct Options {
  sim::ProfileId profile{sim::ProfileId::kStatic12};
  std::string profile_name{"static12"};
  std::uint64_t seed{1};
  int repetitions{-1};
  bool json{false};
  bool firmware{true};  // the real firmware core under the models (false: drivers only, device emulated)
  bool thermal{true};   // tempsweep: the chamber's temperature calibration first (--no-thermal: without)
  sim::ErrorSpec errors{};
};

int run_turntable(Options o) {
  if (o.repetitions < 0) o.repetitions = o.profile == sim::ProfileId::kTempSweep ? 1 : 20;

  sim::EnvironmentSettings env{};
  double decl_unc = 0;
  if (!wmm_environment(env, decl_unc)) {
    std::fprintf(stderr, "compass-eval turntable: WMM2025 refused the simulated place/date\n");
    return 1;
  }

  // Calibration: each pipeline with its own method, on the same tumble of the same unit.
  const bool firmware = o.firmware;
  Recording rec;
  std::string error;
  if (!record_user_calibration(o.seed, o.errors, env, firmware, rec, error)) {
    std::fprintf(stderr, "compass-eval turntable: %s\n", error.c_str());
    return 1;
  }
  fusion::CalibrationSettings cs;
  cs.mag.expected_field_ut = env.field_ut;
  const fusion::CalibrationReport el = fusion::run_calibration(rec.imu, rec.mag, cs);
  fusion::CalibrationSettings mms = cs;
  mms.method = fusion::MagMethod::kMinMax;
  mms.acc_from_tumble = false;
  mms.gyro_bias = false;
  const fusion::CalibrationReport mm = fusion::run_calibration(rec.imu, rec.mag, mms);
  if (!el.pass) {
    std::fprintf(stderr, "compass-eval turntable: the ellipsoid calibration failed its quality check:\n");
    for (const auto& r : el.reasons) std::fprintf(stderr, "  %s\n", r.c_str());
    return 1;
  }
  PipelineCalibration pc;
  pc.ellipsoid = el.model;
  pc.minmax_offset_ut = mm.model.mag_hard_iron_ut;
  for (int i = 0; i < 3; ++i) pc.minmax_scale[i] = mm.model.mag_soft_iron[i][i];
  pc.declination_deg = env.declination_deg;
  pc.latitude_deg = env.latitude_deg;
  pc.longitude_deg = env.longitude_deg;
  pc.height_m = env.altitude_m;
  pc.decimal_year = env.decimal_year;
  // tempsweep: the unit's temperature calibration in the chamber first (h-thermal), for device and
  // host; the thesis pipeline had none. The tumble above is done at ambient: the reference.
  if (o.thermal && o.profile == sim::ProfileId::kTempSweep) {
    ThermalCalibration tc;
    sim::ErrorSpec chamber = o.errors;  // the same unit, its own noise
    chamber.noise_realisation = chamber_noise_realisation(o.errors.noise_realisation);
    if (!run_thermal_calibration(o.seed, chamber, env, firmware, env.ambient_temperature_c, tc, error)) {
      std::fprintf(stderr, "compass-eval turntable: %s\n", error.c_str());
      return 1;
    }
    if (!tc.fit.pass) {
      std::fprintf(stderr, "compass-eval turntable: the temperature calibration failed its quality check:\n");
      for (const auto& r : tc.fit.reasons) std::fprintf(stderr, "  %s\n", r.c_str());
      return 1;
    }
    pc.ellipsoid = fusion::with_thermal_fit(pc.ellipsoid, tc.fit);
    if (!o.json)
      std::printf("temperature calibration %08x: %zu rests over %.0f C, tempco acc %.3f %.3f %.3f mg/C, "
                  "gyro %.4f %.4f %.4f deg/s/C (reference %.1f C)\n",
                  pc.ellipsoid.id, tc.fit.quality.rests, tc.fit.quality.span_c,
                  pc.ellipsoid.acc_bias_tempco_m_s2_per_c[0] / 9.80665e-3,
                  pc.ellipsoid.acc_bias_tempco_m_s2_per_c[1] / 9.80665e-3,
                  pc.ellipsoid.acc_bias_tempco_m_s2_per_c[2] / 9.80665e-3,
                  pc.ellipsoid.gyro_bias_tempco_rad_s_per_c[0] * 57.29577951308232,
                  pc.ellipsoid.gyro_bias_tempco_rad_s_per_c[1] * 57.29577951308232,
                  pc.ellipsoid.gyro_bias_tempco_rad_s_per_c[2] * 57.29577951308232, pc.ellipsoid.reference_temperature_c);
  }

  std::unique_ptr<TurntablePipeline> pipes[3] = {
      make_thesis_pipeline(pc, o.profile == sim::ProfileId::kDynamic12 ? ThesisFlavour::kGyroIntegration
                                                                       : ThesisFlavour::kStatic),
      make_device_pipeline(pc), make_host_pipeline(pc)};

  const sim::MotionProfile profile(o.profile, o.seed, env.ambient_temperature_c);
  double cycle = profile.cycle_s();
  double warmup = 0, duration = 0;
  switch (o.profile) {
    case sim::ProfileId::kStatic12:
    case sim::ProfileId::kDynamic12:
      warmup = cycle;  // one pass to converge, then the scored repetitions
      duration = cycle * (o.repetitions + 1);
      break;
    case sim::ProfileId::kStability60:
      // The ahrs estimator's bias filter settles over ~2 min after power-up (pitch moves by up to
      // 0.07° before, even without noise): the device is warmed up first, as a real test would.
      cycle = 60;
      warmup = 180;
      duration = warmup + 60.0 * o.repetitions;
      break;
    case sim::ProfileId::kTempSweep:
      duration = cycle * o.repetitions;
      break;
    default:
      break;
  }

  Table table;
  // Per-pipeline scoring state: each pipeline is scored at its own output instants against the
  // truth of that instant (the device's ATTITUDE frames carry their own time).
  struct ScoreState {
    std::map<long, bool> scored_once;  // dynamic12: (repetition, position) done
    long window{-1}, second{-1};       // stability60
    double wmin[3]{}, wmax[3]{};
  };
  ScoreState st[3];
  auto flush_window = [&](int p) {
    if (st[p].window < 0) return;
    for (int a = 0; a < 3; ++a) {
      const double r = st[p].wmax[a] - st[p].wmin[a];
      double& m = table.range_max[p][a][0];
      if (std::isfinite(r)) m = std::max(m, r);
    }
  };
  auto observe = [&](int p, const double q[4], const SimTruth& t) {
    if (t.t_s < warmup) return;
    const double tc = t.t_s - warmup;
    const long rep = cycle > 0 ? long(tc / cycle) : 0;
    auto score = [&](int pos_key) {
      const Errors e = errors_of(q, t.q_body_to_enu);
      for (int a = 0; a < 3; ++a)
        if (e.valid[a]) table.cell[p][a][pos_key].add(e.e[a]);
    };
    switch (o.profile) {
      case sim::ProfileId::kStatic12: {
        const double into = std::fmod(t.t_s, cycle) - 8.0 * t.position_index;
        if (t.holding && into >= 3.0 && into < 5.0) {
          int sweep, pos;
          bool ok;
          position_of(o.profile, t.position_index, sweep, pos, ok);
          score(sweep * 1000 + pos);
        }
        break;
      }
      case sim::ProfileId::kDynamic12: {
        // The first output of each move passes the waypoint: the turntable's reading instant.
        const long key = rep * 100 + long(t.position_index);
        if (!t.holding && !st[p].scored_once[key]) {
          st[p].scored_once[key] = true;
          int sweep, pos;
          bool ok;
          position_of(o.profile, t.position_index, sweep, pos, ok);
          if (ok) score(sweep * 1000 + pos);
        }
        break;
      }
      case sim::ProfileId::kStability60: {
        const long window = long(tc / 60.0), second = long(tc);
        if (window != st[p].window) {
          flush_window(p);
          st[p].window = window;
          for (int a = 0; a < 3; ++a) {
            st[p].wmin[a] = INFINITY;
            st[p].wmax[a] = -INFINITY;
          }
        }
        if (second != st[p].second) {  // sampled once a second, as the thesis did
          st[p].second = second;
          score(0);
          const Hpr h = hpr_deg(q);
          const double v[3] = {std::remainder(h.heading_deg, 360.0), h.roll_deg, h.pitch_deg};
          for (int a = 0; a < 3; ++a) {
            st[p].wmin[a] = std::min(st[p].wmin[a], v[a]);
            st[p].wmax[a] = std::max(st[p].wmax[a], v[a]);
          }
        }
        break;
      }
      case sim::ProfileId::kTempSweep: {
        const double into = std::fmod(t.t_s, cycle) - 180.0 * t.position_index;
        if (t.holding && into >= 60.0 && into < 120.0) score(-20 + 10 * int(t.position_index));
        break;
      }
      default:
        break;
    }
  };

  std::uint32_t last_index = 0;
  auto on_imu = [&](const SimImu& s) {
    if (o.profile == sim::ProfileId::kDynamic12 && s.truth.position_index == 0 && last_index != 0) {
      pipes[0]->reset();  // the thesis's open-loop run restarts from its static solution each pass
    }
    last_index = s.truth.position_index;
    for (int p = 0; p < 3; ++p) {
      if (p == 1 && firmware) continue;  // the device's own estimate arrives as ATTITUDE frames
      pipes[p]->imu(s);
      double q[4];
      if (pipes[p]->attitude(q)) observe(p, q, s.truth);
    }
  };
  auto on_mag = [&](const SimMag& s) {
    for (int p = 0; p < 3; ++p)
      if (!(p == 1 && firmware)) pipes[p]->mag(s);
  };
  auto on_attitude = [&](const DeviceAttitude& a) {
    if (a.flags & core::kFlagInitialising) return;
    double q[4];
    const double half = -pc.declination_deg * 3.14159265358979323846 / 360.0;
    const double c = std::cos(half), sn = std::sin(half);
    const double* m = a.q_body_to_magnetic_enu;
    q[0] = c * m[0] - sn * m[3];
    q[1] = c * m[1] - sn * m[2];
    q[2] = c * m[2] + sn * m[1];
    q[3] = c * m[3] + sn * m[0];
    observe(1, q, a.truth);
  };
  SimRunSettings rs;
  rs.profile = o.profile;
  rs.seed = o.seed;
  rs.duration_s = duration;
  rs.errors = o.errors;
  rs.environment = env;
  DeviceLoopCounters dc{};
  const bool ran = firmware ? run_device_simulation(rs, fusion::to_protocol(pc.ellipsoid), on_imu, on_mag, on_attitude, &dc, error)
                            : run_simulation(rs, on_imu, on_mag, nullptr, error);
  if (!ran) {
    std::fprintf(stderr, "compass-eval turntable: %s\n", error.c_str());
    return 1;
  }
  if (firmware && dc.calibration_id_reported != pc.ellipsoid.id) {
    std::fprintf(stderr, "compass-eval turntable: the device reports calibration %08x, not the %08x sent\n",
                 dc.calibration_id_reported, pc.ellipsoid.id);
    return 1;
  }
  for (int p = 0; p < 3; ++p) flush_window(p);

  // Targets (issue 5) for the host, and device within 0.05° of host.
  double max_rms[3][3] = {};
  for (int p = 0; p < 3; ++p)
    for (int a = 0; a < 3; ++a)
      for (const auto& [k, r] : table.cell[p][a]) {
        const int sweep = k >= 1500 ? 2 : k >= 500 ? 1 : 0;  // keys: sweep*1000 + position
        const bool relevant = (o.profile != sim::ProfileId::kStatic12 && o.profile != sim::ProfileId::kDynamic12) ||
                              sweep == a;
        if (relevant && std::isfinite(r.value())) max_rms[p][a] = std::max(max_rms[p][a], r.value());
      }
  std::vector<std::string> reasons, criteria;
  auto check = [&](int axis, double limit, const char* what) {
    char b[200];
    std::snprintf(b, sizeof b, "host %s %s <= %.2f deg, device within 0.05 deg of host", kAxes[axis], what, limit);
    criteria.emplace_back(b);
    if (max_rms[2][axis] > limit) {
      std::snprintf(b, sizeof b, "host %s %s %.3f deg > %.2f deg", kAxes[axis], what, max_rms[2][axis], limit);
      reasons.emplace_back(b);
    }
    if (std::fabs(max_rms[1][axis] - max_rms[2][axis]) > 0.05) {
      std::snprintf(b, sizeof b, "device %s %s %.3f deg not within 0.05 deg of host %.3f deg", kAxes[axis], what,
                    max_rms[1][axis], max_rms[2][axis]);
      reasons.emplace_back(b);
    }
  };
  switch (o.profile) {
    case sim::ProfileId::kStatic12:
      check(0, 0.10, "static RMS");
      check(1, 0.07, "static RMS");
      check(2, 0.07, "static RMS");
      break;
    case sim::ProfileId::kDynamic12:
      for (int a = 0; a < 3; ++a) check(a, 0.12, "dynamic RMS");
      break;
    case sim::ProfileId::kStability60:
      for (int a = 0; a < 3; ++a) {
        const double r = table.range_max[2][a][0];
        char b[200];
        std::snprintf(b, sizeof b, "host %s 60 s jitter range <= 0.02 deg, device within 0.05 deg of host", kAxes[a]);
        criteria.emplace_back(b);
        if (r > 0.02) {
          std::snprintf(b, sizeof b, "host %s 60 s jitter range %.4f deg > 0.02 deg", kAxes[a], r);
          reasons.emplace_back(b);
        }
        if (std::fabs(table.range_max[1][a][0] - r) > 0.05) {
          std::snprintf(b, sizeof b, "device %s jitter range not within 0.05 deg of host", kAxes[a]);
          reasons.emplace_back(b);
        }
      }
      break;
    case sim::ProfileId::kTempSweep:
      for (int a = 0; a < 3; ++a) check(a, 0.3, "error over -20..40 C");
      break;
    default:
      break;
  }
  const bool pass = reasons.empty();

  if (o.json) {
    for (int p = 0; p < 3; ++p)
      for (int a = 0; a < 3; ++a)
        for (const auto& [k, r] : table.cell[p][a]) {
          nlohmann::json row{{"profile", o.profile_name}, {"estimator", pipes[p]->name()}, {"axis", kAxes[a]},
                             {"rms_err_deg", r.value()}, {"samples", r.n}};
          if (o.profile == sim::ProfileId::kStatic12 || o.profile == sim::ProfileId::kDynamic12) {
            const int sweep = (k + 500) / 1000;
            row["sweep"] = kAxes[sweep];
            row["position_deg"] = k - 1000 * sweep;
          } else if (o.profile == sim::ProfileId::kTempSweep) {
            row["position_deg"] = 0;
            row["temperature_c"] = k;
          } else {
            row["position_deg"] = 0;
            row["range_deg"] = table.range_max[p][a][0];
          }
          std::printf("%s\n", row.dump().c_str());
        }
    nlohmann::json summary{{"profile", o.profile_name}, {"summary", true}, {"seed", o.seed},
                           {"repetitions", o.repetitions}, {"pass", pass}, {"reasons", reasons},
                           {"criteria", criteria}};
    for (int p = 0; p < 3; ++p)
      for (int a = 0; a < 3; ++a) summary["max_rms_err_deg"][pipes[p]->name()][kAxes[a]] = max_rms[p][a];
    std::printf("%s\n", summary.dump().c_str());
    std::fflush(stdout);
    return pass ? 0 : 1;
  }

  std::printf("turntable %s, seed %llu, %d repetition(s), pipeline %s; RMS error in degrees (thes.sim | device | host)\n",
              o.profile_name.c_str(), static_cast<unsigned long long>(o.seed), o.repetitions,
              firmware ? "models -> firmware core -> protocol -> host" : "models -> drivers -> protocol -> host");
  std::printf("columns, all simulated in this run: thes.sim = the thesis's method (min/max calibration, its estimator);\n"
              "device = the firmware's own estimator; host = compassd's host fusion. \"paper\" lines quote the\n"
              "figures the thesis published from its real turntable, for comparison only.\n");
  std::printf("calibration %08x: mag residual %.3f uT, coverage %.0f %%, alignment %.2f deg (dip misfit %.3f deg), "
              "acc bias %.3f %.3f %.3f m/s^2%s; min/max residual %.3f uT\n",
              el.model.id, el.mag.quality.residual_ut, 100 * el.mag.quality.coverage.fraction,
              el.alignment.rotation_angle_deg, el.alignment.residual_deg, el.model.acc_bias_m_s2[0],
              el.model.acc_bias_m_s2[1], el.model.acc_bias_m_s2[2],
              el.six_face_used ? " (six-face full matrix)" : el.acc_tumble.quality.pass ? " (tumble fit)" : " (acc fit not used)",
              mm.mag.quality.residual_ut);
  std::printf("  accelerometer six-face residual %.4f m/s^2 (check %.4f m/s^2); gyroscope matrix %s, %zu moves,"
              " residual %.3f deg RMS (%.3f deg with identity)\n",
              el.acc_full.residual_m_s2, el.acc_full.check_residual_m_s2, el.gyro_matrix_used ? "fitted" : "not fitted",
              el.gyro_fit.moves, el.gyro_fit.residual_deg, el.gyro_fit.residual_before_deg);
  for (const auto& w : el.warnings) std::printf("  calibration note: %s\n", w.c_str());
  if (o.profile == sim::ProfileId::kStatic12 || o.profile == sim::ProfileId::kDynamic12) {
    const char* ref = o.profile == sim::ProfileId::kStatic12
                          ? "Table 5.2: heading 0.18-0.23, roll 0.12-0.15, pitch 0.13-0.18 deg"
                          : "Table 5.3: 0.24-0.26 deg on all three angles";
    std::printf("paper, %s\n", ref);
    for (int sweep = 0; sweep < 3; ++sweep) {
      std::printf("\n%-8s sweep | %8s %8s %8s   (errors of %s)\n", kAxes[sweep], "thes.sim", "device", "host", kAxes[sweep]);
      for (const auto& [k, r] : table.cell[2][sweep]) {
        if ((k + 500) / 1000 != sweep) continue;
        std::printf("%8d deg    | %8.3f %8.3f %8.3f\n", k - 1000 * sweep, table.cell[0][sweep][k].value(),
                    table.cell[1][sweep][k].value(), r.value());
      }
    }
  } else if (o.profile == sim::ProfileId::kStability60) {
    std::printf("paper: jitter range < 0.05 deg over 60 s, sampled every second\n\n");
    std::printf("%-8s | %8s %8s %8s | %8s %8s %8s\n", "axis", "rms tsim", "rms dev", "rms host", "rng tsim", "rng dev",
                "rng host");
    for (int a = 0; a < 3; ++a)
      std::printf("%-8s | %8.4f %8.4f %8.4f | %8.4f %8.4f %8.4f\n", kAxes[a], table.cell[0][a][0].value(),
                  table.cell[1][a][0].value(), table.cell[2][a][0].value(), table.range_max[0][a][0],
                  table.range_max[1][a][0], table.range_max[2][a][0]);
  } else {
    std::printf("paper: error < 1 deg from -20 to 40 C in a climate chamber; calibration at 25 C\n\n");
    std::printf("%6s | %-27s | %-27s | %-27s\n", "T (C)", "heading tsim/dev/host", "roll tsim/dev/host",
                "pitch tsim/dev/host");
    for (const auto& [k, r] : table.cell[2][0]) {
      std::printf("%6d |", k);
      for (int a = 0; a < 3; ++a)
        std::printf(" %8.3f %8.3f %8.3f |", table.cell[0][a][k].value(), table.cell[1][a][k].value(),
                    table.cell[2][a][k].value());
      std::printf("\n");
    }
  }
  std::printf("\nmax RMS (swept axis): ");
  for (int p = 0; p < 3; ++p)
    std::printf("%s h %.3f r %.3f p %.3f%s", pipes[p]->name(), max_rms[p][0], max_rms[p][1], max_rms[p][2],
                p < 2 ? "; " : "\n");
  std::printf("criteria:\n");
  for (const auto& c : criteria) std::printf("  %s\n", c.c_str());
  std::printf("%s\n", pass ? "PASS" : "FAIL");
  for (const auto& r : reasons) std::printf("  %s\n", r.c_str());
  return pass ? 0 : 1;
}

std::function<int()> setup_turntable(CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto unit = std::make_shared<SimUnitOptions>();
  app.add_option_function<std::string>(
         "--profile",
         [o](const std::string& name) {
           o->profile_name = name;
           sim::parse_profile(name.c_str(), o->profile);
         },
         "static12 (Table 5.2), dynamic12 (Table 5.3), stability60 (60 s jitter) or tempsweep (-20..40 C)")
      ->required()
      ->check(CLI::IsMember({"static12", "dynamic12", "stability60", "tempsweep"}));
  app.add_option("--repetitions", o->repetitions, "runs of the profile (default 20; tempsweep 1)")->check(CLI::Range(1, 1000));
  app.add_flag("--no-thermal", [o](std::int64_t) { o->thermal = false; },
               "tempsweep: without the chamber's temperature calibration first");
  add_sim_unit_options(app, *unit);
  return [o, unit] {
    Options run = *o;
    run.seed = unit->seed;
    run.json = unit->json;
    run.firmware = unit->firmware;
    run.errors = unit->errors;
    return run_turntable(run);
  };
}

}  // namespace

COMPASS_EVAL_COMMAND(turntable, "the thesis's turntable experiments on the simulated unit (Tables 5.2, 5.3, stability, temperature)",
                     setup_turntable);

}  // namespace compass::eval
