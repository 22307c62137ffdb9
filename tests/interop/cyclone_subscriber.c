/* A dashboard nobody in pam-ilc wrote the DDS of: Eclipse Cyclone DDS (C), its types compiled by
 * Cyclone's own idlc from idl/*.idl. It subscribes to four monitoring topics of a run and writes
 * each sample it receives as a CSV row, for tests/integration/cyclone_subscriber.sh to check
 * against pam-sim's trace and summary. It shares no code with the services.
 *
 *   pam_cyclone_subscriber --rig NAME --domain N --out DIR [--iterations N] [--timeout SECONDS]
 *
 * DIR/plant_state.csv       iteration,sample,t,x1,x2,flags
 * DIR/valve_command.csv     iteration,sample,u,u_l,u_r
 * DIR/telemetry.csv         iteration,sample,t,x1,e1,s_phi,u,rho   (one row per TelemetryRow)
 * DIR/telemetry_sample.csv  iteration,sample,t,x1,e1,s_phi,u,rho   (the flat topic)
 * DIR/metrics.csv           iteration,J,constraint_ok,samples
 *
 * It stops once it has the metrics of N iterations (default 1), or after --timeout (exit 1).
 * Loopback only: Cyclone is told to use 127.0.0.1, no multicast, and to find its peers by unicast
 * on the ports of participant indices 0..31 (the same ports as the loopback profile of Fast DDS).
 * Cyclone has no DDS Security plugins in Debian: the run must have security.enabled=false.
 * Exit codes: 0 done, 1 timeout or a DDS error, 2 bad usage. */
#include <dds/dds.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "pam_plant.h"
#include "pam_telemetry.h"

#define MAX_TAKE 64

static const char* kConfig =
    "<CycloneDDS><Domain id=\"any\">"
    "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "</Domain></CycloneDDS>";

static int usage(const char* why) {
  FILE* out = why ? stderr : stdout;
  if (why) fprintf(out, "pam_cyclone_subscriber: %s\n", why);
  fprintf(out, "usage: pam_cyclone_subscriber --rig NAME --domain N --out DIR [--iterations N] [--timeout SECONDS]\n");
  return why ? 2 : 0;
}

static FILE* open_csv(const char* dir, const char* name, const char* header) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE* f = fopen(path, "w");
  if (!f) {
    fprintf(stderr, "pam_cyclone_subscriber: cannot write %s: %s\n", path, strerror(errno));
    exit(1);
  }
  fprintf(f, "%s\n", header);
  return f;
}

static dds_entity_t make_reader(dds_entity_t participant, const dds_topic_descriptor_t* desc, const char* rig,
                                const char* what) {
  char name[512];
  snprintf(name, sizeof name, "pam/%s/%s", rig, what);
  dds_entity_t topic = dds_create_topic(participant, desc, name, NULL, NULL);
  if (topic < 0) {
    fprintf(stderr, "pam_cyclone_subscriber: create_topic %s: %s\n", name, dds_strretcode(topic));
    exit(1);
  }
  /* Reliable and volatile like the services' readers; a deep history so a burst is not lost. The
   * metrics are latched (their writer is transient-local): read them transient-local too, so that a
   * subscriber that matches after an iteration ended still gets its row (a fresh clone's run finished
   * iteration 1 in 0.78 s, before this subscriber had matched, and it waited for that row in vain). */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(
      qos, strcmp(what, "controller/metrics") == 0 ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 4096);
  dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) {
    fprintf(stderr, "pam_cyclone_subscriber: create_reader %s: %s\n", name, dds_strretcode(reader));
    exit(1);
  }
  return reader;
}

static void write_row(FILE* f, uint32_t iteration, const pam_msg_TelemetryRow* r) {
  fprintf(f, "%u,%llu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", iteration, (unsigned long long)r->sample, r->t, r->x1,
          r->e1, r->s_phi, r->u, r->rho);
}

