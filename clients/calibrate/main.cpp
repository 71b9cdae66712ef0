// compass-calibrate --device ID: the calibration workflow of a compass through compassd. Collects raw
// IMU and field samples over DDS while the user turns the compass (live coverage, missing
// directions and residual), fits (ellipsoid + alignment + gyro bias + accelerometer from the rests),
// shows the quality and the heading error estimate before/after, plots the samples, and on
// confirmation sends the model through compassd. --from FILE replays `compass-echo --json --topic
// all` output instead of DDS.
// Exit: 0 fitted, passed and applied (or --dry-run/--save only); 1 quality failed (nothing
// applied); 2 bad arguments or no data; 3 fitted and passed but could not be applied.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bridge/fusion/calibration_procedure.hpp"
#include "bridge/fusion/calibration_wire.hpp"
#include "bridge/fusion/declination.hpp"
#include "collector.hpp"
#include "sources.hpp"
#include "svg_plot.hpp"
#include "compass/version.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

nlohmann::json model_json(const compass::fusion::CalibrationModel& m) {
  const auto w = compass::fusion::to_protocol(m);
  return nlohmann::json{{"calibration_id", m.id},
                        {"hard_iron_ut", m.mag_hard_iron_ut},
                        {"soft_iron", w.soft_iron},
                        {"mag_to_imu_wxyz", w.mag_to_imu_wxyz},
                        {"gyro_bias_rad_s", m.gyro_bias_rad_s},
                        {"accel_bias_m_s2", m.acc_bias_m_s2},
                        {"accel_scale", m.acc_scale},
                        {"accel_misalignment", w.acc_misalignment},
                        {"gyro_matrix", w.gyro_matrix},
                        {"accel_bias_tempco_m_s2_per_c", m.acc_bias_tempco_m_s2_per_c},
                        {"gyro_bias_tempco_rad_s_per_c", m.gyro_bias_tempco_rad_s_per_c},
                        {"reference_temperature_c", m.reference_temperature_c},
                        {"fit_residual_ut", m.fit_residual_ut},
                        {"coverage", m.coverage},
                        {"field_strength_ut", m.field_strength_ut}};
}

}  // namespace

