// compass-eval wmm LAT_DEG LON_DEG HEIGHT_M DECIMAL_YEAR: the WMM2025 field at a geodetic position
// (degrees, metres above the WGS-84 ellipsoid, like everywhere else in the project) as one JSON
// line. Exit 2 outside the model's dates.
#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "command_registry.hpp"
#include "core/wmm/wmm.hpp"

namespace compass::eval {
namespace {

struct WmmOptions {
  double latitude_deg{0}, longitude_deg{0}, height_m{0}, decimal_year{0};
};

int run_wmm(const WmmOptions& o) {
  const double v[4] = {o.latitude_deg, o.longitude_deg, o.height_m, o.decimal_year};
  using namespace compass::core::wmm;
  MagneticElements<double> m;
  const WmmStatus status = compute(v[0], v[1], v[2] / 1000.0, v[3], m);  // the model takes km
  if (status == WmmStatus::kDateOutOfRange) {
    std::fprintf(stderr, "compass-eval wmm: year %.4f outside WMM2025's validity %.1f..%.1f\n", v[3],
                 kWmmValidFromYear, kWmmValidUntilYear);
    return 2;
  }
  if (status != WmmStatus::kOk) {
    std::fprintf(stderr, "compass-eval wmm: latitude %.6f outside -90..90\n", v[0]);
    return 2;
  }
  nlohmann::json j{{"latitude_deg", v[0]},
                   {"longitude_deg", v[1]},
                   {"height_m", v[2]},
                   {"decimal_year", v[3]},
                   {"declination_deg", m.declination_deg},
                   {"inclination_deg", m.inclination_deg},
                   {"h_nt", m.h_nt},
                   {"x_nt", m.x_nt},
                   {"y_nt", m.y_nt},
                   {"z_nt", m.z_nt},
                   {"f_nt", m.f_nt},
                   {"declination_uncertainty_deg", m.declination_uncertainty_deg}};
  if (const char* w = warning_text(m.warnings)) j["warning"] = w;
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

std::function<int()> setup_wmm(CLI::App& app) {
  auto o = std::make_shared<WmmOptions>();
  app.add_option("LAT_DEG", o->latitude_deg, "geodetic latitude, degrees")->required();
  app.add_option("LON_DEG", o->longitude_deg, "longitude, degrees east")->required();
  app.add_option("HEIGHT_M", o->height_m, "height above the WGS-84 ellipsoid, metres")->required();
  app.add_option("DECIMAL_YEAR", o->decimal_year, "date as a decimal year, 2025.0-2030.0")->required();
  return [o] { return run_wmm(*o); };
}

}  // namespace

COMPASS_EVAL_COMMAND(wmm, "the WMM2025 field at a place and date, as one JSON line", setup_wmm);

}  // namespace compass::eval
