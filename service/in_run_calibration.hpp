// The daemon's side of the in-run magnetometer calibration host fusion learns while the compass
// turns: the mode host fusion runs in, the state DeviceStatus reports, and, in mode "device", when a
// newly converged estimate goes to the device. It goes as SET_CALIBRATION, which the device applies
// and never stores (storing is SAVE_PARAMS, which nothing here sends), so the stored calibration
// stays what it was: a reboot brings it back.
//
// Applied once, not twice: RAW_MAG carries the sensor's counts before any calibration (the device
// applies its model only inside its own estimator), and host fusion calibrates those counts itself
// with the stored model plus its own in-run estimate. The CALIBRATION frame a device sends back for
// a pushed estimate is recognised by its calibration_id (one this class chose) and is not taken as a
// new stored model, so host fusion never stacks its estimate on a copy of itself.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "bridge/fusion/host_fusion.hpp"
#include "compass.h"
#include "protocol/messages.hpp"
#include "service/config.hpp"

namespace compass::service {

// The one mapping of host fusion's state to the IDL enumeration.
compass_msg_InRunCalibrationState to_idl(fusion::InRunCalibrationState state);

// At most one estimate per this interval goes to a device: each one restarts the device's own
// estimator, and a heading that settles again every few seconds is worse than a slightly older
// hard iron.
inline constexpr std::chrono::seconds kInRunPushInterval{60};

struct InRunPushCounters {
  std::uint64_t estimates = 0;   // newly converged estimates seen (the generation grew)
  std::uint64_t sent = 0;        // SET_CALIBRATION frames sent with an estimate
  std::uint64_t acked = 0;       // ... that the device acknowledged
  std::uint64_t failed = 0;      // ... answered by NACK, timeout or a link going down
  std::uint64_t superseded = 0;  // estimates never sent: a newer one came within the interval
  std::uint64_t unfit = 0;       // estimates refused by the model checks (never sent)
};

// Decides when a converged estimate goes to the device. Not thread-safe (the device's strand).
class InRunCalibrationPush {
 public:
  using Clock = std::chrono::steady_clock;
  explicit InRunCalibrationPush(Clock::duration min_interval = kInRunPushInterval) : min_interval_(min_interval) {}

  // The model to send now, if any: the newest converged estimate whose generation has not been sent,
  // once `min_interval` has passed since the last send. `stored_id` is the stored model's
  // calibration_id; the model returned carries an id of its own (never 0, never `stored_id`).
  // `*why_unfit` says why an estimate was refused by the checks a model from the network gets.
  std::optional<protocol::CalibrationModel> poll(const fusion::InRunCalibrationStatus& status, std::uint32_t stored_id,
                                                 Clock::time_point now, std::string* why_unfit = nullptr);
  // The device's answer to the last model sent; one it did not acknowledge is sent again (the newest
  // estimate then) after the interval.
  void on_result(bool acked);

  // A CALIBRATION frame with this id is the device sending back an estimate pushed to it.
  bool is_pushed(std::uint32_t calibration_id) const;
  // The device said it runs a pushed estimate (its CALIBRATION echo), or (false) a stored one.
  void note_device_model(std::uint32_t calibration_id) { device_holds_estimate_ = is_pushed(calibration_id); }
  bool device_holds_estimate() const { return device_holds_estimate_; }

  // Host fusion started afresh (its generations count from 0 again), or the device lost the
  // estimate (it rebooted): the next converged estimate is sent, still no sooner than the interval.
  void restart() { sent_generation_ = 0; seen_generation_ = 0; }

  const InRunPushCounters& counters() const { return counters_; }

 private:
  Clock::duration min_interval_;
  std::optional<Clock::time_point> last_sent_;
  std::uint32_t seen_generation_ = 0;  // newest generation seen converged
  std::uint32_t sent_generation_ = 0;  // the generation last sent (0: none since the last restart)
  std::deque<std::uint32_t> pushed_ids_;  // ids sent this run, newest last (bounded)
  bool device_holds_estimate_ = false;
  InRunPushCounters counters_;
};

}  // namespace compass::service
