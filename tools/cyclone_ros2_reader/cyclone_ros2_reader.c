/* flockmap-cyclone-ros2-reader: reads one of the ROS 2 topics of `flockmap-monitor --ros2` the
   way a ROS 2 node would see it, on another vendor's DDS (Eclipse Cyclone DDS, C API): by its
   DDS name (rt/flockmap/...) and its ROS 2 wire type (pkg::msg::dds_::T_), with types compiled
   by idlc from the IDL that ros2/CMakeLists.txt makes of ros2/msg (rosidl translate,
   ros2/idl_fixup.py). It writes every sample it receives as text, every number so that it
   reads back exactly (17 significant digits; a float32 as the double it is), for the interop
   test (tests/dds/ros2_topics.sh) to compare with map.csv and trajectories.csv.

   usage: flockmap-cyclone-ros2-reader --topic map|grid_map|poses [--domain D]
          [--timeout SECONDS] [--until SECONDS] [--out FILE]
   --until: stop after the first sample whose header stamp is at least SECONDS (the monitor's
   stamps are the run's time, step * dt). Exit 0: samples were written (and, with --until, the
   last one is that late); 1: not within the timeout, or DDS or the output failed; 2: bad
   arguments. Configure Cyclone with CYCLONEDDS_URI (README, "ROS 2 tools"). */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "geometry_msgs/msg/PoseArray.h" /* idlc output, in the build tree */
#include "grid_map_msgs/msg/GridMap.h"
#include "nav_msgs/msg/OccupancyGrid.h"

static const char* const kTool = "flockmap-cyclone-ros2-reader";

static void usage(FILE* f) {
  fprintf(f,
          "usage: %s --topic map|grid_map|poses [--domain D] [--timeout SECONDS]\n"
          "       [--until SECONDS] [--out FILE]\n"
          "Reads rt/flockmap/TOPIC (ROS 2 /flockmap/TOPIC) on DDS domain D (default 0) and\n"
          "writes each sample as text to FILE (default: standard output); with --until it\n"
          "stops at the first sample stamped SECONDS or later. Waits at most SECONDS of\n"
          "--timeout (default: no limit). Cyclone DDS reads its configuration from\n"
          "CYCLONEDDS_URI.\n",
          kTool);
}

static void put_float(FILE* f, float v) {
  if (isnan(v)) {
    fputs(" nan", f);
  } else {
    fprintf(f, " %.17g", (double)v); /* exact: the float as a double, and back */
  }
}

static void put_double(FILE* f, double v) {
  if (isnan(v)) {
    fputs(" nan", f);
  } else {
    fprintf(f, " %.17g", v);
  }
}

static void put_pose(FILE* f, const geometry_msgs_msg_dds__Pose_* p) {
  put_double(f, p->position.x);
  put_double(f, p->position.y);
  put_double(f, p->position.z);
  put_double(f, p->orientation.x);
  put_double(f, p->orientation.y);
  put_double(f, p->orientation.z);
  put_double(f, p->orientation.w);
}

static void put_header(FILE* f, const char* what, const std_msgs_msg_dds__Header_* h) {
  fprintf(f, "%s %" PRId32 " %" PRIu32 " %s\n", what, h->stamp.sec, h->stamp.nanosec,
          h->frame_id ? h->frame_id : "");
}

static double stamp_seconds(const builtin_interfaces_msg_dds__Time_* t) {
  return (double)t->sec + (double)t->nanosec * 1e-9;
}

/* occupancy_grid SEC NANOSEC FRAME
   info LOAD_SEC LOAD_NANOSEC RESOLUTION WIDTH HEIGHT ORIGIN(x y z qx qy qz qw)
   data V0 V1 ... */
static double put_map(FILE* f, const nav_msgs_msg_dds__OccupancyGrid_* m) {
  put_header(f, "occupancy_grid", &m->header);
  fprintf(f, "info %" PRId32 " %" PRIu32, m->info.map_load_time.sec, m->info.map_load_time.nanosec);
  put_float(f, m->info.resolution);
  fprintf(f, " %" PRIu32 " %" PRIu32, m->info.width, m->info.height);
  put_pose(f, &m->info.origin);
  fputs("\ndata", f);
  for (uint32_t k = 0; k < m->data._length; ++k) fprintf(f, " %d", (int)m->data._buffer[k]);
  fputc('\n', f);
  return stamp_seconds(&m->header.stamp);
}

