// A DDS peer built only from device_status_v1.idl: the program of a third party that was never
// rebuilt after members were appended to compass/device_status.
//   status_v1_peer read DOMAIN SECONDS DEVICE_ID   prints "received N frames_ok=F" for DEVICE_ID
//   status_v1_peer write DOMAIN SECONDS DEVICE_ID FRAMES_OK   publishes that status for SECONDS
// The QoS is the state topics' (reliable, keep last 1, transient local). Exits 2 on a DDS error.
#include "device_status_v1.h"

#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

namespace {

int fail(const char* what, dds_return_t rc) {
  std::fprintf(stderr, "status_v1_peer: %s: %s\n", what, dds_strretcode(rc));
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: status_v1_peer read|write DOMAIN SECONDS DEVICE_ID [FRAMES_OK]\n");
    return 2;
  }
  const std::string mode = argv[1];
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[2]));
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(
                                                            static_cast<int>(std::atof(argv[3]) * 1000));
  const std::string device_id = argv[4];

  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  if (participant < 0) return fail("participant", participant);
  const dds_entity_t topic =
      dds_create_topic(participant, &compass_msg_DeviceStatus_desc, "compass/device_status", nullptr, nullptr);
  if (topic < 0) return fail("topic", topic);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);

  if (mode == "write") {
    if (argc < 6) return fail("write needs FRAMES_OK", DDS_RETCODE_BAD_PARAMETER);
    const dds_entity_t writer = dds_create_writer(participant, topic, qos, nullptr);
    if (writer < 0) return fail("writer", writer);
    compass_msg_DeviceStatus s{};
    std::snprintf(s.device_id, sizeof s.device_id, "%s", device_id.c_str());
    s.link_state = compass_msg_STREAMING;
    s.frames_ok = std::strtoull(argv[5], nullptr, 10);
    s.calibration_state = compass_msg_LOADED;
    while (std::chrono::steady_clock::now() < until) {
      const dds_return_t rc = dds_write(writer, &s);
      if (rc < 0) return fail("write", rc);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  } else {
    const dds_entity_t reader = dds_create_reader(participant, topic, qos, nullptr);
    if (reader < 0) return fail("reader", reader);
    unsigned received = 0;
    unsigned long long frames_ok = 0;
    while (std::chrono::steady_clock::now() < until) {
      compass_msg_DeviceStatus sample{};
      void* samples[1] = {&sample};
      dds_sample_info_t info;
      const dds_return_t n = dds_take(reader, samples, &info, 1, 1);
      if (n < 0) return fail("take", n);
      if (n == 1 && info.valid_data && device_id == sample.device_id) {
        ++received;
        frames_ok = sample.frames_ok;
      }
      if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::printf("received %u frames_ok=%llu\n", received, frames_ok);
  }
  dds_delete_qos(qos);
  dds_delete(participant);
  return 0;
}
