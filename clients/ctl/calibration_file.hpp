// A device's calibration model as a JSON file (compass-ctl calibration save/load): the members of
// compass/calibration under their IDL names, one member list for reading the published state and for
// filling a SET_CALIBRATION request.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "compass.h"

namespace compass::ctl {

inline constexpr const char* kCalibrationFileFormat = "compassd-calibration-1";

// The published model of one device as the file's JSON.
nlohmann::json calibration_to_json(const compass_msg_Calibration& c);

// The file's JSON into the SET_CALIBRATION members of `request` (kind set too). False with `error`
// naming the member when the file is not a calibration file or a member is missing or malformed;
// the model's plausibility is checked separately (bridge::calibration_from_request).
bool calibration_from_json(const nlohmann::json& j, compass_msg_CommandRequest& request, std::string& error);

}  // namespace compass::ctl