static void put_strings(FILE* f, const char* what, const dds_sequence_string* s) {
  fputs(what, f);
  for (uint32_t k = 0; k < s->_length; ++k) fprintf(f, " %s", s->_buffer[k]);
  fputc('\n', f);
}

/* grid_map SEC NANOSEC FRAME
   info RESOLUTION LENGTH_X LENGTH_Y POSE(x y z qx qy qz qw) OUTER INNER
   layers NAME...
   basic_layers NAME...
   per layer: layout DATA_OFFSET (LABEL SIZE STRIDE)...   and   data V0 V1 ... */
static double put_grid_map(FILE* f, const grid_map_msgs_msg_dds__GridMap_* m) {
  put_header(f, "grid_map", &m->header);
  fputs("info", f);
  put_double(f, m->info.resolution);
  put_double(f, m->info.length_x);
  put_double(f, m->info.length_y);
  put_pose(f, &m->info.pose);
  fprintf(f, " %u %u\n", (unsigned)m->outer_start_index, (unsigned)m->inner_start_index);
  put_strings(f, "layers", &m->layers);
  put_strings(f, "basic_layers", &m->basic_layers);
  for (uint32_t l = 0; l < m->data._length; ++l) {
    const std_msgs_msg_dds__Float32MultiArray_* a = &m->data._buffer[l];
    fprintf(f, "layout %" PRIu32, a->layout.data_offset);
    for (uint32_t d = 0; d < a->layout.dim._length; ++d) {
      const std_msgs_msg_dds__MultiArrayDimension_* dim = &a->layout.dim._buffer[d];
      fprintf(f, " %s %" PRIu32 " %" PRIu32, dim->label, dim->size, dim->stride);
    }
    fputs("\ndata", f);
    for (uint32_t k = 0; k < a->data._length; ++k) put_float(f, a->data._buffer[k]);
    fputc('\n', f);
  }
  return stamp_seconds(&m->header.stamp);
}

/* poses SEC NANOSEC FRAME N   then N lines   x y z qx qy qz qw */
static double put_poses(FILE* f, const geometry_msgs_msg_dds__PoseArray_* m) {
  fprintf(f, "poses %" PRId32 " %" PRIu32 " %s %" PRIu32 "\n", m->header.stamp.sec,
          m->header.stamp.nanosec, m->header.frame_id ? m->header.frame_id : "", m->poses._length);
  for (uint32_t k = 0; k < m->poses._length; ++k) {
    fputs("pose", f);
    put_pose(f, &m->poses._buffer[k]);
    fputc('\n', f);
  }
  return stamp_seconds(&m->header.stamp);
}

