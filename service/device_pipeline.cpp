// Mapping, fusion, cross-check and publishing of one device's messages.
#include "service/device_pipeline.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstring>
#include <type_traits>

#include "bridge/enum_names.hpp"
#include "bridge/fixed_string.hpp"
#include "bridge/fusion/calibration_wire.hpp"
#include "bridge/realtime_clock.hpp"
#include "core/estimator.hpp"

namespace compass::service {

using bridge::copy_string;
using bridge::realtime_ns;

namespace {
compass_msg_LinkState to_idl(LinkState s) {
  switch (s) {
    case LinkState::kOpening: return compass_msg_OPENING;
    case LinkState::kHandshake: return compass_msg_HANDSHAKE;
    case LinkState::kStreaming: return compass_msg_STREAMING;
    case LinkState::kStale: return compass_msg_STALE;
    case LinkState::kDisconnected: return compass_msg_DISCONNECTED;
    case LinkState::kIncompatible: return compass_msg_INCOMPATIBLE;
  }
  return compass_msg_DISCONNECTED;
}

fusion::LocationSettings to_fusion(const LocationConfig& loc) {
  fusion::LocationSettings out;
  switch (loc.kind) {
    case LocationKind::kNone: out.source = fusion::DeclinationSource::kNone; break;
    case LocationKind::kDeclination:
      out.source = fusion::DeclinationSource::kManual;
      out.declination_deg = loc.declination_deg;
      break;
    case LocationKind::kPosition:
      out.source = fusion::DeclinationSource::kWmm;
      out.latitude_deg = loc.latitude_deg;
      out.longitude_deg = loc.longitude_deg;
      out.height_m = loc.height_m;
      break;
  }
  return out;
}

bridge::SampleMapperSettings mapper_settings(const PipelineSettings& s) {
  bridge::SampleMapperSettings m;
  m.device_id = s.device.device_id;
  m.device_name = s.device.name;
  m.hostname = s.hostname;
  m.publisher = s.publisher;
  m.port = s.device.port;
  m.ros2_namespace = s.device.ros2_namespace;
  return m;  // the declination comes from host fusion (the constructor), so both use the same one
}

bridge::DevicePublisherSettings publisher_settings(const PipelineSettings& s) {
  bridge::DevicePublisherSettings p;
  p.device_id = s.device.device_id;
  p.ros2_namespace = s.device.ros2_namespace;
  p.rates.imu_hz = s.device.rates.raw_imu_hz;
  p.rates.mag_hz = s.device.rates.raw_mag_hz;
  p.rates.attitude_hz = s.device.rates.attitude_hz;
  p.rates.host_attitude_hz = s.device.rates.attitude_hz > 0 ? s.device.rates.attitude_hz : 100.0;
  p.rates.environment_hz = s.device.rates.environment_hz;
  p.ros2_orientation_source = s.device.ros2_source == Ros2Source::kDevice ? bridge::Ros2OrientationSource::kDevice
                                                                         : bridge::Ros2OrientationSource::kHost;
  return p;
}

// Angles of a sample from its quaternion, which is referenced to true north when
// ATTITUDE_TRUE_HEADING is set and to magnetic north otherwise.
void set_angles(compass_msg_Attitude& a) {
  const auto e = bridge::euler_from_quaternion(a.q_body_to_enu);
  a.roll_deg = e.roll_deg;
  a.pitch_deg = e.pitch_deg;
  if (a.flags & compass_msg_ATTITUDE_TRUE_HEADING) {
    a.heading_true_deg = e.heading_deg;
    a.heading_magnetic_deg = bridge::wrap_360(e.heading_deg - a.declination_deg);
  } else {
    a.heading_magnetic_deg = e.heading_deg;
  }
}

// An estimate without a magnetometer heading yet (just started or restarted, or no field samples)
// has an arbitrary heading: it is not compared.
constexpr std::uint32_t kNoHeadingYet = compass_msg_ATTITUDE_INITIALISING | compass_msg_ATTITUDE_MAG_UNAVAILABLE;

// The declination turned into a sample's quaternion (0: magnetic ENU).
double north_declination_deg(const compass_msg_Attitude& a) {
  return (a.flags & compass_msg_ATTITUDE_TRUE_HEADING) ? a.declination_deg : 0.0;
}
}  // namespace

DevicePipeline::DevicePipeline(bridge::BridgeDomain& domain, PipelineSettings settings)
    : settings_(std::move(settings)),
      mapper_(mapper_settings(settings_)),
      publisher_(domain, publisher_settings(settings_)),
      fusion_settings_([&] {
        fusion::HostFusionSettings f;
        f.location = to_fusion(settings_.location);
        f.in_run_calibration = settings_.device.in_run_calibration;
        return f;
      }()),
      fusion_(fusion_settings_),
      cross_check_(settings_.cross_check),
      mounting_(settings_.device.mounting),
      in_run_push_(settings_.in_run_push_interval) {
  const double host_hz = settings_.device.rates.attitude_hz > 0 ? settings_.device.rates.attitude_hz : 100.0;
  host_period_us_ = static_cast<std::uint64_t>(1e6 / host_hz);
  // The device's attitude is published in the host's frame: true north with the declination host
  // fusion resolved (manual or WMM at start-up), magnetic north without one.
  const fusion::HostAttitude h = fusion_.attitude();
  if ((h.host_flags & fusion::kHostNoTrueHeading) == 0) mapper_.set_declination_deg(h.declination_deg);
}

DevicePipeline::~DevicePipeline() = default;

void DevicePipeline::on_message(DeviceSession& session, const protocol::Message& message, const FrameTimes& times) {
  (void)session;
  // The session has unwrapped the device time and run the clock model already.
  bridge::MappedSample out =
      mapper_.map(message, bridge::SampleStamps{times.device_time_us, times.host_receive_ns, times.sample_time_ns});
  std::visit(
      [&](auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, compass_msg_RawImu>) {
          on_imu(s, times.host_receive_ns);
        } else if constexpr (std::is_same_v<T, compass_msg_RawMag>) {
          on_mag(s);
        } else if constexpr (std::is_same_v<T, compass_msg_Attitude>) {
          on_device_attitude(s);
        } else if constexpr (std::is_same_v<T, compass_msg_Environment>) {
          publisher_.publish(s);
          ++counters_.published;
        } else if constexpr (std::is_same_v<T, compass_msg_DeviceInfo>) {
          publisher_.publish(s);
          ++counters_.published;
        } else if constexpr (std::is_same_v<T, compass_msg_Calibration>) {
          publisher_.publish(s);
          ++counters_.published;
          on_calibration(s);
        } else if constexpr (std::is_same_v<T, bridge::DeviceStatusUpdate>) {
          // A STATUS can change the state of the model in use (stored: LOADED).
          if (auto update = mapper_.take_calibration_update()) {
            publisher_.publish(*update);
            ++counters_.published;
          }
        } else if constexpr (std::is_same_v<T, bridge::DeviceText>) {
          ++counters_.device_texts;
          const auto level = s.severity == protocol::TextSeverity::kError     ? spdlog::level::err
                             : s.severity == protocol::TextSeverity::kWarning ? spdlog::level::warn
                             : s.severity == protocol::TextSeverity::kInfo    ? spdlog::level::info
                                                                               : spdlog::level::debug;
          spdlog::log(level, "{}: device says: {}", settings_.device.name, s.text);
        }
        // ACK/NACK and TIME_SYNC_REPLY are the session's.
      },
      out);
}

