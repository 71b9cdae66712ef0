#include "bridge/qos_profiles.hpp"

#include <cmath>

namespace compass::bridge::qos_profiles {

using std::chrono::nanoseconds;

nanoseconds deadline_for_rate(double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) return nanoseconds::max();
  const double period_ns = 1e9 / rate_hz;
  return nanoseconds(static_cast<int64_t>(3.0 * period_ns)) + kDeadlineSlack;
}

dds::Qos telemetry_writer(double rate_hz) {
  dds::Qos q;
  q.reliable(nanoseconds(0)).keep_last(kTelemetryDepth).volatile_durability().liveliness_automatic(kLivelinessLease)
      .autodispose_unregistered(false);
  const nanoseconds deadline = deadline_for_rate(rate_hz);
  if (deadline != nanoseconds::max()) q.deadline(deadline);
  return q;
}

dds::Qos telemetry_reader() {
  dds::Qos q;
  q.reliable(nanoseconds(0)).keep_last(kTelemetryDepth).volatile_durability();
  return q;
}

dds::Qos state_writer() {
  dds::Qos q;
  q.reliable(nanoseconds(0)).keep_last(1).transient_local().liveliness_automatic(kLivelinessLease)
      .autodispose_unregistered(false);
  return q;
}

dds::Qos state_reader() {
  dds::Qos q;
  q.reliable(nanoseconds(0)).keep_last(1).transient_local();
  return q;
}

dds::Qos command_writer() {
  dds::Qos q;
  q.reliable(kCommandBlocking).keep_last(kCommandDepth).volatile_durability();
  return q;
}

dds::Qos command_reader() { return command_writer(); }

dds::Qos ros2_writer() {
  dds::Qos q;
  q.reliable(nanoseconds(0)).keep_last(kRos2Depth).volatile_durability();
  return q;
}

dds::Qos ros2_reader() { return ros2_writer(); }

dds::Qos participant() {
  dds::Qos q;
  q.user_data(kRos2UserData);
  return q;
}

}  // namespace compass::bridge::qos_profiles