static int parse_number(const char* option, const char* text, double min, double max, double* out) {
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

int main(int argc, char** argv) {
  double domain = 0, timeout = 0, until = -1;
  const char* out_path = NULL;
  const char* which = NULL;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const int has_value = i + 1 < argc;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      usage(stdout);
      return 0;
    } else if (strcmp(a, "--topic") == 0 && has_value) {
      which = argv[++i];
      if (strcmp(which, "map") != 0 && strcmp(which, "grid_map") != 0 &&
          strcmp(which, "poses") != 0) {
        fprintf(stderr, "%s: --topic must be map, grid_map or poses, got '%s'\n", kTool, which);
        return 2;
      }
    } else if (strcmp(a, "--domain") == 0 && has_value) {
      if (parse_number("--domain", argv[++i], 0, 232, &domain) != 0) return 2;
      if (domain != floor(domain)) {
        fprintf(stderr, "%s: --domain must be a whole number, got '%s'\n", kTool, argv[i]);
        return 2;
      }
    } else if (strcmp(a, "--timeout") == 0 && has_value) {
      if (parse_number("--timeout", argv[++i], 0, 1e6, &timeout) != 0) return 2;
    } else if (strcmp(a, "--until") == 0 && has_value) {
      if (parse_number("--until", argv[++i], 0, 2e9, &until) != 0) return 2;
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
  if (which == NULL) {
    fprintf(stderr, "%s: --topic is required (map, grid_map or poses)\n", kTool);
    return 2;
  }
  const int is_map = strcmp(which, "map") == 0, is_grid = strcmp(which, "grid_map") == 0;
  const dds_topic_descriptor_t* desc = is_map    ? &nav_msgs_msg_dds__OccupancyGrid__desc
                                       : is_grid ? &grid_map_msgs_msg_dds__GridMap__desc
                                                 : &geometry_msgs_msg_dds__PoseArray__desc;
  char topic_name[64];
  snprintf(topic_name, sizeof topic_name, "rt/flockmap/%s", which);

  FILE* f = out_path ? fopen(out_path, "w") : stdout;
  if (f == NULL) {
    fprintf(stderr, "%s: %s: cannot open for writing: %s\n", kTool, out_path, strerror(errno));
    return 1;
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr,
            "%s: cannot create a Cyclone DDS participant on domain %d: %s (check "
            "CYCLONEDDS_URI, see the README)\n",
            kTool, (int)domain, dds_strretcode(participant));
    return 1;
  }
  dds_qos_t* qos = dds_create_qos();
  /* The maps: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1, as the monitor writes them (a reader
     that starts late gets the latest map). The poses: RELIABLE, VOLATILE, and everything the
     writer sends (KEEP_ALL here; the writer keeps the last 10). */
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  if (is_map || is_grid) {
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  } else {
    dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  }
  const dds_entity_t topic = dds_create_topic(participant, desc, topic_name, NULL, NULL);
  const dds_entity_t reader = topic < 0 ? topic : dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  const dds_entity_t waitset = dds_create_waitset(participant);
  const dds_entity_t readable =
      reader < 0 ? reader : dds_create_readcondition(reader, DDS_ANY_STATE);
  if (reader < 0 || waitset < 0 || readable < 0 || dds_waitset_attach(waitset, readable, 0) < 0) {
    fprintf(stderr, "%s: cannot create the reader of %s: %s\n", kTool, topic_name,
            dds_strretcode(reader < 0     ? reader
                           : readable < 0 ? readable
                                          : waitset));
    dds_delete(participant);
    return 1;
  }

  const dds_time_t deadline =
      timeout > 0 ? dds_time() + (dds_duration_t)(timeout * 1e9) : DDS_NEVER;
  long received = 0;
  double last = -1;
  int rc = 1, done = 0;
  while (!done) {
    const dds_return_t woke = dds_waitset_wait_until(waitset, NULL, 0, deadline);
    if (woke < 0) {
      fprintf(stderr, "%s: waiting for %s failed: %s\n", kTool, topic_name, dds_strretcode(woke));
      break;
    }
    if (woke == 0) {
      fprintf(stderr, "%s: %s: %ld samples within %g s, the last stamped %.9f", kTool, topic_name,
              received, timeout, last);
      if (until >= 0) fprintf(stderr, " (waited for one stamped %.9f)", until);
      fputc('\n', stderr);
      if (until < 0 && received > 0) rc = 0;
      break;
    }
    void* samples[8] = {NULL};
    dds_sample_info_t infos[8];
    const dds_return_t n = dds_take(reader, samples, infos, 8, 8);
    if (n < 0) {
      fprintf(stderr, "%s: taking from %s failed: %s\n", kTool, topic_name, dds_strretcode(n));
      break;
    }
    for (int i = 0; i < n && !done; ++i) {
      if (!infos[i].valid_data) continue;
      ++received;
      last = is_map    ? put_map(f, samples[i])
             : is_grid ? put_grid_map(f, samples[i])
                       : put_poses(f, samples[i]);
      if (until >= 0 && last >= until - 1e-6) {
        done = 1;
        rc = 0;
      }
    }
    if (n > 0) dds_return_loan(reader, samples, n);
  }
  dds_delete(participant);
  if ((out_path ? fclose(f) : fflush(f)) != 0) {
    fprintf(stderr, "%s: %s: write failed\n", kTool, out_path ? out_path : "standard output");
    return 1;
  }
  if (rc == 0) {
    fprintf(stderr, "%s: %s: %ld samples, the last stamped %.9f\n", kTool, topic_name, received,
            last);
  }
  return rc;
}
