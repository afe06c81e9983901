#include <tasc/dds/bridge.hpp>
#include <tasc/dds/endpoint.hpp>
#include <tasc/loop/version.hpp>
#include <tasc/realtime/rt_setup.hpp>
#include <tasc/task_kernel.hpp>

#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <map>
#include <mutex>
#include <vector>

#include "tasc_msgs.h"

namespace tasc::dds {

namespace {

using loop::kMaxTelemetrySize;
/// Commands validated and on their way into the loop at most (the command ring and the ring
/// of acknowledgements have this capacity); one more is rejected as "queue full".
constexpr std::size_t kCommandQueue = 16;

/// A sequence over caller-owned storage (the sample never frees it).
template <class Seq, class T>
void view(Seq& seq, T* data, std::size_t n) {
  seq._buffer = data;
  seq._length = seq._maximum = static_cast<std::uint32_t>(n);
  seq._release = false;
}

/// char* pointers to the strings of `names` (they must outlive the sample).
std::vector<char*> c_strings(const std::vector<std::string>& names) {
  std::vector<char*> p;
  for (const auto& n : names) p.push_back(const_cast<char*>(n.c_str()));
  return p;
}

NamedValues named(const dds_sequence_tasc_msgs_msg_dds__NamedValue_& seq) {
  NamedValues v;
  for (std::uint32_t i = 0; i < seq._length; ++i)
    v.emplace_back(seq._buffer[i].name ? seq._buffer[i].name : "", seq._buffer[i].value);
  return v;
}

}  // namespace

struct DdsBridge::Impl {
  explicit Impl(const BridgeSettings& s)
      : settings(s),
        participant(s.network),
        ring(s.ring_capacity),
        state_writer(participant, tasc_msgs_msg_dds__State__desc, topic_name(s.network, "state"),
                     TopicQos::state),
        joint_writer(participant, sensor_msgs_msg_dds__JointState__desc,
                     topic_name(s.network, "joint_states"), TopicQos::state),
        diag_writer(participant, tasc_msgs_msg_dds__Diagnostics__desc, topic_name(s.network, "diagnostics"),
                    TopicQos::diagnostics) {
    if (s.commands) {
      command_ring = std::make_unique<realtime::SpscRing<loop::LoopCommand>>(kCommandQueue);
      applied_ring = std::make_unique<realtime::SpscRing<loop::LoopCommandApplied>>(kCommandQueue);
      command_reader = std::make_unique<Reader<tasc_msgs_msg_dds__Command_>>(
          participant, tasc_msgs_msg_dds__Command__desc, topic_name(s.network, "command"), TopicQos::command);
      reply_writer = std::make_unique<Writer<tasc_msgs_msg_dds__CommandReply_>>(
          participant, tasc_msgs_msg_dds__CommandReply__desc, topic_name(s.network, "command_reply"),
          TopicQos::command);
    }
  }

  BridgeSettings settings;
  Participant participant;
  realtime::SpscRing<loop::LoopState> ring;
  Writer<tasc_msgs_msg_dds__State_> state_writer;
  Writer<sensor_msgs_msg_dds__JointState_> joint_writer;
  Writer<tasc_msgs_msg_dds__Diagnostics_> diag_writer;
  std::unique_ptr<realtime::SpscRing<loop::LoopCommand>> command_ring;
  std::unique_ptr<realtime::SpscRing<loop::LoopCommandApplied>> applied_ring;
  std::unique_ptr<Reader<tasc_msgs_msg_dds__Command_>> command_reader;
  std::unique_ptr<Writer<tasc_msgs_msg_dds__CommandReply_>> reply_writer;

  // ----- publisher thread's own ----------------------------------------------------------------
  loop::LoopLayout layout;
  std::vector<char*> robot_names;
  std::array<double, kMaxTelemetrySize> q{}, command{}, y{}, y_d{}, f_hat{}, u_hat{};
  std::array<bool, kMaxTelemetrySize> valid{};
  loop::LoopState last;
  // Each measurement in the states since the last diagnostics sample.
  std::array<std::uint64_t, kMaxTelemetrySize> z_states{}, z_valid{};
  std::array<double, kMaxTelemetrySize> z_max_age{};
  bool any_state = false;
  std::uint32_t kernel_faults = 0;  // all so far
  std::int64_t latency_max = 0, compute_max = 0;
  realtime::RunnerReport report;
  bool finished = false;
  std::int64_t next_diag_ns = 0;
  bool diag_due = true;
  struct Pending {
    std::string client;
    std::uint64_t id = 0;
    loop::LoopCommand command;
  };
  std::map<std::uint64_t, Pending> pending;  // by token
  std::uint64_t next_token = 1;
  loop::LoopMode mode = loop::LoopMode::run;

