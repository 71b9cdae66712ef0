// /metrics (Prometheus text exposition 0.0.4) and /api/devices (JSON) from the fleet's newest state.
// Every sample carries a device_id label; counters end in _total; base units (s, Pa, °C, degrees
// as the angle unit the rest of the system reports).
#pragma once

#include "clients/web/fleet.hpp"

#include <string>

namespace compass::web {

std::string prometheus_text(const Fleet& fleet, SteadyTime now);
std::string devices_json(const Fleet& fleet, SteadyTime now);

// A label value with \, " and newline escaped as the exposition format asks.
std::string escape_label_value(const std::string& v);

}  // namespace compass::web
