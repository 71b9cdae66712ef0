// compass/command_request -> the protocol message compassd sends to the device, in one place: each
// command kind's scalars (rates in centi-Hz, estimator id, calibration kind), and SET_CALIBRATION
// <-> the protocol's CalibrationModel with the checks a model from the network needs before it goes
// to a device (finite values, a unit quaternion, coverage in 0..1). Policy (who may command, rate
// sets that would silence a device) is the daemon's.
#pragma once

#include "protocol/messages.hpp"

#include "compass.h"

#include <cstdint>
#include <optional>
#include <string>

namespace compass::bridge {

// The request's kind as the integer a peer sent: any 32-bit value may arrive in the enum's place,
// and loading one the enum cannot hold is undefined.
std::int32_t command_kind(const compass_msg_CommandRequest& request);

// The protocol message of a request; nullopt with *why set ("estimator_id must be ...") when the
// request cannot become one. host_time_us: what a TIME_SYNC carries (CLOCK_REALTIME µs now).
std::optional<protocol::Message> command_message(const compass_msg_CommandRequest& request,
                                                 std::uint64_t host_time_us, std::string* why);

// The model of a SET_CALIBRATION request; nullopt with *why set when it is unfit to send.
std::optional<protocol::CalibrationModel> calibration_from_request(const compass_msg_CommandRequest& request,
                                                                   std::string* why);

// Fills the SET_CALIBRATION members of a request (kind set too) from a model.
void set_calibration_request(const protocol::CalibrationModel& model, compass_msg_CommandRequest& request);

// True when the model's protocol 1.1 terms are all at their defaults (identity matrices, zero
// tempcos), i.e. a 1.0 device applies the whole of it.
bool only_protocol10_terms(const protocol::CalibrationModel& model);

}  // namespace compass::bridge
