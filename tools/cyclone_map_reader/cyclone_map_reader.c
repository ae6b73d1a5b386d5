/* flockmap-cyclone-map-reader: an external tool on another vendor's DDS (Eclipse Cyclone DDS,
   C API), written only against idl/flockmap.idl (compiled by Cyclone's idlc) and the QoS the
   README documents for flockmap/map. It waits for the swarm's final map (step = steps - 1)
   and writes it as CSV, x,y,estimate,confidence, with the same text for every number as the
   monitor's map.csv (shortest.h). Configure Cyclone with CYCLONEDDS_URI (README, "Reading the
   map with Cyclone DDS"); to read a swarm run with --secure, add a certificate to it: the
   <Security> section that cyclonedds-security.sh writes for a tool's certificate.

   usage: flockmap-cyclone-map-reader [--domain D] [--timeout SECONDS] [--out FILE] [--any]
                                      [--rejoin SECONDS]
   Exit 0: a map was written; 1: none within the timeout, or DDS or the output failed;
   2: bad arguments. */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "flockmap.h" /* idlc output, in the build tree */
#include "shortest.h"

static const char* const kTool = "flockmap-cyclone-map-reader";
static const char* const kTopic = "flockmap/map";
static const char* const kSecurePartition = "flockmap-monitor";

static void usage(FILE* f) {
  fprintf(f,
          "usage: %s [--domain D] [--timeout SECONDS] [--out FILE] [--any] [--rejoin SECONDS]\n"
          "Reads the topic %s of a flockmap swarm on DDS domain D (default 0) and writes\n"
          "its final map (step = steps - 1) as CSV x,y,estimate,confidence to FILE (default:\n"
          "standard output); with --any the first map it receives. Waits at most SECONDS\n"
          "(default: no limit). Until it has a map, it joins again with a new participant\n"
          "every --rejoin SECONDS (default 15; 0: never): a stalled security handshake is\n"
          "not retried otherwise. Cyclone DDS reads its configuration from CYCLONEDDS_URI;\n"
          "for a swarm run with --secure it holds a tool certificate (cyclonedds-security.sh).\n",
          kTool, kTopic);
}

/* Why the map breaks a rule of the IDL, or NULL. `why` holds the text. */
static const char* check_map(const flockmap_wire_GlobalMap* m, char* why, size_t size) {
  if (m->version != flockmap_wire_PROTOCOL_VERSION) {
    snprintf(why, size, "protocol version %" PRIu32 ", this tool reads version %d", m->version,
             flockmap_wire_PROTOCOL_VERSION);
  } else if (m->steps < 1 || m->step < 0 || m->step >= m->steps) {
    snprintf(why, size, "step %" PRId64 " is not within 0 .. steps - 1 (steps %" PRId64 ")",
             m->step, m->steps);
  } else if (m->nx < 1 || m->ny < 1 || (int64_t)m->nx * m->ny > 100000000) {
    snprintf(why, size, "grid of %" PRId32 " x %" PRId32 " cells", m->nx, m->ny);
  } else if (m->estimate._length != (uint32_t)((int64_t)m->nx * m->ny) ||
             m->confidence._length != m->estimate._length) {
    snprintf(why, size,
             "%" PRIu32 " estimates and %" PRIu32 " confidences for %" PRId32 " x %" PRId32
             " cells",
             m->estimate._length, m->confidence._length, m->nx, m->ny);
  } else if (!isfinite(m->x_min) || !isfinite(m->y_min) || !isfinite(m->spacing) ||
             !(m->spacing > 0)) {
    snprintf(why, size, "grid origin (%g, %g) or spacing %g", m->x_min, m->y_min, m->spacing);
  } else {
    for (uint32_t k = 0; k < m->estimate._length; ++k) {
      const double e = m->estimate._buffer[k], c = m->confidence._buffer[k];
      if (isnan(e) ? c != 0 : !isfinite(e) || !isfinite(c)) {
        snprintf(why, size, "cell %" PRIu32 ": estimate %g with confidence %g", k, e, c);
        return why;
      }
    }
    return NULL;
  }
  return why;
}