int main(int argc, char** argv) {
  const char *rig = NULL, *out = NULL;
  long domain = -1, iterations = 1;
  double timeout = 120;
  for (int i = 1; i < argc; ++i) {
    if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return usage(NULL);
    if (i + 1 >= argc) {
      char why[256];
      snprintf(why, sizeof why, "missing the value of %s", argv[i]);
      return usage(why);
    }
    const char* v = argv[++i];
    if (!strcmp(argv[i - 1], "--rig"))
      rig = v;
    else if (!strcmp(argv[i - 1], "--domain"))
      domain = strtol(v, NULL, 10);
    else if (!strcmp(argv[i - 1], "--out"))
      out = v;
    else if (!strcmp(argv[i - 1], "--iterations"))
      iterations = strtol(v, NULL, 10);
    else if (!strcmp(argv[i - 1], "--timeout"))
      timeout = strtod(v, NULL);
    else {
      char why[256];
      snprintf(why, sizeof why, "unknown option %s", argv[i - 1]);
      return usage(why);
    }
  }
  if (!rig || !out || domain < 0 || domain > 232 || iterations < 1)
    return usage("--rig, --domain (0..232) and --out are required");
  mkdir(out, 0755);

  dds_entity_t domain_handle = dds_create_domain((dds_domainid_t)domain, kConfig);
  if (domain_handle < 0) {
    fprintf(stderr, "pam_cyclone_subscriber: create_domain: %s\n", dds_strretcode(domain_handle));
    return 1;
  }
  dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "pam_cyclone_subscriber: create_participant: %s\n", dds_strretcode(participant));
    return 1;
  }
  dds_entity_t readers[5] = {
      make_reader(participant, &pam_msg_PlantState_desc, rig, "plant/state"),
      make_reader(participant, &pam_msg_ValveCommand_desc, rig, "valve/command"),
      make_reader(participant, &pam_msg_ControllerTelemetry_desc, rig, "controller/telemetry"),
      make_reader(participant, &pam_msg_TelemetrySample_desc, rig, "controller/telemetry_sample"),
      make_reader(participant, &pam_msg_IterationSummary_desc, rig, "controller/metrics"),
  };
  FILE* files[5] = {
      open_csv(out, "plant_state.csv", "iteration,sample,t,x1,x2,flags"),
      open_csv(out, "valve_command.csv", "iteration,sample,u,u_l,u_r"),
      open_csv(out, "telemetry.csv", "iteration,sample,t,x1,e1,s_phi,u,rho"),
      open_csv(out, "telemetry_sample.csv", "iteration,sample,t,x1,e1,s_phi,u,rho"),
      open_csv(out, "metrics.csv", "iteration,J,constraint_ok,samples"),
  };
  dds_entity_t waitset = dds_create_waitset(participant);
  for (int k = 0; k < 5; ++k) {
    dds_entity_t cond = dds_create_readcondition(readers[k], DDS_ANY_STATE);
    dds_waitset_attach(waitset, cond, readers[k]);
  }

  long summaries = 0;
  const dds_time_t deadline = dds_time() + (dds_time_t)(timeout * 1e9);
  while (summaries < iterations) {
    if (dds_time() > deadline) {
      fprintf(stderr, "pam_cyclone_subscriber: %ld of %ld iteration summaries within %.0f s\n", summaries, iterations,
              timeout);
      dds_delete(domain_handle);
      return 1;
    }
    dds_waitset_wait(waitset, NULL, 0, DDS_MSECS(200));
    for (int k = 0; k < 5; ++k) {
      void* samples[MAX_TAKE] = {NULL};
      dds_sample_info_t infos[MAX_TAKE];
      const int n = dds_take(readers[k], samples, infos, MAX_TAKE, MAX_TAKE);
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        if (k == 0) {
          const pam_msg_PlantState* s = samples[i];
          fprintf(files[0], "%u,%llu,%.17g,%.17g,%.17g,%u\n", s->iteration, (unsigned long long)s->sample, s->t, s->x1,
                  s->x2, s->flags);
        } else if (k == 1) {
          const pam_msg_ValveCommand* c = samples[i];
          fprintf(files[1], "%u,%llu,%.17g,%.17g,%.17g\n", c->iteration, (unsigned long long)c->sample, c->u, c->u_l,
                  c->u_r);
        } else if (k == 2) {
          const pam_msg_ControllerTelemetry* b = samples[i];
          for (uint32_t r = 0; r < b->count && r < pam_msg_TELEMETRY_ROWS; ++r)
            write_row(files[2], b->iteration, &b->rows[r]);
        } else if (k == 3) {
          const pam_msg_TelemetrySample* f = samples[i];
          fprintf(files[3], "%u,%llu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", f->iteration,
                  (unsigned long long)f->sample, f->t, f->x1, f->e1, f->s_phi, f->u, f->rho);
        } else {
          const pam_msg_IterationSummary* m = samples[i];
          fprintf(files[4], "%u,%.17g,%d,%llu\n", m->iteration, m->J, m->constraint_ok ? 1 : 0,
                  (unsigned long long)m->samples);
          ++summaries;
        }
      }
      if (n > 0) dds_return_loan(readers[k], samples, n);
    }
  }
  for (int k = 0; k < 5; ++k) fclose(files[k]);
  fprintf(stderr, "pam_cyclone_subscriber: %ld iteration summaries received\n", summaries);
  dds_delete(domain_handle);
  return 0;
}
