/* A subscriber that knows only ROS 2's definitions, as a ROS 2 node on rmw_cyclonedds does:
 * sensor_msgs/msg/JointState from the hand-written sensor_msgs_joint_state.idl, tasc_msgs/msg/State,
 * Command and CommandReply from the IDL msg_idl.py writes from the .msg files of bindings/ros2/tasc_msgs;
 * all @final, compiled
 * with idlc -t (no type information: the types match by name, as rmw_cyclonedds' do), plain CDR
 * (the reader accepts XCDR1 only, as rmw_cyclonedds' readers). The participant is created with
 * Cyclone's default configuration, i.e. whatever CYCLONEDDS_URI says, like a ROS 2 node's.
 *
 * usage: tasc-ros2-subscriber --type joint_state|state --topic rt/<ns>/joint_states
 *          --qos default|sensor_data [--domain N] [--count N] [--timeout S] [--never-take]
 *   default:     reliable, volatile, keep last 10 (rclcpp's default, create_subscription(.., 10, ..))
 *   sensor_data: best effort, volatile, keep last 5 (rclcpp::SensorDataQoS)
 * Prints "matched: writer type T, reliable|best effort, volatile|transient local" once a writer
 * matched, then takes samples until --count valid ones (checking each) or --timeout, and prints
 * "received N ..." with what it saw; exit 0 when N == count and every sample was consistent.
 * --never-take: after the match, never take (a reader that holds its history; SIGSTOP it to
 * have one that never acknowledges either) until --timeout, then report how many it holds.
 *
 *        tasc-ros2-subscriber command --prefix rt/<ns> [--domain N] --client S --id N [--mode N]
 *          [--set FIELD NAME=VALUE ...] [--timeout S]
 *   What `ros2 topic pub --once -w 1 /<ns>/command tasc_msgs/msg/Command "{...}"` does, with the
 *   types of Command.msg: waits for the command reader (and for the reply writer, as a
 *   `ros2 topic echo /<ns>/command_reply` started before), publishes one Command (reliable,
 *   volatile, keep last 10), prints the CommandReply with its id: "reply: client C, id N, accepted
 *   true|false, reason '...', applied_cycle N". FIELD: references, reference_rates, gains, weights,
 *   parameters. Exit 0 when the reply came, 1 when none did. */
#include <dds/dds.h>

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ros2_tasc_msgs_from_msg.h"
#include "sensor_msgs_joint_state.h"

#define MAX_SAMPLES 16

static int parse_long(const char* opt, const char* text, long lo, long hi, long* out) {
  char* end = NULL;
  const long v = strtol(text, &end, 10);
  if (!*text || *end || v < lo || v > hi) {
    fprintf(stderr, "tasc-ros2-subscriber: %s: '%s' is not an integer in %ld..%ld\n", opt, text, lo, hi);
    return 0;
  }
  *out = v;
  return 1;
}

static int parse_double(const char* opt, const char* text, double* out) {
  char* end = NULL;
  const double v = strtod(text, &end);
  if (!*text || *end || isnan(v)) {
    fprintf(stderr, "tasc-ros2-subscriber: %s: '%s' is not a number\n", opt, text);
    return 0;
  }
  *out = v;
  return 1;
}

/* The value of the option argv[*i] (*i moves on to it), or NULL after saying it is missing. */
static const char* value_of(int argc, char** argv, int* i) {
  if (*i + 1 >= argc) {
    fprintf(stderr, "tasc-ros2-subscriber: %s needs a value\n", argv[*i]);
    return NULL;
  }
  return argv[++*i];
}

static int fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "tasc-ros2-subscriber: %s: %s\n", what, dds_strretcode(rc));
  return 2;
}

typedef struct {
  long received, bad, gaps;
  unsigned long long first_cycle, last_cycle;
  unsigned positions, names;
  char first_name[64], last_name[64];
  double first_position;
  int stamp_ok;
  unsigned q, f_hat, y;
  int mode;
} Seen;

static int check_joint_state(const sensor_msgs_msg_dds__JointState_* j, Seen* s) {
  if (j->name._length == 0 || j->position._length != j->name._length) return 0;
  if (j->velocity._length != 0 && j->velocity._length != j->name._length) return 0;
  if (j->effort._length != 0 && j->effort._length != j->name._length) return 0;
  for (uint32_t i = 0; i < j->position._length; ++i)
    if (!isfinite(j->position._buffer[i])) return 0;
  if (j->header.stamp.nanosec >= 1000000000u) return 0;
  if (s->received == 0) {
    s->names = j->name._length;
    snprintf(s->first_name, sizeof s->first_name, "%s", j->name._buffer[0]);
    snprintf(s->last_name, sizeof s->last_name, "%s", j->name._buffer[j->name._length - 1]);
    s->first_position = j->position._buffer[0];
    s->stamp_ok = j->header.stamp.sec > 1600000000; /* wall clock, as ROS 2 stamps */
  } else if (j->name._length != s->names) {
    return 0;
  }
  s->positions = j->position._length;
  return 1;
}

