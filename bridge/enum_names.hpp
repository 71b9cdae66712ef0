// The IDL names of the own enums ("STREAMING"), and back.
#pragma once

#include "compass.h"

#include <optional>
#include <string_view>

namespace compass::bridge {

inline const char* enum_name(compass_msg_Source v) {
  switch (v) {
    case compass_msg_DEVICE: return "DEVICE";
    case compass_msg_HOST: return "HOST";
  }
  return "?";
}

inline const char* enum_name(compass_msg_LinkState v) {
  switch (v) {
    case compass_msg_OPENING: return "OPENING";
    case compass_msg_HANDSHAKE: return "HANDSHAKE";
    case compass_msg_STREAMING: return "STREAMING";
    case compass_msg_STALE: return "STALE";
    case compass_msg_DISCONNECTED: return "DISCONNECTED";
    case compass_msg_INCOMPATIBLE: return "INCOMPATIBLE";
  }
  return "?";
}

inline const char* enum_name(compass_msg_CalibrationState v) {
  switch (v) {
    case compass_msg_NONE: return "NONE";
    case compass_msg_LOADED: return "LOADED";
    case compass_msg_COLLECTING: return "COLLECTING";
    case compass_msg_FITTED: return "FITTED";
    case compass_msg_FAILED: return "FAILED";
    case compass_msg_RECEIVED: return "RECEIVED";
  }
  return "?";
}

inline const char* enum_name(compass_msg_CommandKind v) {
  switch (v) {
    case compass_msg_GET_INFO: return "GET_INFO";
    case compass_msg_SET_RATES: return "SET_RATES";
    case compass_msg_SET_ESTIMATOR: return "SET_ESTIMATOR";
    case compass_msg_CALIBRATION_START: return "CALIBRATION_START";
    case compass_msg_CALIBRATION_STORE: return "CALIBRATION_STORE";
    case compass_msg_REBOOT: return "REBOOT";
    case compass_msg_TIME_SYNC: return "TIME_SYNC";
    case compass_msg_SET_CALIBRATION: return "SET_CALIBRATION";
  }
  return "?";
}

inline const char* enum_name(compass_msg_CommandResult v) {
  switch (v) {
    case compass_msg_ACK: return "ACK";
    case compass_msg_NACK: return "NACK";
    case compass_msg_TIMEOUT: return "TIMEOUT";
    case compass_msg_COMMANDS_DISABLED: return "COMMANDS_DISABLED";
    case compass_msg_UNKNOWN_DEVICE: return "UNKNOWN_DEVICE";
    case compass_msg_LINK_DOWN: return "LINK_DOWN";
    case compass_msg_INVALID_REQUEST: return "INVALID_REQUEST";
  }
  return "?";
}

// Without the IDL's IN_RUN_ prefix (which only keeps the enumerators apart in IDL's one scope).
inline const char* enum_name(compass_msg_InRunCalibrationState v) {
  switch (v) {
    case compass_msg_IN_RUN_OFF: return "OFF";
    case compass_msg_IN_RUN_CONVERGING: return "CONVERGING";
    case compass_msg_IN_RUN_CONVERGED: return "CONVERGED";
    case compass_msg_IN_RUN_REJECTED: return "REJECTED";
  }
  return "?";
}

// Parses an IDL name of E, e.g. command_kind_from_name("REBOOT").
template <class E>
std::optional<E> enum_from_name(std::string_view name, int count) {
  for (int i = 0; i < count; ++i)
    if (name == enum_name(static_cast<E>(i))) return static_cast<E>(i);
  return std::nullopt;
}

}  // namespace compass::bridge
