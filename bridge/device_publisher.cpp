#include "bridge/device_publisher.hpp"

#include "bridge/fixed_string.hpp"
#include "bridge/qos_profiles.hpp"
#include "bridge/realtime_clock.hpp"
#include "bridge/ros2_diagnostics.hpp"

#include <algorithm>
#include <cstring>

namespace compass::bridge {

namespace {

double slower(double a, double b) {
  if (a <= 0) return b;
  if (b <= 0) return a;
  return std::min(a, b);
}

enum Slot { kImu, kMag, kEnv, kInfo, kStatus, kCal, kAtt };  // kAtt: counters only

}  // namespace

struct DevicePublisher::Ros2Writers {
  Ros2Writers(BridgeDomain& domain, const std::string& ns, const dds::Qos& qos)
      : topics(domain.ros2_topics(ns)),
        imu(domain.participant(), topics.imu, &qos),
        mag(domain.participant(), topics.mag, &qos),
        pressure(domain.participant(), topics.pressure, &qos),
        temperature(domain.participant(), topics.temperature, &qos),
        diagnostics(domain.participant(), domain.ros2_diagnostics(), &qos) {}
  const BridgeDomain::Ros2Topics& topics;
  dds::Writer<sensor_msgs_msg_dds__Imu_> imu;
  dds::Writer<sensor_msgs_msg_dds__MagneticField_> mag;
  dds::Writer<sensor_msgs_msg_dds__FluidPressure_> pressure;
  dds::Writer<sensor_msgs_msg_dds__Temperature_> temperature;
  dds::Writer<diagnostic_msgs_msg_dds__DiagnosticArray_> diagnostics;
};

namespace {
dds::Qos telemetry(double hz) { return qos_profiles::telemetry_writer(hz); }
// Names the QoS of a shared writer: telemetry at one rate (its deadline), or state.
std::string telemetry_key(double hz) { return "telemetry@" + std::to_string(hz); }
}  // namespace

DevicePublisher::DevicePublisher(BridgeDomain& domain, DevicePublisherSettings settings)
    : domain_(domain),
      settings_(std::move(settings)),
      frame_id_(ros2::frame_id_for(settings_.ros2_namespace)) {
  const double attitude_hz = slower(settings_.rates.attitude_hz, settings_.rates.host_attitude_hz);
  attitude_ = domain.shared_writer(domain.attitude(), telemetry(attitude_hz), telemetry_key(attitude_hz));
  raw_imu_ = domain.shared_writer(domain.raw_imu(), telemetry(settings_.rates.imu_hz), telemetry_key(settings_.rates.imu_hz));
  raw_mag_ = domain.shared_writer(domain.raw_mag(), telemetry(settings_.rates.mag_hz), telemetry_key(settings_.rates.mag_hz));
  environment_ = domain.shared_writer(domain.environment(), telemetry(settings_.rates.environment_hz),
                                      telemetry_key(settings_.rates.environment_hz));
  device_info_ = domain.shared_writer(domain.device_info(), qos_profiles::state_writer(), "state");
  device_status_ = domain.shared_writer(domain.device_status(), qos_profiles::state_writer(), "state");
  calibration_ = domain.shared_writer(domain.calibration(), qos_profiles::state_writer(), "state");
  if (!settings_.ros2_namespace.empty()) {
    const dds::Qos qos = qos_profiles::ros2_writer();
    ros2_ = std::make_unique<Ros2Writers>(domain, settings_.ros2_namespace, qos);
  }
}

DevicePublisher::~DevicePublisher() { unregister_all(); }

template <class T>
void DevicePublisher::stamp(T& sample) const {
  copy_string(sample.device_id, settings_.device_id);
}

template <class T>
void DevicePublisher::note(dds::Writer<T>& writer) {
  domain_.note_write(writer.handle());
}

template <class T>
dds_return_t DevicePublisher::write(dds::Writer<T>& writer, const T& sample, dds::WriterCounters& counters) {
  const int64_t ts = sample.host_receive_time_ns > 0 ? sample.host_receive_time_ns : realtime_ns();
  const dds_return_t rc = writer.write(sample, ts);
  note(writer);
  if (rc == DDS_RETCODE_OK) {
    ++counters.written;
  } else {
    ++(rc == DDS_RETCODE_TIMEOUT ? counters.timed_out : counters.failed);
    counters.last_error = rc;
  }
  return rc;
}

dds_return_t DevicePublisher::publish(compass_msg_Attitude s) {
  stamp(s);
  const bool host = s.source == compass_msg_HOST;
  (host ? last_host_attitude_ : last_device_attitude_) = s;
  wrote_attitude_source_[host ? 1 : 0] = true;
  return write(*attitude_, s, counted_[kAtt]);
}

dds_return_t DevicePublisher::publish(compass_msg_RawImu s) {
  stamp(s);
  wrote_[kImu] = true;
  const dds_return_t rc = write(*raw_imu_, s, counted_[kImu]);
  if (ros2_) {
    const auto& source = settings_.ros2_orientation_source == Ros2OrientationSource::kHost ? last_host_attitude_
                                                                                             : last_device_attitude_;
    const compass_msg_Attitude* att = source ? &*source : nullptr;
    sensor_msgs_msg_dds__Imu_ msg;
    ros2::fill_imu(s, att, settings_.ros2, frame_id_, msg);
    (void)ros2_->imu.write(msg, s.sample_time_ns > 0 ? s.sample_time_ns : realtime_ns());
    note(ros2_->imu);
  }
  return rc;
}

dds_return_t DevicePublisher::publish(compass_msg_RawMag s) {
  stamp(s);
  wrote_[kMag] = true;
  const dds_return_t rc = write(*raw_mag_, s, counted_[kMag]);
  if (ros2_) {
    sensor_msgs_msg_dds__MagneticField_ msg;
    ros2::fill_mag(s, settings_.ros2, frame_id_, msg);
    (void)ros2_->mag.write(msg, s.sample_time_ns > 0 ? s.sample_time_ns : realtime_ns());
    note(ros2_->mag);
  }
  return rc;
}

dds_return_t DevicePublisher::publish(compass_msg_Environment s) {
  stamp(s);
  wrote_[kEnv] = true;
  const dds_return_t rc = write(*environment_, s, counted_[kEnv]);
  if (ros2_) {
    const int64_t ts = s.sample_time_ns > 0 ? s.sample_time_ns : realtime_ns();
    sensor_msgs_msg_dds__FluidPressure_ p;
    ros2::fill_pressure(s, settings_.ros2, frame_id_, p);
    (void)ros2_->pressure.write(p, ts);
    sensor_msgs_msg_dds__Temperature_ t;
    ros2::fill_temperature(s, settings_.ros2, frame_id_, t);
    (void)ros2_->temperature.write(t, ts);
    note(ros2_->pressure);
    note(ros2_->temperature);
  }
  return rc;
}

dds_return_t DevicePublisher::publish(compass_msg_DeviceInfo s) {
  stamp(s);
  wrote_[kInfo] = true;
  return write(*device_info_, s, counted_[kInfo]);
}

dds_return_t DevicePublisher::publish(compass_msg_DeviceStatus s) {
  stamp(s);
  wrote_[kStatus] = true;
  const dds_return_t rc = write(*device_status_, s, counted_[kStatus]);
  if (ros2_) {
    const ros2::Diagnosis d = ros2::diagnose(s, settings_.ros2_namespace);
    const int64_t now = realtime_ns();
    const ros2::DiagnosticArrayMessage msg(d, now);
    (void)ros2_->diagnostics.write(msg.msg(), now);
    note(ros2_->diagnostics);
  }
  return rc;
}

dds_return_t DevicePublisher::publish(compass_msg_Calibration s) {
  stamp(s);
  wrote_[kCal] = true;
  return write(*calibration_, s, counted_[kCal]);
}

void DevicePublisher::unregister_all() {
  auto unreg = [this](auto& writer, bool& wrote) {
    if (!wrote) return;
    wrote = false;
    typename std::remove_cvref_t<decltype(writer)>::element_type::sample_type key{};
    stamp(key);
    (void)writer->dispose(key);
    (void)writer->unregister_instance(key);
    dds_write_flush(writer->handle());  // the other devices' samples may wait in it too: they go along
  };
  unreg(raw_imu_, wrote_[kImu]);
  unreg(raw_mag_, wrote_[kMag]);
  unreg(environment_, wrote_[kEnv]);
  unreg(device_info_, wrote_[kInfo]);
  unreg(device_status_, wrote_[kStatus]);
  unreg(calibration_, wrote_[kCal]);
  for (int source = 0; source < 2; ++source) {
    if (!wrote_attitude_source_[source]) continue;
    wrote_attitude_source_[source] = false;
    compass_msg_Attitude key{};
    stamp(key);
    key.source = source == 1 ? compass_msg_HOST : compass_msg_DEVICE;
    (void)attitude_->dispose(key);
    (void)attitude_->unregister_instance(key);
    dds_write_flush(attitude_->handle());
  }
}

PublisherCounters DevicePublisher::counters() const {
  PublisherCounters c;
  auto add = [&c](const dds::WriterCounters& w) {
    c.samples_written += w.written;
    c.write_timeouts += w.timed_out;
    c.write_errors += w.failed;
    if (w.last_error != DDS_RETCODE_OK) c.last_error = w.last_error;
  };
  for (const dds::WriterCounters& w : counted_) add(w);
  if (ros2_) {
    add(ros2_->imu.counters());
    add(ros2_->mag.counters());
    add(ros2_->pressure.counters());
    add(ros2_->temperature.counters());
    add(ros2_->diagnostics.counters());
  }
  return c;
}

}  // namespace compass::bridge
