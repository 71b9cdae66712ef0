// Where compass-calibrate's samples come from: compassd over DDS (raw_imu and raw_mag of one
// device, with its calibration in use from compass/calibration), or a file of JSON lines as
// `compass-echo --json --topic all` writes them (for replaying a recorded session).
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bridge/fusion/calibration_model.hpp"
#include "collector.hpp"

namespace compass::calibrate {

struct FileReadResult {
  bool ok{false};
  std::string error;
  std::size_t lines{0}, used{0}, bad{0};  // bad: unparsable or incomplete lines (counted, skipped)
};
// Reads raw_imu / raw_mag objects (IDL member names) of `device` (empty = any) into the collector.
FileReadResult read_json_lines(const std::string& path, const std::string& device, Collector& out);

struct DdsCollectSettings {
  std::string device;          // device_id or device name
  double max_s{90};            // stop collecting after this long (wall clock)
  double min_s{20};            // collect at least this long before stopping on coverage
  double target_coverage{0.85};
  int domain{-1};              // -1: the Cyclone configuration's
};

struct DdsCollectResult {
  bool ok{false};
  std::string error;
  std::string device_id;                              // resolved id
  std::optional<fusion::CalibrationModel> in_use;     // from compass/calibration, if published
};
// Collects until max_s, target coverage after min_s, or `stop`; calls progress about once a second.
DdsCollectResult collect_over_dds(const DdsCollectSettings& s, Collector& out, const std::atomic<bool>& stop,
                                  const std::function<void(const Progress&)>& progress);

// Sends the model to the device through compassd and waits for the device to report its id.
// Returns an empty string on success, else why not.
// What compass-calibrate checks before the user starts turning: the device is on the domain and
// whether its daemon accepts commands (DeviceStatus.commands_accepted).
struct DevicePresence {
  bool found{false};
  std::string device_id;
  bool commands_accepted{false};
  std::vector<std::string> others;  // device ids seen that are not the one asked for
};
DevicePresence find_device_over_dds(const DdsCollectSettings& s, double timeout_s);

std::string apply_over_dds(const DdsCollectSettings& s, const std::string& device_id,
                           const fusion::CalibrationModel& model);

}  // namespace compass::calibrate
