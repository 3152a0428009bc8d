/*
 * mimic_c_bad_writer: writes samples a mimic reader cannot decode, with Cyclone DDS's C API and
 * the idlc type in not_a_probe.idl (named "mimic::msg::Probe", one byte long).
 *
 * Usage: mimic_c_bad_writer --domain N --topic T [--readers R] [--count C] [--period-ms P]
 *   Waits (at most 20 s) until R readers (default 1) are matched on topic T, writes C samples
 *   (default 5, reliable), waits for their acknowledgement and prints "wrote C" on stdout, exit 0.
 *   No match in time: exit 1. Bad arguments: exit 2.
 * The domain is configured like mimic's Cyclone defaults (loopback, unicast discovery).
 */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "not_a_probe.h"

static const char kDomainXml[] =
    "<CycloneDDS><Domain id=\"any\"><General>"
    "<Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast>"
    "</General><Discovery>"
    "<ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>15</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers>"
    "</Discovery></Domain></CycloneDDS>";

static int usage(void) {
  fprintf(
      stderr,
      "usage: mimic_c_bad_writer --domain N --topic T [--readers R] [--count C] [--period-ms P]\n");
  return 2;
}

int main(int argc, char** argv) {
  long domain = -1, readers = 1, count = 5, period_ms = 0;
  const char* topic_name = NULL;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (strcmp(argv[i], "--domain") == 0) {
      domain = strtol(argv[i + 1], NULL, 10);
    } else if (strcmp(argv[i], "--topic") == 0) {
      topic_name = argv[i + 1];
    } else if (strcmp(argv[i], "--readers") == 0) {
      readers = strtol(argv[i + 1], NULL, 10);
    } else if (strcmp(argv[i], "--count") == 0) {
      count = strtol(argv[i + 1], NULL, 10);
    } else if (strcmp(argv[i], "--period-ms") == 0) {
      period_ms = strtol(argv[i + 1], NULL, 10);
    } else {
      return usage();
    }
  }
  if (argc % 2 != 1 || domain < 0 || domain > 232 || topic_name == NULL || readers < 1 ||
      count < 1 || period_ms < 0)
    return usage();

  const dds_entity_t d = dds_create_domain((dds_domainid_t)domain, kDomainXml);
  const dds_entity_t p = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (d < 0 || p < 0) return 1;
  const dds_entity_t t = dds_create_topic(p, &mimic_msg_Probe_desc, topic_name, NULL, NULL);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t w = dds_create_writer(p, t, q, NULL);
  dds_delete_qos(q);
  if (t < 0 || w < 0) return 1;

  const dds_time_t deadline = dds_time() + DDS_SECS(20);
  dds_publication_matched_status_t st;
  memset(&st, 0, sizeof st);
  while (dds_get_publication_matched_status(w, &st) == DDS_RETCODE_OK &&
         st.current_count < (uint32_t)readers) {
    if (dds_time() > deadline) {
      fprintf(stderr, "matched %u of %ld readers\n", st.current_count, readers);
      dds_delete(d);
      return 1;
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  for (long i = 0; i < count; ++i) {
    mimic_msg_Probe s;
    s.bogus = (uint8_t)i;
    if (dds_write(w, &s) != DDS_RETCODE_OK) return 1;
    if (period_ms > 0 && i + 1 < count) dds_sleepfor(DDS_MSECS(period_ms));
  }
  dds_wait_for_acks(w, DDS_SECS(5));
  printf("wrote %ld\n", count);
  fflush(stdout);
  dds_delete(d);
  return 0;
}
