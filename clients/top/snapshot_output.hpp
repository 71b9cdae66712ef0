// compass-top's snapshots for scripts and logs: plain text (a header line of field names, then one
// line per device, whitespace-separated, device_id first and never cut, no escape codes) and JSON
// (an array of objects keyed by the same names, with the JSON-only fields beside them).
#pragma once

#include "fleet_model.hpp"

#include <string>
#include <vector>

namespace compass::top {

std::string snapshot_text(const std::vector<DeviceView>& rows);
std::string snapshot_json(const std::vector<DeviceView>& rows);

}  // namespace compass::top