int main(int argc, char** argv) {
  using namespace compass;
  CLI::App app{"Calibrate a compass through compassd: turn it through every direction while this runs."};
  app.name("compass-calibrate");
  app.set_version_flag("--version", std::string("compass-calibrate ") + compass::kVersion);
  std::string device, from, plot, save;
  bool yes = false, json = false, dry_run = false;
  calibrate::DdsCollectSettings dds;
  double lat = NAN, lon = NAN, height_m = 0;
  app.add_option("--device", device, "device_id or device name (as compass-echo shows it)");
  app.add_option("--from", from, "read samples from a file of compass-echo --json lines instead of DDS");
  app.add_option("--duration", dds.max_s, "collect at most this many seconds")->check(CLI::Range(5.0, 3600.0))->capture_default_str();
  app.add_option("--min-duration", dds.min_s, "collect at least this long before stopping on coverage")->check(CLI::Range(0.0, 3600.0))->capture_default_str();
  app.add_option("--coverage", dds.target_coverage, "stop once this share of the sphere is covered")->check(CLI::Range(0.1, 1.0))->capture_default_str();
  app.add_option("--latitude", lat, "degrees: check the fitted field strength against WMM2025 here");
  app.add_option("--longitude", lon, "degrees, east positive");
  app.add_option("--height", height_m, "m above the WGS-84 ellipsoid");
  app.add_option("--domain", dds.domain, "DDS domain id (default: the Cyclone configuration's)")->check(CLI::Range(0, 232));
  app.add_option("--plot", plot, "write an SVG of the samples before and after");
  app.add_option("--save", save, "write the fitted model (JSON, IDL member names) to this file");
  app.add_flag("--yes,-y", yes, "apply without asking (scripts)");
  app.add_flag("--json", json, "print the report as one JSON object on stdout");
  app.add_flag("--dry-run", dry_run, "fit and report, never apply");
  CLI11_PARSE(app, argc, argv);
  if (device.empty() && from.empty()) {
    std::fprintf(stderr, "compass-calibrate: --device ID is required (or --from FILE)\n");
    return 2;
  }
  dds.device = device;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  calibrate::Collector collector;
  std::optional<fusion::CalibrationModel> in_use;
  std::string device_id = device;
  const bool tty = isatty(STDERR_FILENO) != 0;
  bool commands_off = false;  // the daemon will refuse the model: do not offer to apply it
  if (!from.empty()) {
    const auto r = calibrate::read_json_lines(from, device, collector);
    if (!r.ok) {
      std::fprintf(stderr, "compass-calibrate: %s\n", r.error.c_str());
      return 2;
    }
    if (r.bad > 0) std::fprintf(stderr, "compass-calibrate: %s: %zu of %zu lines unusable (skipped)\n", from.c_str(), r.bad, r.lines);
  } else {
    // Before anyone turns a compass for 90 s: is the device there, and can the result be applied?
    const calibrate::DevicePresence presence = calibrate::find_device_over_dds(dds, 5.0);
    if (!presence.found) {
      std::fprintf(stderr, "compass-calibrate: no device '%s' on the DDS domain within 5 s.\n", device.c_str());
      if (!presence.others.empty()) {
        std::fprintf(stderr, "  devices seen:");
        for (const auto& o : presence.others) std::fprintf(stderr, " %s", o.c_str());
        std::fprintf(stderr, "\n");
      } else {
        std::fprintf(stderr, "  Is compassd running? This terminal needs the same CYCLONEDDS_URI as compassd "
                             "(tools/demo.sh prints the export line to paste).\n");
      }
      return 2;
    }
    if (!presence.commands_accepted && !dry_run) {
      std::fprintf(stderr,
                   "compass-calibrate: compassd does not accept commands for %s, so the calibration can be fitted "
                   "and reported but not applied.\n  Start compassd with --commands (or set [commands] enabled = "
                   "true in its configuration and reload it), or run with --dry-run.\n",
                   presence.device_id.c_str());
      if (yes) return 2;
      commands_off = true;
    }
    std::fprintf(stderr, "Found %s (compassd %s commands).\n", presence.device_id.c_str(),
                 presence.commands_accepted ? "accepts" : "does not accept");
    std::fprintf(stderr, "Turn the compass slowly through every direction (all faces up, all headings); "
                         "put it down still for a few seconds now and then. Ctrl-C finishes early.\n");
    const auto r = calibrate::collect_over_dds(dds, collector, g_stop, [&](const calibrate::Progress& p) {
      const std::string line = calibrate::progress_line(p);
      if (tty) std::fprintf(stderr, "\r\033[K%s", line.c_str());
      else std::fprintf(stderr, "%s\n", line.c_str());
    });
    if (tty) std::fprintf(stderr, "\n");
    if (!r.ok) {
      std::fprintf(stderr, "compass-calibrate: %s\n", r.error.c_str());
      return 2;
    }
    device_id = r.device_id;
    in_use = r.in_use;
  }
  if (collector.mag().empty() || collector.imu().empty()) {
    std::fprintf(stderr, "compass-calibrate: no raw_imu/raw_mag samples%s%s\n", device.empty() ? "" : " of ", device.c_str());
    return 2;
  }

  fusion::CalibrationSettings cs;
  double wmm_field = 0;
  if (std::isfinite(lat) && std::isfinite(lon)) {
    fusion::LocationSettings loc;
    loc.source = fusion::DeclinationSource::kWmm;
    loc.latitude_deg = lat;
    loc.longitude_deg = lon;
    loc.height_m = height_m;
    const fusion::DeclinationResult d = fusion::resolve_declination(loc);
    if (d.available) wmm_field = d.field_strength_ut;
    else std::fprintf(stderr, "compass-calibrate: no WMM field check: %s\n", d.error.c_str());
    cs.rest.gravity_m_s2 = fusion::normal_gravity(lat, height_m);
  }
  cs.mag.expected_field_ut = wmm_field;
  const fusion::CalibrationModel previous = in_use.value_or(fusion::CalibrationModel{});
  const fusion::CalibrationReport rep = fusion::run_calibration(collector.imu(), collector.mag(), cs, previous);
  const auto& q = rep.mag.quality;

  if (!plot.empty()) {
    std::vector<fusion::Vec3d> raw;
    for (const auto& m : collector.mag()) raw.push_back(m.mag_ut);
    std::ofstream f(plot);
    f << calibrate::calibration_svg(raw, rep.model, "compass-calibrate " + device_id);
    if (!f) std::fprintf(stderr, "compass-calibrate: cannot write %s\n", plot.c_str());
  }
  if (!save.empty()) {
    std::ofstream f(save);
    f << model_json(rep.model).dump(2) << "\n";
    if (!f) std::fprintf(stderr, "compass-calibrate: cannot write %s\n", save.c_str());
  }

  // Apply only a passing fit, and only on confirmation, after the person has seen the report.
  std::string applied = "not applied";
  int status = rep.pass ? 0 : 1;
  const auto apply = [&] {
    if (rep.pass && !dry_run && from.empty() && commands_off) {
      applied = "not applied: compassd does not accept commands (start it with --commands)";
    } else if (rep.pass && !dry_run && from.empty()) {
      bool go = yes;
      if (!yes) {
        std::fprintf(stderr, "Apply calibration %08x to %s and store it on the device? [y/N] ", rep.model.id, device_id.c_str());
        std::string answer;
        std::getline(std::cin, answer);
        go = answer == "y" || answer == "Y" || answer == "yes";
      }
      if (go) {
        std::fprintf(stderr, "Sending calibration %08x to %s through compassd ...\n", rep.model.id, device_id.c_str());
        const std::string err = calibrate::apply_over_dds(dds, device_id, rep.model);
        if (err.empty()) {
          applied = "applied";
        } else {
          applied = "apply failed: " + err;
          status = 3;
        }
      } else {
        applied = "not applied (declined)";
      }
    } else if (!rep.pass) {
      applied = "not applied: the quality check failed";
    }
  };

  if (json) {
    apply();
    nlohmann::json j{{"device_id", device_id},
                     {"pass", rep.pass},
                     {"reasons", rep.reasons},
                     {"warnings", rep.warnings},
                     {"imu_samples", collector.imu().size()},
                     {"mag_samples", collector.mag().size()},
                     {"rejected_samples", collector.rejected()},
                     {"residual_ut", q.residual_ut},
                     {"max_residual_ut", q.max_residual_ut},
                     {"coverage", q.coverage.fraction},
                     {"gaps", q.coverage.gaps},
                     {"field_strength_ut", q.field_strength_ut},
                     {"wmm_field_ut", wmm_field},
                     {"axis_ratio", q.axis_ratio},
                     {"alignment_solved", rep.alignment.solved},
                     {"alignment_deg", rep.alignment.rotation_angle_deg},
                     {"alignment_residual_deg", rep.alignment.residual_deg},
                     {"accelerometer_method", rep.six_face_used ? "six-face full matrix" : "tumble rests"},
                     {"six_face_residual_m_s2", rep.acc_full.residual_m_s2},
                     {"six_face_missing", rep.acc_full.missing},
                     {"gyro_matrix_fitted", rep.gyro_matrix_used},
                     {"gyro_matrix_moves", rep.gyro_fit.moves},
                     {"gyro_matrix_residual_deg", rep.gyro_fit.residual_deg},
                     {"heading_change_rms_deg", rep.heading_change_rms_deg},
                     {"heading_error_after_deg", rep.heading_error_after_deg},
                     {"previous_calibration_id", previous.id},
                     {"model", model_json(rep.model)},
                     {"applied", applied}};
    std::printf("%s\n", j.dump().c_str());
    return status;
  }
  std::printf("Calibration of %s from %zu field and %zu IMU samples: %s\n", device_id.c_str(), collector.mag().size(),
              collector.imu().size(), rep.pass ? "PASS" : "FAIL");
  for (const auto& r : rep.reasons) std::printf("  reason: %s\n", r.c_str());
  for (const auto& w : rep.warnings) std::printf("  note:   %s\n", w.c_str());
  std::printf("  fit residual      %.3f uT RMS (worst %.3f uT)\n", q.residual_ut, q.max_residual_ut);
  std::printf("  sphere coverage   %.0f %%", 100 * q.coverage.fraction);
  if (!q.coverage.gaps.empty()) {
    std::printf(", missing:");
    for (const auto& g : q.coverage.gaps) std::printf(" %s", g.c_str());
  }
  std::printf("\n  field strength    %.2f uT", q.field_strength_ut);
  if (wmm_field > 0) std::printf(" (WMM2025 here: %.2f uT, %+.1f %%)", wmm_field, 100 * q.field_error);
  std::printf("\n  alignment         %s, %.2f deg (dip misfit %.3f deg, before %.3f deg)\n",
              rep.alignment.solved ? "fitted" : "not fitted", rep.alignment.rotation_angle_deg, rep.alignment.residual_deg,
              rep.alignment.residual_before_deg);
  if (rep.six_face_used) {
    std::printf("  accelerometer     six-face full matrix, residual %.4f m/s^2\n", rep.acc_full.residual_m_s2);
  } else {
    std::printf("  accelerometer     bias and scale from the rests (six faces would fit cross-axis and tilt;");
    for (const auto& f : rep.acc_full.missing) std::printf(" %s", f.c_str());
    std::printf(" missing)\n");
  }
  if (rep.gyro_matrix_used) {
    std::printf("  gyro matrix       fitted on %zu moves, misfit %.3f deg RMS (%.3f deg before)\n", rep.gyro_fit.moves,
                rep.gyro_fit.residual_deg, rep.gyro_fit.residual_before_deg);
  } else {
    std::printf("  gyro matrix       not fitted%s%s\n", rep.gyro_fit.reasons.empty() ? "" : ": ",
                rep.gyro_fit.reasons.empty() ? "" : rep.gyro_fit.reasons.front().c_str());
  }
  std::printf("  heading error     before ~%.2f deg RMS (vs calibration %08x), after ~%.2f deg (from the residual)\n",
              rep.heading_change_rms_deg, previous.id, rep.heading_error_after_deg);
  if (!plot.empty()) std::printf("  plot              %s\n", plot.c_str());
  std::fflush(stdout);
  apply();
  std::printf("  new calibration   %08x; %s\n", rep.model.id, applied.c_str());
  return status;
}