static int check_state(const tasc_msgs_msg_dds__State_* m, Seen* s) {
  if (m->q._length == 0 || m->y._length != m->y_d._length || m->valid._length != m->y._length) return 0;
  if (m->z._length != m->z_valid._length || m->z_age._length != m->z._length) return 0;
  if (m->mode < 1 || m->mode > 3) return 0; /* State.MODE_RUN .. MODE_STOP */
  if (s->received > 0) {
    if (m->cycle <= s->last_cycle) return 0; /* reordered or repeated */
    s->gaps += (long)(m->cycle - s->last_cycle - 1);
  } else {
    s->first_cycle = m->cycle;
    s->q = m->q._length;
    s->f_hat = m->f_hat._length;
    s->y = m->y._length;
  }
  s->last_cycle = m->cycle;
  s->mode = m->mode;
  return 1;
}

static void ros2_default_qos(dds_qos_t* q) { /* rclcpp's default: reliable, volatile, keep last 10 */
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
}

#define MAX_CHANGES 64

static int send_command(int argc, char** argv) {
  const char *prefix = NULL, *client = "";
  long domain = 0, id = 0, mode = 0;
  double timeout = 20;
  /* one array per Command field; the names point into argv */
  static const char* const fields[5] = {"references", "reference_rates", "gains", "weights", "parameters"};
  tasc_msgs_msg_dds__NamedValue_ values[5][MAX_CHANGES];
  uint32_t counts[5] = {0};
  for (int i = 2; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = value_of(argc, argv, &i);
    if (!v) return 2;
    if (!strcmp(a, "--prefix"))
      prefix = v;
    else if (!strcmp(a, "--client"))
      client = v;
    else if (!strcmp(a, "--domain")) {
      if (!parse_long(a, v, 0, 232, &domain)) return 2;
    } else if (!strcmp(a, "--id")) {
      if (!parse_long(a, v, 0, LONG_MAX, &id)) return 2;
    } else if (!strcmp(a, "--mode")) {
      if (!parse_long(a, v, 0, 255, &mode)) return 2;
    } else if (!strcmp(a, "--timeout")) {
      if (!parse_double(a, v, &timeout)) return 2;
      if (!(timeout > 0 && timeout <= 600)) {
        fprintf(stderr, "tasc-ros2-subscriber: --timeout: %g is not in (0, 600] s\n", timeout);
        return 2;
      }
    } else if (!strcmp(a, "--set")) {
      char* nv = i + 1 < argc ? argv[++i] : NULL;
      int f = 0;
      while (f < 5 && strcmp(fields[f], v)) ++f;
      char* eq = nv ? strchr(nv, '=') : NULL;
      if (f == 5 || !eq || eq == nv || counts[f] == MAX_CHANGES) {
        fprintf(stderr,
                "tasc-ros2-subscriber: --set FIELD NAME=VALUE (FIELD one of references, reference_rates, "
                "gains, weights, parameters; at most %d each), not '%s %s'\n",
                MAX_CHANGES, v, nv ? nv : "");
        return 2;
      }
      *eq = 0;
      values[f][counts[f]].name = nv;
      if (!parse_double("--set", eq + 1, &values[f][counts[f]].value)) return 2;
      ++counts[f];
    } else {
      fprintf(stderr, "tasc-ros2-subscriber: unknown option '%s'\n", a);
      return 2;
    }
  }
  if (!prefix) {
    fprintf(stderr, "tasc-ros2-subscriber: command needs --prefix rt/<ns>\n");
    return 2;
  }
  char command_topic[256], reply_topic[256];
  snprintf(command_topic, sizeof command_topic, "%s/command", prefix);
  snprintf(reply_topic, sizeof reply_topic, "%s/command_reply", prefix);
  dds_qos_t* q = dds_create_qos();
  ros2_default_qos(q);
  const dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (pp < 0) return fail("dds_create_participant (CYCLONEDDS_URI?)", pp);
  const dds_entity_t ct = dds_create_topic(pp, &tasc_msgs_msg_dds__Command__desc, command_topic, NULL, NULL);
  const dds_entity_t rt =
      dds_create_topic(pp, &tasc_msgs_msg_dds__CommandReply__desc, reply_topic, NULL, NULL);
  if (ct < 0 || rt < 0) return fail("dds_create_topic", ct < 0 ? ct : rt);
  const dds_entity_t wr = dds_create_writer(pp, ct, q, NULL);
  const dds_entity_t rd = dds_create_reader(pp, rt, q, NULL);
  dds_delete_qos(q);
  if (wr < 0 || rd < 0) return fail("dds_create_writer / reader", wr < 0 ? wr : rd);
  const dds_time_t until = dds_time() + (dds_time_t)(timeout * 1e9);
  for (;;) { /* -w 1: until tasc's command reader and its reply writer are there */
    dds_publication_matched_status_t pm;
    dds_subscription_matched_status_t sm;
    dds_get_publication_matched_status(wr, &pm);
    dds_get_subscription_matched_status(rd, &sm);
    if (pm.current_count > 0 && sm.current_count > 0) break;
    if (dds_time() > until) {
      fprintf(stderr,
              "tasc-ros2-subscriber: no command reader on %s within %g s (tasc run --dds-commands?)\n",
              command_topic, timeout);
      dds_delete(pp);
      return 1;
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  tasc_msgs_msg_dds__Command_ c;
  memset(&c, 0, sizeof c);
  c.client = (char*)client;
  c.id = (uint64_t)id;
  c.mode = (uint8_t)mode;
  dds_sequence_tasc_msgs_msg_dds__NamedValue_* seqs[5] = {&c.references, &c.reference_rates, &c.gains,
                                                          &c.weights, &c.parameters};
  for (int f = 0; f < 5; ++f) {
    seqs[f]->_buffer = values[f];
    seqs[f]->_length = seqs[f]->_maximum = counts[f];
    seqs[f]->_release = false;
  }
  const dds_return_t w = dds_write(wr, &c);
  if (w < 0) return fail("dds_write", w);
  void* samples[MAX_SAMPLES] = {0};
  dds_sample_info_t infos[MAX_SAMPLES];
  int replied = 0;
  while (!replied && dds_time() < until) {
    const dds_return_t n = dds_take(rd, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    if (n < 0) return fail("dds_take", n);
    for (int i = 0; i < n; ++i) {
      const tasc_msgs_msg_dds__CommandReply_* r = samples[i];
      if (!infos[i].valid_data || r->id != (uint64_t)id || strcmp(r->client ? r->client : "", client))
        continue;
      printf("reply: client %s, id %llu, accepted %s, reason '%s', applied_cycle %llu\n", r->client,
             (unsigned long long)r->id, r->accepted ? "true" : "false", r->reason ? r->reason : "",
             (unsigned long long)r->applied_cycle);
      replied = 1;
    }
    if (n > 0) dds_return_loan(rd, samples, n);
    if (!replied) dds_sleepfor(DDS_MSECS(10));
  }
  if (!replied) fprintf(stderr, "tasc-ros2-subscriber: no reply to id %ld within %g s\n", id, timeout);
  dds_delete(pp);
  return replied ? 0 : 1;
}

int main(int argc, char** argv) {
  if (argc > 1 && !strcmp(argv[1], "command")) return send_command(argc, argv);
  const char *type = NULL, *topic = NULL, *qos_name = "default";
  long count = 100, domain = 0;
  double timeout = 20;
  int never_take = 0;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (!strcmp(a, "--never-take")) {
      never_take = 1;
      continue;
    }
    const char* v = value_of(argc, argv, &i);
    if (!v) return 2;
    if (!strcmp(a, "--type"))
      type = v;
    else if (!strcmp(a, "--topic"))
      topic = v;
    else if (!strcmp(a, "--qos"))
      qos_name = v;
    else if (!strcmp(a, "--domain")) {
      if (!parse_long(a, v, 0, 232, &domain)) return 2;
    } else if (!strcmp(a, "--count")) {
      if (!parse_long(a, v, 1, 1000000, &count)) return 2;
    } else if (!strcmp(a, "--timeout")) {
      if (!parse_double(a, v, &timeout)) return 2;
    } else {
      fprintf(stderr, "tasc-ros2-subscriber: unknown option '%s'\n", a);
      return 2;
    }
  }
  const int joint = type && !strcmp(type, "joint_state");
  if (!type || (!joint && strcmp(type, "state")) || !topic) {
    fprintf(stderr, "tasc-ros2-subscriber: --type joint_state|state and --topic are needed\n");
    return 2;
  }
  if (!(timeout > 0 && timeout <= 600)) {
    fprintf(stderr, "tasc-ros2-subscriber: --timeout: %g is not in (0, 600] s\n", timeout);
    return 2;
  }
  dds_qos_t* q = dds_create_qos();
  ros2_default_qos(q);
  if (!strcmp(qos_name, "sensor_data")) { /* rclcpp::SensorDataQoS: best effort, keep last 5 */
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 5);
  } else if (strcmp(qos_name, "default")) {
    fprintf(stderr, "tasc-ros2-subscriber: --qos default|sensor_data, not '%s'\n", qos_name);
    return 2;
  }

  const dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (pp < 0) return fail("dds_create_participant (CYCLONEDDS_URI?)", pp);
  const dds_topic_descriptor_t* desc =
      joint ? &sensor_msgs_msg_dds__JointState__desc : &tasc_msgs_msg_dds__State__desc;
  const dds_entity_t tp = dds_create_topic(pp, desc, topic, NULL, NULL);
  if (tp < 0) return fail("dds_create_topic", tp);
  const dds_entity_t rd = dds_create_reader(pp, tp, q, NULL);
  if (rd < 0) return fail("dds_create_reader", rd);
  dds_delete_qos(q);
  dds_set_status_mask(rd, DDS_DATA_AVAILABLE_STATUS);
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, rd, 0);

  const dds_time_t until = dds_time() + (dds_time_t)(timeout * 1e9);
  int matched = 0;
  Seen seen;
  memset(&seen, 0, sizeof seen);
  void* samples[MAX_SAMPLES] = {0};
  dds_sample_info_t infos[MAX_SAMPLES];
  while (dds_time() < until && seen.received < count) {
    if (!matched) {
      dds_subscription_matched_status_t st;
      dds_get_subscription_matched_status(rd, &st);
      if (st.current_count > 0) {
        matched = 1;
        dds_instance_handle_t wr[1];
        const dds_return_t n = dds_get_matched_publications(rd, wr, 1);
        dds_builtintopic_endpoint_t* e = n > 0 ? dds_get_matched_publication_data(rd, wr[0]) : NULL;
        dds_reliability_kind_t rel = DDS_RELIABILITY_BEST_EFFORT;
        dds_duration_t block = 0;
        dds_durability_kind_t dur = DDS_DURABILITY_VOLATILE;
        if (e && e->qos) {
          dds_qget_reliability(e->qos, &rel, &block);
          dds_qget_durability(e->qos, &dur);
        }
        printf("matched: writer type %s, %s, %s\n", e ? e->type_name : "?",
               rel == DDS_RELIABILITY_RELIABLE ? "reliable" : "best effort",
               dur == DDS_DURABILITY_VOLATILE ? "volatile" : "transient local");
        fflush(stdout);
        if (e) dds_builtintopic_free_endpoint(e);
      }
    }
    if (never_take) {
      if (matched)
        dds_sleepfor(DDS_MSECS(50));
      else
        dds_sleepfor(DDS_MSECS(10));
      continue;
    }
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(50));
    const dds_return_t n = dds_take(rd, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    if (n < 0) return fail("dds_take", n);
    for (int i = 0; i < n && seen.received < count; ++i) {
      if (!infos[i].valid_data) continue;
      const int ok = joint ? check_joint_state(samples[i], &seen) : check_state(samples[i], &seen);
      if (ok)
        ++seen.received;
      else
        ++seen.bad;
    }
    if (n > 0) dds_return_loan(rd, samples, n);
  }
  int rc = 0;
  if (never_take) {
    /* What it holds: at most its history depth, whatever the writer sent. */
    const dds_return_t n = dds_read(rd, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    printf("held: %d samples unread (never taken), matched %d\n", n < 0 ? -1 : (int)n, matched);
    if (n > 0) dds_return_loan(rd, samples, n);
    rc = matched && n > 0 ? 0 : 1;
  } else if (joint) {
    printf(
        "received %ld joint_states on %s (%s QoS), %ld inconsistent: %u names '%s' .. '%s', %u positions, "
        "first position %.6g, header stamp %s\n",
        seen.received, topic, qos_name, seen.bad, seen.names, seen.first_name, seen.last_name, seen.positions,
        seen.first_position, seen.stamp_ok ? "wall clock" : "NOT wall clock");
    rc = seen.received == count && seen.bad == 0 && seen.stamp_ok ? 0 : 1;
  } else {
    printf(
        "received %ld states on %s (%s QoS), %ld inconsistent: cycles %llu .. %llu, %ld missing between, "
        "q %u, y %u, f_hat %u, mode %d\n",
        seen.received, topic, qos_name, seen.bad, seen.first_cycle, seen.last_cycle, seen.gaps, seen.q,
        seen.y, seen.f_hat, seen.mode);
    rc = seen.received == count && seen.bad == 0 ? 0 : 1;
  }
  if (!matched)
    fprintf(stderr, "tasc-ros2-subscriber: no writer matched on %s within %g s\n", topic, timeout);
  dds_delete(pp);
  return rc;
}