// The device sends CALIBRATION when it boots, fits or receives a model, and each time restarts its
// estimator with it (the old attitude and the field reference it learnt were made with the old
// model). Host fusion does the same at the same frame: the next samples feed both restarted
// estimators, so the two agree at once instead of the host re-learning its reference for half a
// minute. A model with a new calibration_id is a new stored calibration: what host fusion learnt in
// the run was learnt on top of the old one, so it starts afresh, in-run learning included. The
// device sending back an in-run estimate pushed to it changes nothing on the host: host fusion
// already applies the stored model and that estimate to the raw counts, and taking the echo as the
// stored model would apply the learnt iron twice.
void DevicePipeline::on_calibration(const compass_msg_Calibration& s) {
  const protocol::CalibrationModel& model = mapper_.calibration();
  cross_check_.reset();
  in_run_push_.note_device_model(model.calibration_id);
  if (in_run_push_.is_pushed(model.calibration_id)) {
    spdlog::debug("{}: the device runs the in-run calibration estimate {:08x}", settings_.device.name,
                  model.calibration_id);
    return;
  }
  const bool new_model = !have_stored_calibration_ || model.calibration_id != stored_calibration_.calibration_id;
  stored_calibration_ = model;
  have_stored_calibration_ = true;
  std::vector<std::string> problems;
  if (new_model) {
    problems = restart_fusion(fusion::from_protocol(model));
  } else {
    problems = fusion_.set_calibration(fusion::from_protocol(model));
    fusion_.reset();
  }
  // Either way the device now runs its stored model: an estimate it had is gone (a reboot), and
  // the newest one is sent again.
  in_run_push_.restart();
  if (!problems.empty()) {
    ++counters_.calibrations_refused;
    spdlog::warn("{}: the device's calibration {} is not used by host fusion: {}", settings_.device.name,
                 s.calibration_id, problems.front());
  }
}

