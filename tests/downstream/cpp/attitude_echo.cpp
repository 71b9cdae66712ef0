// attitude_echo (C++): prints one line per compass/attitude sample, built with nothing but the
// installed libcompass-dev (find_package(compass CONFIG), target compass::idl) and Cyclone DDS's C
// API, which is what Debian ships.
//   attitude_echo [COUNT [TIMEOUT_S]]   stop after COUNT samples (0: never); exit 1 if no sample
//                                       arrives for TIMEOUT_S seconds (default 30).
#include <compass/compass.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "dds/dds.h"

namespace {
// Deleting the participant deletes everything made under it.
struct Participant {
  dds_entity_t id = dds_create_participant(DDS_DOMAIN_DEFAULT, nullptr, nullptr);
  ~Participant() {
    if (id > 0) dds_delete(id);
  }
};
}  // namespace

int main(int argc, char** argv) {
  const long count = argc > 1 ? std::strtol(argv[1], nullptr, 10) : 0;
  const long timeout_s = argc > 2 ? std::strtol(argv[2], nullptr, 10) : 30;

  Participant participant;
  if (participant.id < 0) {
    std::fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(participant.id));
    return 1;
  }
  const dds_entity_t topic = dds_create_topic(participant.id, &compass_msg_Attitude_desc, "compass/attitude", nullptr, nullptr);
  const std::unique_ptr<dds_qos_t, decltype(&dds_delete_qos)> qos(dds_create_qos(), &dds_delete_qos);
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 16);
  const dds_entity_t reader = dds_create_reader(participant.id, topic, qos.get(), nullptr);
  if (topic < 0 || reader < 0) {
    std::fprintf(stderr, "compass/attitude: %s\n", dds_strretcode(topic < 0 ? topic : reader));
    return 1;
  }
  const dds_entity_t waitset = dds_create_waitset(participant.id);
  dds_waitset_attach(waitset, dds_create_readcondition(reader, DDS_ANY_STATE), 0);

  long printed = 0;
  while (count == 0 || printed < count) {
    if (dds_waitset_wait(waitset, nullptr, 0, DDS_SECS(timeout_s)) == 0) {
      std::fprintf(stderr, "no compass/attitude sample for %ld s\n", timeout_s);
      return 1;
    }
    std::array<compass_msg_Attitude, 16> samples{};
    std::array<void*, 16> pointers{};
    std::array<dds_sample_info_t, 16> infos{};
    for (std::size_t i = 0; i < samples.size(); ++i) pointers[i] = &samples[i];
    const dds_return_t n = dds_take(reader, pointers.data(), infos.data(), samples.size(), samples.size());
    for (dds_return_t i = 0; i < n && (count == 0 || printed < count); ++i) {
      if (!infos[i].valid_data) continue;
      const compass_msg_Attitude& a = samples[i];
      std::printf("%s %s heading_magnetic_deg=%.2f roll_deg=%.2f pitch_deg=%.2f q=%.4f,%.4f,%.4f,%.4f\n", a.device_id,
                  a.source == compass_msg_HOST ? "HOST" : "DEVICE", a.heading_magnetic_deg, a.roll_deg, a.pitch_deg,
                  a.q_body_to_enu[0], a.q_body_to_enu[1], a.q_body_to_enu[2], a.q_body_to_enu[3]);
      ++printed;
    }
    std::fflush(stdout);
  }
  return 0;
}
