#include "clients/fleet_readers/fleet_readers.hpp"

#include "bridge/qos_profiles.hpp"

namespace compass::fleet {

namespace qp = bridge::qos_profiles;

dds::Qos telemetry_reader() {
  dds::Qos q = qp::telemetry_reader();
  q.keep_last(kTelemetryDepth);
  return q;
}

FleetReaders::FleetReaders(const bridge::BridgeDomain& domain)
    : status(domain.participant(), domain.device_status(), qp::state_reader()),
      info(domain.participant(), domain.device_info(), qp::state_reader()),
      calibration(domain.participant(), domain.calibration(), qp::state_reader()),
      attitude(domain.participant(), domain.attitude(), telemetry_reader()),
      environment(domain.participant(), domain.environment(), telemetry_reader()),
      imu(domain.participant(), domain.raw_imu(), telemetry_reader()),
      mag(domain.participant(), domain.raw_mag(), telemetry_reader()) {}

std::array<dds_entity_t, 7> FleetReaders::handles() const {
  return {status.handle(), info.handle(), calibration.handle(), attitude.handle(),
          environment.handle(), imu.handle(), mag.handle()};
}

}  // namespace compass::fleet