std::vector<std::string> DevicePipeline::restart_fusion(const fusion::CalibrationModel& model) {
  fusion::HostFusion fresh(fusion_settings_);
  std::vector<std::string> problems = fresh.set_calibration(model);
  if (!problems.empty()) fresh.set_calibration(fusion_.calibration());  // the old model stays in use
  fusion_ = std::move(fresh);
  return problems;
}

void DevicePipeline::restart_in_run_calibration(const std::string& why) {
  if (settings_.device.in_run_calibration == InRunCalibration::kOff) return;
  spdlog::info("{}: in-run calibration starts again ({})", settings_.device.name, why);
  restart_fusion(fusion_.calibration());
  in_run_push_.restart();
}

fusion::InRunCalibrationStatus DevicePipeline::in_run_status() const {
  return in_run_source_ ? in_run_source_() : fusion_.in_run_calibration();
}

std::optional<protocol::CalibrationModel> DevicePipeline::model_to_restore_before_store() const {
  if (!in_run_push_.device_holds_estimate()) return std::nullopt;
  return stored_calibration_;
}

// After each magnetometer sample: a change of state is logged once; in mode "device" a newly
// converged estimate goes to the device (SET_CALIBRATION, never SAVE_PARAMS), at most once per
// interval, not while the device runs its own calibration, and only on a streaming link.
void DevicePipeline::check_in_run_calibration() {
  const fusion::InRunCalibrationStatus st = in_run_status();
  if (st.state != logged_in_run_state_) {
    spdlog::info("{}: in-run calibration {} -> {} (estimate {})", settings_.device.name,
                 bridge::enum_name(to_idl(logged_in_run_state_)), bridge::enum_name(to_idl(st.state)), st.generation);
    logged_in_run_state_ = st.state;
  }
  if (settings_.device.in_run_calibration != InRunCalibration::kDevice || !session_) return;
  if (st.state != fusion::InRunCalibrationState::kConverged || session_->state() != LinkState::kStreaming) return;
  if (mapper_.device_collecting()) return;
  // An estimate is a whole model (gyro and accelerometer terms included, taken from the stored
  // one): without the device's own CALIBRATION host fusion's model is not the device's, and
  // sending it would replace the device's other terms until it reboots.
  if (!have_stored_calibration_) {
    if (!unknown_model_logged_)
      spdlog::warn("{}: in-run calibration estimate {} not sent: the device's calibration is not known yet (it "
                   "sends it at boot and after each change)", settings_.device.name, st.generation);
    unknown_model_logged_ = true;
    return;
  }
  std::string why_unfit;
  const auto model =
      in_run_push_.poll(st, stored_calibration_.calibration_id, std::chrono::steady_clock::now(), &why_unfit);
  if (!model) {
    if (!why_unfit.empty())
      spdlog::warn("{}: in-run calibration estimate {} not sent to the device: {}", settings_.device.name,
                   st.generation, why_unfit);
    return;
  }
  spdlog::info("{}: in-run calibration estimate {} sent to the device as calibration {:08x} (applied, not stored; "
               "hard iron {:.2f} {:.2f} {:.2f} uT; {} sent so far)",
               settings_.device.name, st.generation, model->calibration_id, model->hard_iron_ut[0],
               model->hard_iron_ut[1], model->hard_iron_ut[2], in_run_push_.counters().sent);
  protocol::SetCalibration sc{};
  sc.model = *model;
  std::weak_ptr<bool> alive = alive_;
  const std::uint32_t id = model->calibration_id;
  session_->send_command(protocol::make_message(sc), [this, alive, id](const CommandResult& r) {
    if (alive.expired()) return;
    const bool acked = r.outcome == CommandOutcome::kAck;
    in_run_push_.on_result(acked);
    if (acked) return;
    const char* what = r.outcome == CommandOutcome::kNack      ? "refused it (NACK)"
                       : r.outcome == CommandOutcome::kTimeout ? "did not answer"
                                                                : "went away";
    spdlog::log(in_run_failure_logged_ ? spdlog::level::debug : spdlog::level::warn,
                "{}: the device {} when sent in-run calibration {:08x}; the newest estimate is sent again later{}",
                settings_.device.name, what, id,
                in_run_failure_logged_ ? "" : " (further failures are logged at debug level)");
    in_run_failure_logged_ = true;
  });
}

