#include "bridge/bridge_domain.hpp"

#include "bridge/dds/error.hpp"
#include "bridge/qos_profiles.hpp"
#include "bridge/topic_names.hpp"

#include <algorithm>

namespace compass::bridge {

namespace tn = topic_names;

namespace {

// Cyclone holds a batched writer's samples until dds_write_flush (or its packet is full).
constexpr const char* kWriteBatchFragment = "<Internal><WriteBatch>true</WriteBatch></Internal>";

// Only a domain of its own (cyclone_config given) batches: the process-wide domain of
// $CYCLONEDDS_URI is shared with whoever else in the process uses that id.
dds_entity_t make_domain(const BridgeDomainSettings& settings) {
  if (settings.cyclone_config.empty()) return 0;
  const std::string config =
      settings.batch_writes ? settings.cyclone_config + "," + kWriteBatchFragment : settings.cyclone_config;
  const dds_domainid_t id = settings.domain_id == DDS_DOMAIN_DEFAULT ? 0 : settings.domain_id;
  return dds::check(dds_create_domain(id, config.c_str()), ("dds_create_domain with " + config).c_str());
}

dds::Participant make_participant(const BridgeDomainSettings& settings) {
  const dds::Qos qos = qos_profiles::participant();
  return dds::Participant(settings.domain_id, &qos);
}

}  // namespace

BridgeDomain::BridgeDomain(const BridgeDomainSettings& settings)
    : domain_(make_domain(settings)),
      participant_(make_participant(settings)),
      attitude_(participant_, tn::kAttitude),
      raw_imu_(participant_, tn::kRawImu),
      raw_mag_(participant_, tn::kRawMag),
      environment_(participant_, tn::kEnvironment),
      device_info_(participant_, tn::kDeviceInfo),
      device_status_(participant_, tn::kDeviceStatus),
      calibration_(participant_, tn::kCalibration),
      command_request_(participant_, tn::kCommandRequest),
      command_reply_(participant_, tn::kCommandReply),
      batch_writes_(settings.batch_writes && !settings.cyclone_config.empty()) {}

void BridgeDomain::note_write(dds_entity_t writer) {
  if (!batch_writes_) return;
  if (std::find(unflushed_.begin(), unflushed_.end(), writer) != unflushed_.end()) return;
  unflushed_.push_back(writer);
  if (unflushed_.size() > 1) return;  // a flush is already due
  if (schedule_flush_) {
    schedule_flush_();
  } else {
    flush();
  }
}

void BridgeDomain::flush() {
  // A writer deleted since its note is a handle Cyclone no longer knows: dds_write_flush ignores it.
  for (const dds_entity_t w : unflushed_) dds_write_flush(w);
  unflushed_.clear();
}

const BridgeDomain::Ros2Topics& BridgeDomain::ros2_topics(const std::string& ns) {
  std::lock_guard lock(ros2_mutex_);
  auto& slot = ros2_[ns];
  if (!slot) {
    slot = std::unique_ptr<Ros2Topics>(new Ros2Topics{
        dds::Topic<sensor_msgs_msg_dds__Imu_>(participant_, tn::ros2_imu(ns)),
        dds::Topic<sensor_msgs_msg_dds__MagneticField_>(participant_, tn::ros2_mag(ns)),
        dds::Topic<sensor_msgs_msg_dds__FluidPressure_>(participant_, tn::ros2_pressure(ns)),
        dds::Topic<sensor_msgs_msg_dds__Temperature_>(participant_, tn::ros2_temperature(ns))});
  }
  return *slot;
}

const dds::Topic<diagnostic_msgs_msg_dds__DiagnosticArray_>& BridgeDomain::ros2_diagnostics() {
  std::lock_guard lock(ros2_mutex_);
  if (!ros2_diagnostics_) {
    ros2_diagnostics_ = std::make_unique<dds::Topic<diagnostic_msgs_msg_dds__DiagnosticArray_>>(
        participant_, tn::kRos2Diagnostics);
  }
  return *ros2_diagnostics_;
}

}  // namespace compass::bridge