  std::thread thread;
  std::atomic<bool> stop{false}, running{false};
  mutable std::mutex m;  // stats and error, read from other threads
  BridgeStats stats;
  std::string error;

  void run() {
    try {
      while (!stop.load(std::memory_order_acquire)) {
        const bool busy = cycle();
        if (!busy) {
          if (command_reader)
            command_reader->wait(DDS_MSECS(1));
          else
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
      }
      while (cycle()) {
      }
    } catch (const std::exception& e) {
      std::lock_guard lock(m);
      error = e.what();
    }
  }

  /// One pass; true if there was anything to do.
  bool cycle() {
    bool busy = false;
    while (const loop::LoopState* s = ring.front()) {
      publish_state(*s);
      ring.release();
      busy = true;
    }
    if (command_reader) busy |= handle_commands();
    const std::int64_t now = realtime::monotonic_ns();
    if (diag_due || now >= next_diag_ns) {
      publish_diagnostics();
      next_diag_ns = now + static_cast<std::int64_t>(settings.diagnostics_period * 1e9);
      diag_due = false;
    }
    return busy;
  }

  void publish_state(const loop::LoopState& s) {
    tasc_msgs_msg_dds__State_ m{};
    m.cycle = s.timing.cycle;
    m.period = s.timing.period;
    m.t = s.t;
    m.scheduled_ns = s.timing.scheduled_ns;
    m.mode = static_cast<std::uint8_t>(s.mode);
    m.kernel_faults = s.kernel_faults;
    m.runner_faults = s.timing.faults;
    view(m.q, const_cast<double*>(s.q.data()), static_cast<size_t>(s.nq));
    view(m.command, const_cast<double*>(s.command.data()), static_cast<size_t>(s.na));
    view(m.y, const_cast<double*>(s.y.data()), static_cast<size_t>(s.ny));
    view(m.y_d, const_cast<double*>(s.y_d.data()), static_cast<size_t>(s.ny));
    view(m.valid, const_cast<bool*>(s.valid.data()), static_cast<size_t>(s.ny));
    view(m.z, const_cast<double*>(s.z.data()), static_cast<size_t>(s.nz));
    view(m.z_valid, const_cast<bool*>(s.z_valid.data()), static_cast<size_t>(s.nz));
    view(m.z_age, const_cast<double*>(s.z_age.data()), static_cast<size_t>(s.nz));
    m.stale = static_cast<std::uint32_t>(s.stale);
    view(m.f_hat, const_cast<double*>(s.f_hat.data()), static_cast<size_t>(s.nf));
    view(m.u_hat, const_cast<double*>(s.u_hat.data()), static_cast<size_t>(s.ne));
    m.latency_ns = s.timing.latency_ns;
    m.compute_ns = s.timing.compute_ns;
    m.overrun = s.timing.overrun;
    m.overruns = s.overruns;
    m.missed_periods = s.missed_periods;
    m.ring_dropped = s.ring_dropped;
    m.publish_ns = realtime::monotonic_ns();
    const bool state_sent = state_writer.write_or_time_out(m);

    sensor_msgs_msg_dds__JointState_ j{};
    timespec wall{};
    clock_gettime(CLOCK_REALTIME, &wall);
    j.header.stamp.sec = static_cast<std::int32_t>(wall.tv_sec);
    j.header.stamp.nanosec = static_cast<std::uint32_t>(wall.tv_nsec);
    j.header.frame_id = const_cast<char*>("");
    view(j.name, robot_names.data(), robot_names.size());
    view(j.position, const_cast<double*>(s.q.data()), static_cast<size_t>(s.nq));
    const bool joints_sent = joint_writer.write_or_time_out(j);

    if (s.mode != mode || (s.kernel_faults & ~kernel_faults) || s.timing.faults != last.timing.faults)
      diag_due = true;
    mode = s.mode;
    kernel_faults |= s.kernel_faults;
    for (std::size_t i = 0; i < static_cast<std::size_t>(s.nz); ++i) {
      ++z_states[i];
      if (!s.z_valid[i]) continue;
      ++z_valid[i];
      z_max_age[i] = z_valid[i] == 1 ? s.z_age[i] : std::max(z_max_age[i], s.z_age[i]);
    }
    latency_max = std::max(latency_max, s.timing.latency_ns);
    compute_max = std::max(compute_max, s.timing.compute_ns);
    last = s;
    any_state = true;
    std::lock_guard lock(this->m);
    ++(state_sent ? stats.states_published : stats.states_timed_out);
    ++(joints_sent ? stats.joint_states_published : stats.joint_states_timed_out);
  }

  void reply(const std::string& client, std::uint64_t id, bool accepted, const std::string& reason,
             std::uint64_t cycle) {
    tasc_msgs_msg_dds__CommandReply_ r{};
    r.client = const_cast<char*>(client.c_str());
    r.id = id;
    r.accepted = accepted;
    r.reason = const_cast<char*>(reason.c_str());
    r.applied_cycle = cycle;
    reply_writer->write(r);
    std::lock_guard lock(m);
    ++(accepted ? stats.commands_accepted : stats.commands_rejected);
  }

  bool handle_commands() {
    bool busy = false;
    struct Taken {
      std::string client;
      std::uint64_t id;
      CommandRequest request;
    };
    std::vector<Taken> taken;
    command_reader->take([&](const tasc_msgs_msg_dds__Command_& c) {
      Taken t{c.client ? c.client : "", c.id, {}};
      t.request.mode = c.mode;
      t.request.references = named(c.references);
      t.request.reference_rates = named(c.reference_rates);
      t.request.gains = named(c.gains);
      t.request.weights = named(c.weights);
      t.request.parameters = named(c.parameters);
      taken.push_back(std::move(t));
    });
    for (auto& t : taken) {
      busy = true;
      if (finished) {
        reply(t.client, t.id, false, "the run has ended", 0);
        continue;
      }
      Validation v = validate(t.request, layout, settings.limits);
      if (!v.accepted) {
        reply(t.client, t.id, false, v.reason, 0);
        continue;
      }
      // At most kCommandQueue in flight: then neither ring can overflow, and every command
      // pushed gets its acknowledgement.
      if (pending.size() >= kCommandQueue) {
        reply(t.client, t.id, false,
              std::string(kQueueFull) + ": " + std::to_string(pending.size()) +
                  " commands wait for the loop already; send it again",
              0);
        continue;
      }
      if (const std::string why =
              check_model(v.command, layout, projected_parameters(), any_state ? &last : nullptr);
          !why.empty()) {
        reply(t.client, t.id, false, why, 0);
        continue;
      }
      v.command.token = next_token++;
      if (!command_ring->try_push(v.command)) {  // cannot happen with pending < kCommandQueue
        reply(t.client, t.id, false,
              std::string(kQueueFull) + ": the loop has not taken the previous commands", 0);
        continue;
      }
      pending[v.command.token] = Pending{t.client, t.id, v.command};
    }
    while (const loop::LoopCommandApplied* a = applied_ring->front()) {
      busy = true;
      const auto it = pending.find(a->token);
      if (it != pending.end()) {
        remember(it->second.command);
        reply(it->second.client, it->second.id, true, "", a->cycle);
        pending.erase(it);
        diag_due = true;
      }
      applied_ring->release();
    }
    return busy;
  }

  /// The tunable parameters as the loop will have them once the pending commands are applied.
  std::vector<double> projected_parameters() const {
    std::vector<double> v = layout.parameter_values;
    for (const auto& [token, p] : pending) apply_parameters(p.command, layout, v);
    return v;
  }

  /// The settings as they are now in the loop ("latest settings" of the diagnostics).
  void remember(const loop::LoopCommand& c) {
    for (int k = 0; k < c.count; ++k) {
      const loop::LoopChange& ch = c.changes[static_cast<size_t>(k)];
      const auto i = static_cast<size_t>(ch.index);
      switch (ch.kind) {
        case loop::LoopChange::reference: layout.targets[i] = ch.value; break;
        case loop::LoopChange::reference_rate: layout.target_rates[i] = ch.value; break;
        case loop::LoopChange::gain: layout.gains[i] = ch.value; break;
        case loop::LoopChange::weight: layout.weights[i] = ch.value; break;
        case loop::LoopChange::parameter:
          for (size_t p = 0; p < layout.parameter_index.size(); ++p)
            if (layout.parameter_index[p] == ch.index) layout.parameter_values[p] = ch.value;
          break;
      }
    }
    if (c.mode != 0) mode = static_cast<loop::LoopMode>(c.mode);
  }

  void publish_diagnostics() {
    std::vector<std::string> fault_nodes, fault_texts;
    std::vector<std::uint32_t> fault_codes;
    for (std::uint32_t bit = 1; bit != 0; bit <<= 1) {
      if (kernel_faults & bit)
        fault_nodes.emplace_back("kernel"), fault_codes.push_back(bit),
            fault_texts.emplace_back(fault_name(bit));
      if (last.timing.faults & bit)
        fault_nodes.emplace_back("runner"), fault_codes.push_back(bit),
            fault_texts.push_back(realtime::runner_faults_text(bit));
    }
    const BridgeStats st = [&] {
      std::lock_guard lock(m);
      return stats;
    }();
    std::vector<tasc_msgs_msg_dds__Fault_> faults;
    for (size_t i = 0; i < fault_codes.size(); ++i)
      faults.push_back({const_cast<char*>(fault_nodes[i].c_str()), fault_codes[i],
                        const_cast<char*>(fault_texts[i].c_str())});
    const std::string drive_state = (kernel_faults || last.timing.faults)      ? "zero (fault)"
                                    : mode == loop::LoopMode::hold             ? "zero (hold)"
                                    : mode == loop::LoopMode::stop || finished ? "zero (stop)"
                                                                               : "enabled";
    std::vector<tasc_msgs_msg_dds__DriveState_> drives;
    for (const auto& a : layout.actuators)
      drives.push_back({const_cast<char*>(a.c_str()), const_cast<char*>(drive_state.c_str())});
    auto outputs = c_strings(layout.outputs), units = c_strings(layout.units),
         robot = c_strings(layout.robot), estimated = c_strings(layout.estimated),
         parameters = c_strings(layout.parameters);

    tasc_msgs_msg_dds__Diagnostics_ d{};
    d.task = const_cast<char*>(layout.task.c_str());
    d.version = const_cast<char*>(loop::version_text());
    d.cycle = last.timing.cycle;
    d.rate = layout.rate;
    d.mode = static_cast<std::uint8_t>(mode);
    d.commands_enabled = command_reader != nullptr;
    d.kernel_faults = kernel_faults;
    d.runner_faults = last.timing.faults;
    view(d.faults, faults.data(), faults.size());
    d.overruns = finished ? report.overruns : last.overruns;
    d.missed_periods = finished ? report.missed_periods : last.missed_periods;
    d.ring_dropped = finished ? report.ring_dropped : last.ring_dropped;
    d.dds_dropped = ring.dropped();
    d.latency_max_ns = latency_max;
    d.compute_max_ns = compute_max;
    view(d.drives, drives.data(), drives.size());
    view(d.outputs, outputs.data(), outputs.size());
    view(d.units, units.data(), units.size());
    view(d.tolerances, layout.tolerances.data(), layout.tolerances.size());
    view(d.robot, robot.data(), robot.size());
    view(d.estimated, estimated.data(), estimated.size());
    view(d.targets, layout.targets.data(), layout.targets.size());
    view(d.target_rates, layout.target_rates.data(), layout.target_rates.size());
    view(d.gains, layout.gains.data(), layout.gains.size());
    view(d.weights, layout.weights.data(), layout.weights.size());
    view(d.parameters, parameters.data(), parameters.size());
    view(d.parameter_values, layout.parameter_values.data(), layout.parameter_values.size());
    d.finished = finished;
    std::vector<MeasurementInputRegistry::Entry> input_stats;
    for (const DdsMeasurementInput* in : settings.measurement_inputs)
      input_stats.push_back({std::string(in->name()), in->topic(), in->stats()});
    if (settings.input_registry)
      for (auto& e : settings.input_registry->snapshot()) input_stats.push_back(std::move(e));
    std::vector<tasc_msgs_msg_dds__MeasurementInput_> inputs;
    for (const auto& e : input_stats) {
      const MeasurementInputStats& m = e.stats;
      auto n = [&m](MeasurementRejection r) { return m.rejected_count(r); };
      using R = MeasurementRejection;
      inputs.push_back({const_cast<char*>(e.sensor.c_str()), const_cast<char*>(e.topic.c_str()), m.received,
                        m.accepted, m.rejected_total(), n(R::wrong_source), n(R::too_many_values),
                        n(R::unknown_name), n(R::duplicate_name), n(R::not_finite), n(R::stamp_missing),
                        n(R::stamp_future), n(R::stamp_older), m.last_frame, m.last_stamp_ns,
                        const_cast<char*>(m.last_rejection.c_str())});
    }
    view(d.measurement_inputs, inputs.data(), inputs.size());
    // Each measurement since the previous sample; then the counting starts again.
    auto measurements = c_strings(layout.measurements);
    view(d.measurements, measurements.data(), measurements.size());
    std::vector<tasc_msgs_msg_dds__MeasurementHealth_> health;
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < layout.measurements.size(); ++i) {
      const char* source = i < layout.measurement_sources.size() ? layout.measurement_sources[i].c_str() : "";
      health.push_back(
          {const_cast<char*>(layout.measurements[i].c_str()), const_cast<char*>(source), z_states[i],
           z_valid[i], z_states[i] ? static_cast<double>(z_valid[i]) / static_cast<double>(z_states[i]) : nan,
           z_valid[i] ? z_max_age[i] : nan});
    }
    view(d.measurement_health, health.data(), health.size());
    diag_writer.write(d);
    z_states.fill(0);
    z_valid.fill(0);
    z_max_age.fill(0);
    std::lock_guard lock(m);
    ++stats.diagnostics_published;
    (void)st;
  }
};

DdsBridge::DdsBridge(const BridgeSettings& s) {
  if (!(s.diagnostics_period > 0)) throw std::invalid_argument("dds: the diagnostics period must be > 0");
  for (const auto* in : s.measurement_inputs)
    if (!in) throw std::invalid_argument("dds: measurement_inputs: a null input");
  impl_ = std::make_unique<Impl>(s);
}

DdsBridge::~DdsBridge() {
  if (impl_ && impl_->thread.joinable()) {
    impl_->stop.store(true, std::memory_order_release);
    impl_->thread.join();
  }
}

void DdsBridge::begin(const loop::LoopLayout& layout) {
  Impl& i = *impl_;
  if (i.thread.joinable()) throw std::logic_error("dds: the bridge serves one run");
  for (const auto* v : {&layout.outputs, &layout.robot, &layout.features, &layout.actuators,
                        &layout.estimated, &layout.measurements})
    if (v->size() > static_cast<size_t>(kMaxTelemetrySize))
      throw std::invalid_argument("dds: the task is too large to publish");
  i.layout = layout;
  i.robot_names = c_strings(i.layout.robot);
  i.thread = std::thread([&i] { i.run(); });
}

void DdsBridge::state(const loop::LoopState& s) {
  (void)impl_->ring.try_push(s);
}

void DdsBridge::end(const realtime::RunnerReport& report) {
  Impl& i = *impl_;
  if (i.thread.joinable()) {
    i.stop.store(true, std::memory_order_release);
    i.thread.join();
  }
  i.report = report;
  i.finished = true;
  try {
    for (auto& [token, p] : i.pending)
      i.reply(p.client, p.id, false, "the run ended before the command was applied", 0);
    i.pending.clear();
    // Commands that came after the publisher thread's last pass: each still gets its reply
    // (bounded: a client that keeps sending cannot hold the end of the run).
    if (i.command_reader)
      for (int pass = 0; pass < 16 && i.handle_commands(); ++pass) {
      }
    i.publish_diagnostics();
    // Let matched readers have the last diagnostics and replies before the writers go.
    (void)dds_wait_for_acks(i.diag_writer.get(), DDS_MSECS(500));
    if (i.reply_writer) (void)dds_wait_for_acks(i.reply_writer->get(), DDS_MSECS(500));
  } catch (const std::exception& e) {
    std::lock_guard lock(i.m);
    if (i.error.empty()) i.error = e.what();
  }
}

realtime::SpscRing<loop::LoopCommand>* DdsBridge::commands() noexcept {
  return impl_->command_ring.get();
}
realtime::SpscRing<loop::LoopCommandApplied>* DdsBridge::applied() noexcept {
  return impl_->applied_ring.get();
}

BridgeStats DdsBridge::stats() const {
  std::lock_guard lock(impl_->m);
  BridgeStats s = impl_->stats;
  s.states_dropped = impl_->ring.dropped();
  return s;
}

std::string DdsBridge::error() const {
  std::lock_guard lock(impl_->m);
  return impl_->error;
}

}  // namespace tasc::dds