void DevicePipeline::on_imu(compass_msg_RawImu& s, std::int64_t host_ns) {
  fusion::Vec3d acc{s.accel_m_s2[0], s.accel_m_s2[1], s.accel_m_s2[2]};
  fusion::Vec3d gyro{s.gyro_rad_s[0], s.gyro_rad_s[1], s.gyro_rad_s[2]};
  // The IMU's own temperature drives the calibration's bias tempcos; without a DEVICE_INFO (no
  // temperature scale yet) it is unknown, and the biases apply as at their reference temperature.
  const auto& info = mapper_.device_info();
  const bool temperature_known = info && info->imu_temp_c_per_count > 0 && std::isfinite(s.temperature_c);
  fusion_.feed_imu(s.device_time_us, acc, gyro, s.saturation_flags == 0, temperature_known ? s.temperature_c : NAN);
  mounting_.rotate_vector(s.accel_m_s2);
  mounting_.rotate_vector(s.gyro_rad_s);
  publisher_.publish(s);
  ++counters_.published;
  if (s.device_time_us >= last_host_publish_us_ + host_period_us_ || s.device_time_us < last_host_publish_us_) {
    publish_host_attitude(s, host_ns);
  }
}

void DevicePipeline::on_mag(compass_msg_RawMag& s) {
  fusion::Vec3d mag{s.field_measured_ut[0], s.field_measured_ut[1], s.field_measured_ut[2]};
  fusion_.feed_mag(s.device_time_us, mag, (s.status & protocol::kMagStatusOverflow) == 0);
  check_in_run_calibration();
  mounting_.rotate_vector(s.field_measured_ut);
  mounting_.rotate_vector(s.field_calibrated_ut);
  publisher_.publish(s);
  ++counters_.published;
}

void DevicePipeline::on_device_attitude(compass_msg_Attitude& s) {
  // Before the mounting rotation: both estimates are of the compass's own body.
  if ((s.flags & kNoHeadingYet) == 0)
    cross_check_.on_device(s.device_time_us, s.q_body_to_enu, north_declination_deg(s));
  if (cross_check_.state().warning) s.flags |= compass_msg_ATTITUDE_DIVERGENCE;
  if (!mounting_.identity()) {
    mounting_.rotate_attitude(s.q_body_to_enu);
    set_angles(s);
  }
  publisher_.publish(s);
  ++counters_.published;
  if (attitude_observer_) attitude_observer_(s);
}

void DevicePipeline::publish_host_attitude(const compass_msg_RawImu& imu, std::int64_t host_ns) {
  const fusion::HostAttitude h = fusion_.attitude();
  if (!h.valid) return;
  last_host_publish_us_ = imu.device_time_us;
  const bool true_heading = (h.host_flags & fusion::kHostNoTrueHeading) == 0;
  if ((h.estimator_flags & kNoHeadingYet) == 0)
    cross_check_.on_host(h.time_us, h.q_body_to_enu, true_heading ? h.declination_deg : 0.0);
  compass_msg_Attitude a{};
  copy_string(a.device_id, settings_.device.device_id);
  a.source = compass_msg_HOST;
  a.device_time_us = h.time_us;
  a.host_receive_time_ns = host_ns;
  a.sample_time_ns = imu.sample_time_ns;
  a.frame_seq = imu.frame_seq;
  for (int i = 0; i < 4; ++i) a.q_body_to_enu[i] = h.q_body_to_enu[i];
  a.roll_deg = h.roll_deg;
  a.pitch_deg = h.pitch_deg;
  a.heading_magnetic_deg = h.heading_magnetic_deg;
  a.declination_deg = true_heading ? h.declination_deg : std::nan("");
  a.heading_true_deg = true_heading ? h.heading_true_deg : std::nan("");
  a.heading_accuracy_deg = h.heading_accuracy_deg;
  a.flags = h.estimator_flags;
  if (true_heading) a.flags |= compass_msg_ATTITUDE_TRUE_HEADING;
  if (!std::isfinite(a.heading_accuracy_deg)) a.flags |= compass_msg_ATTITUDE_HEADING_ACCURACY_UNKNOWN;
  if (cross_check_.state().warning) a.flags |= compass_msg_ATTITUDE_DIVERGENCE;
  a.estimator_id = static_cast<std::uint8_t>(core::EstimatorId::kAhrs);
  if (!mounting_.identity()) {
    mounting_.rotate_attitude(a.q_body_to_enu);
    set_angles(a);
  }
  publisher_.publish(a);
  ++counters_.host_attitudes;
  if (attitude_observer_) attitude_observer_(a);
}

