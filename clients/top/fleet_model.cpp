#include "fleet_model.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>

namespace compass::top {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
}  // namespace

void RateMeter::add(int64_t publisher_time_ns, Clock::time_point arrived) {
  // A publisher clock stepped back (or another daemon took over the id): start again.
  if (!times_ns_.empty() && publisher_time_ns < times_ns_.back()) times_ns_.clear();
  times_ns_.push_back(publisher_time_ns);
  const int64_t window_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(kWindow).count();
  while (times_ns_.size() > 1 && times_ns_.front() <= publisher_time_ns - window_ns) times_ns_.pop_front();
  last_arrival_ = arrived;
}

double RateMeter::rate_hz(Clock::time_point now) const {
  if (times_ns_.size() < 2 || now - last_arrival_ >= kWindow) return 0.0;
  const double span_s = static_cast<double>(times_ns_.back() - times_ns_.front()) * 1e-9;
  return span_s > 0 ? static_cast<double>(times_ns_.size() - 1) / span_s : 0.0;
}

void CounterRates::add(Clock::time_point t, const compass_msg_DeviceStatus& s) {
  points_.push_back({t, s.crc_errors, s.sequence_gaps, s.frames_lost});
  while (points_.size() > 2 && points_.front().t < t - kWindow) points_.pop_front();
}

double CounterRates::rate(uint64_t Point::*counter) const {
  if (points_.size() < 2) return kNaN;
  const Point& a = points_.front();
  const Point& b = points_.back();
  const double dt = seconds(b.t - a.t);
  if (dt < 0.5) return kNaN;
  // Counters survive reconnects but restart with the daemon: a step down is a new daemon.
  if (b.*counter < a.*counter) return kNaN;
  return static_cast<double>(b.*counter - a.*counter) / dt;
}

FleetModel::Device& FleetModel::device(const char* id) {
  const std::string_view key(id, strnlen(id, compass_msg_DEVICE_ID_MAX + 1));
  auto it = devices_.find(key);
  if (it == devices_.end()) {
    it = devices_.try_emplace(std::string(key)).first;
    it->second.view.device_id = std::string(key);
    for (double& hz : it->second.view.configured_hz) hz = kNaN;
  }
  return it->second;
}

void FleetModel::telemetry(Device& d, Stream s, int64_t publisher_time_ns, Clock::time_point now) {
  d.meters[static_cast<int>(s)].add(publisher_time_ns, now);
  d.last_sample_at = now;
  d.any_sample = true;
}

void FleetModel::on_status_locked(const compass_msg_DeviceStatus& s, Clock::time_point now) {
  Device& d = device(s.device_id);
  d.view.status = s;
  d.view.has_status = true;
  d.counters.add(now, s);
}

void FleetModel::on_info_locked(const compass_msg_DeviceInfo& s, Clock::time_point) {
  Device& d = device(s.device_id);
  d.view.info = s;
  d.view.has_info = true;
  d.view.configured_hz[static_cast<int>(Stream::kImu)] = s.imu_rate_hz;
  d.view.configured_hz[static_cast<int>(Stream::kMag)] = s.mag_rate_hz;
  d.view.configured_hz[static_cast<int>(Stream::kAttitude)] = s.attitude_rate_hz;
  d.view.configured_hz[static_cast<int>(Stream::kEnvironment)] = s.environment_rate_hz;
}

void FleetModel::on_attitude_locked(const compass_msg_Attitude& s, Clock::time_point now) {
  Device& d = device(s.device_id);
  if (s.source == compass_msg_HOST) {
    d.host_attitude = s;
    d.has_host = true;
    d.host_at = now;
    // The host estimates from the device's samples: its rate is not a stream of the link.
    d.last_sample_at = now;
    d.any_sample = true;
  } else {
    d.device_attitude = s;
    d.has_device = true;
    telemetry(d, Stream::kAttitude, s.host_receive_time_ns, now);
  }
}

void FleetModel::on_environment_locked(const compass_msg_Environment& s, Clock::time_point now) {
  Device& d = device(s.device_id);
  d.view.environment = s;
  d.view.has_environment = true;
  telemetry(d, Stream::kEnvironment, s.host_receive_time_ns, now);
}

void FleetModel::on_imu_locked(const compass_msg_RawImu& s, Clock::time_point now) {
  Device& d = device(s.device_id);
  d.view.imu = s;
  d.view.has_imu = true;
  telemetry(d, Stream::kImu, s.host_receive_time_ns, now);
}

void FleetModel::on_mag_locked(const compass_msg_RawMag& s, Clock::time_point now) {
  Device& d = device(s.device_id);
  d.view.mag = s;
  d.view.has_mag = true;
  telemetry(d, Stream::kMag, s.host_receive_time_ns, now);
}

void FleetModel::on_gone_locked(const std::string& device_id) {
  auto it = devices_.find(device_id);
  if (it != devices_.end()) devices_.erase(it);
}

std::vector<DeviceView> FleetModel::snapshot(Clock::time_point now) {
  std::lock_guard<std::mutex> guard(mutex_);
  std::vector<DeviceView> out;
  out.reserve(devices_.size());
  for (auto& [id, d] : devices_) {
    DeviceView v = d.view;
    const bool host_fresh = d.has_host && now - d.host_at < kHostFresh;
    if (host_fresh || (d.has_host && !d.has_device)) {
      v.attitude = d.host_attitude;
      v.has_attitude = true;
    } else if (d.has_device) {
      v.attitude = d.device_attitude;
      v.has_attitude = true;
    }
    for (int i = 0; i < static_cast<int>(Stream::kCount); ++i) v.received_hz[i] = d.meters[i].rate_hz(now);
    v.crc_errors_per_s = d.counters.crc_errors_per_s();
    v.sequence_gaps_per_s = d.counters.sequence_gaps_per_s();
    v.frames_lost_per_s = d.counters.frames_lost_per_s();
    v.sample_age_s = d.any_sample ? seconds(now - d.last_sample_at) : kNaN;
    v.stopped = !d.any_sample || now - d.last_sample_at >= kStoppedAfter;
    out.push_back(std::move(v));
  }
  return out;
}

size_t FleetModel::size() {
  std::lock_guard<std::mutex> guard(mutex_);
  return devices_.size();
}

}  // namespace compass::top
