#include "service/in_run_calibration.hpp"

#include <algorithm>

#include "bridge/command_mapping.hpp"
#include "bridge/fusion/calibration_wire.hpp"

namespace compass::service {

compass_msg_InRunCalibrationState to_idl(fusion::InRunCalibrationState state) {
  switch (state) {
    case fusion::InRunCalibrationState::kOff: return compass_msg_IN_RUN_OFF;
    case fusion::InRunCalibrationState::kConverging: return compass_msg_IN_RUN_CONVERGING;
    case fusion::InRunCalibrationState::kConverged: return compass_msg_IN_RUN_CONVERGED;
    case fusion::InRunCalibrationState::kRejected: return compass_msg_IN_RUN_REJECTED;
  }
  return compass_msg_IN_RUN_OFF;
}

namespace {
constexpr std::size_t kPushedIdsKept = 16;  // echoes come within a second; a few spare

// An id of the pushed model's own, so its echo is told apart from the stored model (whose id the
// estimate may well carry). The top bit set keeps it clear of small hand-picked ids.
std::uint32_t pushed_id(std::uint32_t stored_id, std::uint32_t generation) {
  std::uint32_t id = 0x8000'0000u | ((stored_id * 2654435761u) ^ (generation * 40503u));
  if (id == stored_id) id ^= 1u;
  return id;
}
}  // namespace

std::optional<protocol::CalibrationModel> InRunCalibrationPush::poll(const fusion::InRunCalibrationStatus& status,
                                                                     std::uint32_t stored_id, Clock::time_point now,
                                                                     std::string* why_unfit) {
  if (status.state != fusion::InRunCalibrationState::kConverged || status.generation == 0) return std::nullopt;
  // Generations only grow within one learning; fewer means host fusion started afresh.
  if (status.generation < seen_generation_) sent_generation_ = 0;
  if (status.generation != seen_generation_) {
    ++counters_.estimates;
    if (seen_generation_ != 0 && sent_generation_ != seen_generation_) ++counters_.superseded;
    seen_generation_ = status.generation;
  }
  if (sent_generation_ == status.generation) return std::nullopt;
  if (last_sent_ && now - *last_sent_ < min_interval_) return std::nullopt;
  // The checks a SET_CALIBRATION from the network gets, and host fusion's own sanity checks.
  const std::vector<std::string> insane = fusion::sanity_problems(status.estimate);
  compass_msg_CommandRequest request{};
  bridge::set_calibration_request(fusion::to_protocol(status.estimate), request);
  std::string why;
  std::optional<protocol::CalibrationModel> model;
  if (insane.empty()) model = bridge::calibration_from_request(request, &why);
  if (!model) {
    ++counters_.unfit;
    sent_generation_ = status.generation;  // not tried again; the next estimate may pass
    if (why_unfit) *why_unfit = insane.empty() ? why : insane.front();
    return std::nullopt;
  }
  model->calibration_id = pushed_id(stored_id, status.generation);
  pushed_ids_.push_back(model->calibration_id);
  if (pushed_ids_.size() > kPushedIdsKept) pushed_ids_.pop_front();
  sent_generation_ = status.generation;
  last_sent_ = now;
  ++counters_.sent;
  return model;
}

void InRunCalibrationPush::on_result(bool acked) {
  if (acked) {
    ++counters_.acked;
  } else {
    ++counters_.failed;
    sent_generation_ = 0;  // the newest estimate is tried again after the interval
  }
}

bool InRunCalibrationPush::is_pushed(std::uint32_t calibration_id) const {
  return std::find(pushed_ids_.begin(), pushed_ids_.end(), calibration_id) != pushed_ids_.end();
}

}  // namespace compass::service