void DevicePipeline::on_state(DeviceSession& session, LinkState from, LinkState to, const std::string& why) {
  auto level = (to == LinkState::kDisconnected || to == LinkState::kIncompatible || to == LinkState::kStale)
                   ? spdlog::level::warn
                   : spdlog::level::info;
  // While the device stays away, each retry is logged at debug level only (the first one says it).
  const bool retry = to == LinkState::kOpening || (to == LinkState::kDisconnected && from == LinkState::kOpening);
  if (retry && retrying_) level = spdlog::level::debug;
  if (to == LinkState::kDisconnected) retrying_ = true;
  if (to == LinkState::kHandshake) retrying_ = false;
  if (from == to) {
    spdlog::log(level, "{} ({}): {}: {}", settings_.device.name, settings_.device.device_id, link_state_name(to), why);
  } else {
    spdlog::log(level, "{} ({}): {} -> {}: {}", settings_.device.name, settings_.device.device_id,
                link_state_name(from), link_state_name(to), why);
  }
  if (to == LinkState::kDisconnected) {
    fusion_.reset();
    cross_check_.reset();
  }
  (void)session;
  if (session_) publish_status();
}

compass_msg_DeviceStatus DevicePipeline::build_status() const {
  compass_msg_DeviceStatus st{};
  mapper_.fill_status(st);
  copy_string(st.device_id, settings_.device.device_id);
  copy_string(st.port, settings_.device.port);
  st.duplicate_device_id = duplicate_;
  st.commands_accepted = settings_.commands_accepted;
  st.foreign_writers = foreign_writers_;
  st.divergence_deg = cross_check_.state().divergence_deg;
  st.divergence_warning = cross_check_.state().warning;
  st.in_run_calibration = to_idl(in_run_status().state);
  if (!session_) return st;
  const DeviceSession& s = *session_;
  st.link_state = to_idl(s.state());
  s.link_decoder().fill_status(st, realtime_ns());  // link counters, reconnects and load
  // The session's last error (with its time and kind), not the decoder's own wording.
  std::string error = s.last_error();
  if (duplicate_) error = "device_id " + settings_.device.device_id + " is also published by another daemon";
  copy_string(st.last_error, error);
  const ClockState clock = s.clock();
  st.clock_offset_ns = static_cast<std::int64_t>(clock.offset_ns);
  st.clock_drift_ppm = clock.drift_ppm;
  if (st.host_receive_time_ns == 0) st.host_receive_time_ns = realtime_ns();
  st.sample_time_ns = st.host_receive_time_ns;
  return st;
}

void DevicePipeline::publish_status() {
  compass_msg_DeviceStatus st = build_status();
  st.host_receive_time_ns = realtime_ns();
  st.sample_time_ns = st.host_receive_time_ns;
  publisher_.publish(st);
  ++counters_.statuses;
  log_new_errors();
}

// Each kind of link error is logged once at warning level with its context; later ones are in
// the counters of DeviceStatus (and at debug level).
void DevicePipeline::log_new_errors() {
  if (!session_) return;
  const auto& c = session_->link_decoder().counters();
  const auto kinds = bridge::link_error_kinds();
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    const bridge::LinkErrorKind& k = kinds[i];
    const std::uint64_t now = c.*k.counter, before = logged_.*k.counter;
    if (!k.damage || now == before) continue;
    const bool first = (logged_kinds_ & (1u << i)) == 0;
    logged_kinds_ |= 1u << i;
    spdlog::log(first ? spdlog::level::warn : spdlog::level::debug,
                "{} on {}: {} new {} (total {}, {} frames ok){}", settings_.device.name, settings_.device.port,
                now - before, k.plural, now, c.frames_ok,
                first ? "; further ones are counted in compass/device_status" : "");
  }
  logged_ = c;
}

}  // namespace compass::service
