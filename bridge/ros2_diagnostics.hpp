// DeviceStatus -> ROS 2 diagnostics (diagnostic_msgs/DiagnosticArray on rt/diagnostics), one
// DiagnosticStatus per device, as ROS 2 drivers report theirs:
//   level    the worst of: link (STREAMING OK, OPENING/HANDSHAKE WARN, STALE STALE, DISCONNECTED and
//            INCOMPATIBLE ERROR), a duplicate device id (ERROR), the host/device divergence warning,
//            the calibration (NONE, FAILED, in-run REJECTED: WARN) and foreign writers (WARN)
//   message  the reasons for the level, "; "-separated ("streaming" when OK)
//   name     "compassd: <ros2 namespace>", hardware_id the device id
//   values   every DeviceStatus member but the id, by its IDL name, enums by their IDL names
#pragma once

#include "compass.h"
#include "diagnostic_msgs/msg/DiagnosticArray.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace compass::bridge::ros2 {

inline constexpr uint8_t kDiagnosticOk = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_OK;
inline constexpr uint8_t kDiagnosticWarn = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_WARN;
inline constexpr uint8_t kDiagnosticError = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_ERROR;
inline constexpr uint8_t kDiagnosticStale = diagnostic_msgs_msg_dds__DiagnosticStatus_Constants_STALE;

struct Diagnosis {
  uint8_t level = kDiagnosticOk;
  std::string name;
  std::string message;
  std::string hardware_id;
  std::vector<std::pair<std::string, std::string>> values;
};

// ns: the device's ROS 2 namespace as the publisher holds it (no leading '/').
Diagnosis diagnose(const compass_msg_DeviceStatus& status, const std::string& ns);

// A DiagnosticArray_ whose strings and sequences point into the Diagnosis it was made from (keep
// both alive until written). stamp_ns: CLOCK_REALTIME.
class DiagnosticArrayMessage {
 public:
  DiagnosticArrayMessage(const Diagnosis& d, int64_t stamp_ns);
  DiagnosticArrayMessage(const DiagnosticArrayMessage&) = delete;
  DiagnosticArrayMessage& operator=(const DiagnosticArrayMessage&) = delete;
  const diagnostic_msgs_msg_dds__DiagnosticArray_& msg() const { return msg_; }

 private:
  std::vector<diagnostic_msgs_msg_dds__KeyValue_> values_;
  diagnostic_msgs_msg_dds__DiagnosticStatus_ status_{};
  diagnostic_msgs_msg_dds__DiagnosticArray_ msg_{};
};

}  // namespace compass::bridge::ros2
