/* attitude_echo (C): prints one line per compass/attitude sample, built with nothing but the
 * installed libcompass-dev (pkg-config compass-idl) and Cyclone DDS.
 *   attitude_echo [COUNT [TIMEOUT_S]]   stop after COUNT samples (0: never); exit 1 if no sample
 *                                       arrives for TIMEOUT_S seconds (default 30). */
#include <stdio.h>
#include <stdlib.h>

#include <compass/compass.h>

#include "dds/dds.h"

static const char* source_name(compass_msg_Source s) { return s == compass_msg_HOST ? "HOST" : "DEVICE"; }

int main(int argc, char** argv) {
  const long count = argc > 1 ? strtol(argv[1], NULL, 10) : 0;
  const long timeout_s = argc > 2 ? strtol(argv[2], NULL, 10) : 30;

  const dds_entity_t participant = dds_create_participant(DDS_DOMAIN_DEFAULT, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(participant));
    return 1;
  }
  const dds_entity_t topic = dds_create_topic(participant, &compass_msg_Attitude_desc, "compass/attitude", NULL, NULL);
  /* compassd's writers are reliable, volatile, keep last: a reliable reader matches them. */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 16);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (topic < 0 || reader < 0) {
    fprintf(stderr, "compass/attitude: %s\n", dds_strretcode(topic < 0 ? topic : reader));
    dds_delete(participant);
    return 1;
  }
  const dds_entity_t waitset = dds_create_waitset(participant);
  dds_waitset_attach(waitset, dds_create_readcondition(reader, DDS_ANY_STATE), 0);

  long printed = 0;
  int rc = 0;
  while (count == 0 || printed < count) {
    if (dds_waitset_wait(waitset, NULL, 0, DDS_SECS(timeout_s)) == 0) {
      fprintf(stderr, "no compass/attitude sample for %ld s\n", timeout_s);
      rc = 1;
      break;
    }
    void* samples[16] = {NULL};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(reader, samples, infos, 16, 16);
    for (dds_return_t i = 0; i < n && (count == 0 || printed < count); ++i) {
      if (!infos[i].valid_data) continue;
      const compass_msg_Attitude* a = samples[i];
      printf("%s %s heading_magnetic_deg=%.2f roll_deg=%.2f pitch_deg=%.2f q=%.4f,%.4f,%.4f,%.4f\n", a->device_id,
             source_name(a->source), a->heading_magnetic_deg, a->roll_deg, a->pitch_deg, a->q_body_to_enu[0],
             a->q_body_to_enu[1], a->q_body_to_enu[2], a->q_body_to_enu[3]);
      ++printed;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    fflush(stdout);
  }
  dds_delete(participant);
  return rc;
}