/* The map as CSV; confidence "nan" where the estimate is unknown, as in map.csv. */
static int write_csv(const flockmap_wire_GlobalMap* m, FILE* f) {
  char a[FLOCKMAP_NUMBER_CHARS], b[FLOCKMAP_NUMBER_CHARS], c[FLOCKMAP_NUMBER_CHARS],
      d[FLOCKMAP_NUMBER_CHARS];
  fputs("x,y,estimate,confidence\n", f);
  for (int32_t iy = 0; iy < m->ny; ++iy) {
    for (int32_t ix = 0; ix < m->nx; ++ix) {
      const size_t k = (size_t)iy * (size_t)m->nx + (size_t)ix;
      const double e = m->estimate._buffer[k];
      /* The cell centre as the IDL defines it (and the monitor computes it). */
      fprintf(f, "%s,%s,%s,%s\n", flockmap_format_double(m->x_min + ix * m->spacing, a),
              flockmap_format_double(m->y_min + iy * m->spacing, b),
              flockmap_format_double(e, c),
              flockmap_format_double(isnan(e) ? NAN : m->confidence._buffer[k], d));
    }
  }
  return ferror(f) ? -1 : 0;
}

static int parse_number(const char* option, const char* text, double min, double max,
                        double* out) {
  char* end = NULL;
  errno = 0;
  const double v = strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !(v >= min && v <= max)) {
    fprintf(stderr, "%s: %s must be a number from %g to %g, got '%s'\n", kTool, option, min, max,
            text);
    return -1;
  }
  *out = v;
  return 0;
}

struct endpoint {
  dds_entity_t participant, reader, waitset;
};

/* A participant on `domain` with the reader of the map, and a waitset on it; 0, or -1 with a
   message. The reader's QoS is the monitor's writer's: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1,
   in the default partition, or, in a swarm run with --secure, in partition flockmap-monitor
   (where only the monitor's certificate may write the map). The reader is in both, so that the
   same tool reads either swarm, secure when CYCLONEDDS_URI gives it a certificate
   (cyclonedds-security.sh). A reader that starts late gets the latest map at once.

   Why a new participant (main's --rejoin): beside a secure swarm that was starting, the
   handshake with the monitor stalled in 2 of 8 tries: Cyclone DDS 0.10 had sent its final
   handshake message and dropped the handshake, the monitor (Fast DDS 2.9) kept sending its
   reply, and Cyclone ignored each ("handshake not found"), so it never matched. A new
   participant is a new handshake. */
static int join(dds_domainid_t domain, struct endpoint* e) {
  e->participant = dds_create_participant(domain, NULL, NULL);
  if (e->participant < 0) {
    fprintf(stderr,
            "%s: cannot create a Cyclone DDS participant on domain %d: %s (check CYCLONEDDS_URI "
            "and Cyclone's messages above; beside a swarm, use "
            "<ParticipantIndex>none</ParticipantIndex> or a higher <MaxAutoParticipantIndex>; "
            "with <Security>, its certificate, key, permissions and plugins, see the README)\n",
            kTool, (int)domain, dds_strretcode(e->participant));
    return -1;
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const char* partitions[] = {"", kSecurePartition};
  dds_qset_partition(qos, 2, partitions);
  const dds_entity_t topic =
      dds_create_topic(e->participant, &flockmap_wire_GlobalMap_desc, kTopic, NULL, NULL);
  e->reader = topic < 0 ? topic : dds_create_reader(e->participant, topic, qos, NULL);
  dds_delete_qos(qos);
  e->waitset = dds_create_waitset(e->participant);
  const dds_entity_t readable =
      e->reader < 0 ? e->reader : dds_create_readcondition(e->reader, DDS_ANY_STATE);
  if (e->reader < 0 || e->waitset < 0 || readable < 0 ||
      dds_waitset_attach(e->waitset, readable, 0) < 0) {
    fprintf(stderr, "%s: cannot create the reader of %s: %s\n", kTool, kTopic,
            dds_strretcode(e->reader < 0 ? e->reader : readable < 0 ? readable : e->waitset));
    dds_delete(e->participant);
    return -1;
  }
  return 0;
}

int main(int argc, char** argv) {
  double domain = 0, timeout = 0, rejoin = 15;
  const char* out_path = NULL;
  int any = 0;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const int has_value = i + 1 < argc;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage(stdout);
      return 0;
    } else if (strcmp(a, "--any") == 0) {
      any = 1;
    } else if (strcmp(a, "--domain") == 0 && has_value) {
      if (parse_number("--domain", argv[++i], 0, 232, &domain) != 0) return 2;
      if (domain != floor(domain)) {
        fprintf(stderr, "%s: --domain must be a whole number, got '%s'\n", kTool, argv[i]);
        return 2;
      }
    } else if (strcmp(a, "--timeout") == 0 && has_value) {
      if (parse_number("--timeout", argv[++i], 0, 1e6, &timeout) != 0) return 2;
    } else if (strcmp(a, "--rejoin") == 0 && has_value) {
      if (parse_number("--rejoin", argv[++i], 0, 1e6, &rejoin) != 0) return 2;
    } else if (strcmp(a, "--out") == 0 && has_value) {
      out_path = argv[++i];
    } else {
      fprintf(stderr, "%s: %s '%s'\n", kTool,
              strncmp(a, "--", 2) == 0 && !has_value ? "missing value after" : "unknown argument",
              a);
      usage(stderr);
      return 2;
    }
  }

  const dds_time_t deadline =
      timeout > 0 ? dds_time() + (dds_duration_t)(timeout * 1e9) : DDS_NEVER;
  struct endpoint e;
  if (join((dds_domainid_t)domain, &e) != 0) return 1;
  int rc = 1;
  /* Until the first map: a new participant every `rejoin` seconds (see join). */
  dds_time_t rejoin_at = rejoin > 0 ? dds_time() + (dds_duration_t)(rejoin * 1e9) : DDS_NEVER;
  int joins = 1;
  long refused = 0, received = 0;
  int done = 0;
  while (!done) {
    const dds_time_t until = received == 0 && rejoin_at < deadline ? rejoin_at : deadline;
    const dds_return_t woke = dds_waitset_wait_until(e.waitset, NULL, 0, until);
    if (woke < 0) {
      fprintf(stderr, "%s: waiting for %s failed: %s\n", kTool, kTopic, dds_strretcode(woke));
      break;
    }
    if (woke == 0 && until != deadline) {
      fprintf(stderr,
              "%s: no map within %g s: joining again with a new participant (%d so far)\n",
              kTool, rejoin, joins);
      dds_delete(e.participant);
      if (join((dds_domainid_t)domain, &e) != 0) return 1;
      ++joins;
      rejoin_at = dds_time() + (dds_duration_t)(rejoin * 1e9);
      continue;
    }
    if (woke == 0) {
      fprintf(stderr, "%s: no %smap on %s within %g s (%ld maps received, %ld refused)%s\n",
              kTool, any ? "" : "final ", kTopic, timeout, received, refused,
              received > 0 ? ""
                           : ": no swarm on this domain, or a swarm run with --secure that did "
                             "not let this participant in (it needs the <Security> of a tool "
                             "certificate of that swarm's CA in CYCLONEDDS_URI)");
      break;
    }
    void* samples[4] = {NULL};
    dds_sample_info_t infos[4];
    const dds_return_t n = dds_take(e.reader, samples, infos, 4, 4);
    if (n < 0) {
      fprintf(stderr, "%s: taking from %s failed: %s\n", kTool, kTopic, dds_strretcode(n));
      break;
    }
    for (int i = 0; i < n && !done; ++i) {
      if (!infos[i].valid_data) continue;
      const flockmap_wire_GlobalMap* m = samples[i];
      ++received;
      char why[160];
      if (check_map(m, why, sizeof why) != NULL) {
        if (++refused <= 3) fprintf(stderr, "%s: refused a map: %s\n", kTool, why);
        continue;
      }
      if (!any && m->step != m->steps - 1) continue;
      FILE* f = out_path ? fopen(out_path, "w") : stdout;
      if (f == NULL) {
        fprintf(stderr, "%s: %s: cannot open for writing: %s\n", kTool, out_path,
                strerror(errno));
        done = 1;
        break;
      }
      const int failed = write_csv(m, f) != 0 || (out_path ? fclose(f) : fflush(f)) != 0;
      done = 1;
      if (failed) {
        fprintf(stderr, "%s: %s: write failed\n", kTool, out_path ? out_path : "standard output");
        break;
      }
      uint32_t known = 0;
      for (uint32_t k = 0; k < m->estimate._length; ++k) known += !isnan(m->estimate._buffer[k]);
      fprintf(stderr,
              "%s: map of step %" PRId64 " (steps %" PRId64 "), %" PRId32 " x %" PRId32
              " cells, %" PRIu32 " known, coverage %.6f\n",
              kTool, m->step, m->steps, m->nx, m->ny, known, m->coverage);
      rc = 0;
    }
    if (n > 0) dds_return_loan(e.reader, samples, n);
  }
  dds_delete(e.participant);
  return rc;
}
