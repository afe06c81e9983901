#include <tasc/dds/endpoint.hpp>
#include <tasc/dds/latest_value.hpp>
#include <tasc/dds/measurement.hpp>
#include <tasc/realtime/rt_setup.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include "tasc_msgs.h"

namespace tasc::dds {

namespace {

using Sample = tasc_msgs_msg_dds__Measurement_;
constexpr int kMax = hal::kMaxSourceValues;

bool is_identifier(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

/// The value index of `name` in `names`, -1 if it is not there.
int find(const std::vector<std::string>& names, const char* name) {
  if (!name) return -1;
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<int>(k);
  return -1;
}

/// The newest accepted sample, laid out by the configured value index.
struct Frame {
  std::int64_t stamp_ns = 0;
  std::uint64_t frame = 0;
  std::array<double, kMax> value{};
  std::array<bool, kMax> valid{};
};

}  // namespace

std::string measurement_topic(const MeasurementStream& s) {
  if (!is_identifier(s.sensor))
    throw std::invalid_argument("dds measurement: sensor: '" + s.sensor +
                                "' is not a name (letters, digits, '_', not empty)");
  if (s.values.empty())
    throw std::invalid_argument("dds measurement: sensor '" + s.sensor + "': values: none");
  if (s.values.size() > static_cast<std::size_t>(kMax))
    throw std::invalid_argument("dds measurement: sensor '" + s.sensor + "': values: " +
                                std::to_string(s.values.size()) + " names, at most " + std::to_string(kMax));
  for (std::size_t k = 0; k < s.values.size(); ++k) {
    if (s.values[k].empty())
      throw std::invalid_argument("dds measurement: sensor '" + s.sensor + "': values[" + std::to_string(k) +
                                  "]: empty name");
    for (std::size_t j = 0; j < k; ++j)
      if (s.values[j] == s.values[k])
        throw std::invalid_argument("dds measurement: sensor '" + s.sensor + "': values[" +
                                    std::to_string(k) + "]: '" + s.values[k] + "' is already values[" +
                                    std::to_string(j) + "]");
  }
  const std::string topic = s.topic.empty() ? "measurements/" + s.sensor : s.topic;
  if (topic.front() == '/' || topic.back() == '/' || topic.find("//") != std::string::npos ||
      !std::all_of(topic.begin(), topic.end(),
                   [](char c) { return c == '/' || is_identifier(std::string(1, c)); }))
    throw std::invalid_argument("dds measurement: sensor '" + s.sensor + "': topic: '" + topic +
                                "' is not a topic name (names of letters, digits, '_' separated by '/')");
  return topic_name(s.network, topic);
}

const char* to_string(MeasurementRejection r) noexcept {
  switch (r) {
    case MeasurementRejection::wrong_source: return "wrong_source";
    case MeasurementRejection::too_many_values: return "too_many_values";
    case MeasurementRejection::unknown_name: return "unknown_name";
    case MeasurementRejection::duplicate_name: return "duplicate_name";
    case MeasurementRejection::not_finite: return "not_finite";
    case MeasurementRejection::stamp_missing: return "stamp_missing";
    case MeasurementRejection::stamp_future: return "stamp_future";
    case MeasurementRejection::stamp_older: return "stamp_older";
  }
  return "?";
}

std::uint64_t MeasurementInputStats::rejected_total() const noexcept {
  std::uint64_t n = 0;
  for (auto r : rejected) n += r;
  return n;
}

// ----- input ---------------------------------------------------------------------------------

struct DdsMeasurementInput::Impl {
  explicit Impl(const Settings& st) : s(st), topic(measurement_topic(st.stream)) {
    if (s.max_future_ns < 0)
      throw std::invalid_argument("dds measurement: sensor '" + s.stream.sensor +
                                  "': max_future_ns: " + std::to_string(s.max_future_ns) + " is negative");
  }

  Settings s;
  std::string topic;
  std::shared_ptr<MeasurementInputRegistry> registry;  // the one it is in (or none)
  std::unique_ptr<Participant> participant;
  std::unique_ptr<Reader<Sample>> reader;
  std::unique_ptr<Listener> listener;
  LatestValue<Frame> latest;  // written under `m` (receive thread), read by the cycle alone

  // ----- receive side (Cyclone's listener thread), under m -----------------------------------
  mutable std::mutex m;
  MeasurementInputStats stats;
  bool any_accepted = false;

  static void on_data_available(dds_entity_t, void* arg) noexcept {
    auto* self = static_cast<Impl*>(arg);
    std::lock_guard lock(self->m);
    try {
      if (self->reader) self->reader->take([self](const Sample& x) { self->receive(x); });
    } catch (const std::exception& e) {
      self->stats.error = e.what();
    } catch (...) {
      self->stats.error = "dds measurement: unknown exception on the receive thread";
    }
  }

  void reject(MeasurementRejection r, const Sample& x, const std::string& why) {
    ++stats.rejected[static_cast<std::size_t>(r)];
    stats.last_rejection = "dds measurement: sensor '" + s.stream.sensor + "': frame " +
                           std::to_string(x.frame) + " rejected (" + to_string(r) + "): " + why;
  }

  void receive(const Sample& x) {
    ++stats.received;
    const std::string source = x.source ? x.source : "";
    if (source != s.stream.sensor)
      return reject(MeasurementRejection::wrong_source, x,
                    "source '" + source + "' is not '" + s.stream.sensor + "'");
    if (x.values._length > static_cast<std::uint32_t>(kMax))
      return reject(MeasurementRejection::too_many_values, x,
                    std::to_string(x.values._length) + " values, at most " + std::to_string(kMax));
    if (x.stamp_ns <= 0)
      return reject(MeasurementRejection::stamp_missing, x,
                    "stamp_ns " + std::to_string(x.stamp_ns) + " (not > 0)");
    const std::int64_t now = realtime::monotonic_ns();
    if (x.stamp_ns > now + s.max_future_ns)
      return reject(MeasurementRejection::stamp_future, x,
                    "stamp_ns " + std::to_string(x.stamp_ns) + " is " + std::to_string(x.stamp_ns - now) +
                        " ns later than this host's CLOCK_MONOTONIC (at most " +
                        std::to_string(s.max_future_ns) + "; do sender and receiver share the clock?)");
    if (any_accepted && x.stamp_ns <= stats.last_stamp_ns)
      return reject(
          MeasurementRejection::stamp_older, x,
          "stamp_ns " + std::to_string(x.stamp_ns) + " is not newer than the newest accepted sample's (" +
              std::to_string(stats.last_stamp_ns) + ", frame " + std::to_string(stats.last_frame) + ")");
    Frame& f = latest.back();  // the writer's own slot: a rejected sample leaves it unpublished
    f.value.fill(0);
    f.valid.fill(false);
    std::array<bool, kMax> seen{};
    for (std::uint32_t i = 0; i < x.values._length; ++i) {
      const auto& v = x.values._buffer[i];
      const int k = find(s.stream.values, v.name);
      const std::string name = v.name ? v.name : "";
      if (k < 0)
        return reject(MeasurementRejection::unknown_name, x, "value '" + name + "' is not configured");
      const auto ku = static_cast<std::size_t>(k);
      if (seen[ku]) return reject(MeasurementRejection::duplicate_name, x, "value '" + name + "' twice");
      seen[ku] = true;
      if (v.valid && !std::isfinite(v.value))
        return reject(MeasurementRejection::not_finite, x,
                      "value '" + name + "' is " + std::to_string(v.value) + " (valid values are finite)");
      f.value[ku] = v.valid ? v.value : 0.0;
      f.valid[ku] = v.valid;
    }
    f.stamp_ns = x.stamp_ns;
    f.frame = x.frame;
    latest.publish();
    ++stats.accepted;
    stats.last_frame = x.frame;
    stats.last_stamp_ns = x.stamp_ns;
    any_accepted = true;
  }
};

DdsMeasurementInput::DdsMeasurementInput(const Settings& s,
                                         std::shared_ptr<MeasurementInputRegistry> registry)
    : impl_(std::make_unique<Impl>(s)) {
  impl_->registry = std::move(registry);
  if (impl_->registry) impl_->registry->join(this);
}

DdsMeasurementInput::~DdsMeasurementInput() {
  if (impl_->registry) impl_->registry->leave(this);  // first: no snapshot reads it from here on
  stop();
}

// ----- registry --------------------------------------------------------------------------------

std::vector<MeasurementInputRegistry::Entry> MeasurementInputRegistry::snapshot() const {
  std::lock_guard lock(m_);
  std::vector<Entry> v;
  for (const DdsMeasurementInput* in : inputs_)
    v.push_back({std::string(in->name()), in->topic(), in->stats()});
  return v;
}

std::size_t MeasurementInputRegistry::size() const {
  std::lock_guard lock(m_);
  return inputs_.size();
}

void MeasurementInputRegistry::join(const DdsMeasurementInput* in) {
  std::lock_guard lock(m_);
  inputs_.push_back(in);
}

void MeasurementInputRegistry::leave(const DdsMeasurementInput* in) noexcept {
  std::lock_guard lock(m_);
  inputs_.erase(std::remove(inputs_.begin(), inputs_.end(), in), inputs_.end());
}

std::string_view DdsMeasurementInput::name() const {
  return impl_->s.stream.sensor;
}
int DdsMeasurementInput::value_count() const {
  return static_cast<int>(impl_->s.stream.values.size());
}
std::string_view DdsMeasurementInput::value_name(int k) const {
  return impl_->s.stream.values.at(static_cast<std::size_t>(k));
}
const std::string& DdsMeasurementInput::topic() const noexcept {
  return impl_->topic;
}

bool DdsMeasurementInput::start(std::string& error) {
  Impl& i = *impl_;
  if (i.reader) return true;
  try {
    i.participant = std::make_unique<Participant>(i.s.stream.network);
    auto reader = std::make_unique<Reader<Sample>>(*i.participant, tasc_msgs_msg_dds__Measurement__desc,
                                                   i.topic, TopicQos::measurement);
    i.listener = std::make_unique<Listener>(&i);
    dds_lset_data_available(i.listener->get(), &Impl::on_data_available);
    {
      std::lock_guard lock(i.m);
      i.reader = std::move(reader);
    }
    // From here on, the listener is the one writer of `latest`.
    check(dds_set_listener(i.reader->get(), i.listener->get()), "dds_set_listener(" + i.topic + ")");
    return true;
  } catch (const std::exception& e) {
    error = "sensor '" + i.s.stream.sensor + "': " + e.what();
    stop();
    return false;
  }
}

void DdsMeasurementInput::stop() {
  Impl& i = *impl_;
  // Cyclone's dds_set_listener waits for a callback in progress; none runs after it.
  if (i.reader) (void)dds_set_listener(i.reader->get(), nullptr);
  std::unique_ptr<Reader<Sample>> reader;
  {
    std::lock_guard lock(i.m);
    reader = std::move(i.reader);
  }
  reader.reset();
  i.listener.reset();
  i.participant.reset();
}

void DdsMeasurementInput::sample(std::int64_t /*now_ns*/, std::span<hal::MeasurementReading> out) {
  const Frame& f = impl_->latest.read();
  const std::size_t n = std::min(out.size(), impl_->s.stream.values.size());
  for (std::size_t k = 0; k < n; ++k) out[k] = {f.value[k], f.stamp_ns, f.valid[k] && f.stamp_ns > 0};
  for (std::size_t k = n; k < out.size(); ++k) out[k] = {};
}

MeasurementInputStats DdsMeasurementInput::stats() const {
  std::lock_guard lock(impl_->m);
  return impl_->stats;
}

// ----- publisher -----------------------------------------------------------------------------

struct DdsMeasurementPublisher::Impl {
  explicit Impl(const MeasurementStream& st)
      : s(st),
        topic(measurement_topic(st)),
        participant(st.network),
        writer(participant, tasc_msgs_msg_dds__Measurement__desc, topic, TopicQos::measurement),
        values(st.values.size()) {
    for (std::size_t k = 0; k < s.values.size(); ++k) values[k].name = const_cast<char*>(s.values[k].c_str());
  }
  MeasurementStream s;
  std::string topic;
  Participant participant;
  Writer<Sample> writer;
  std::vector<tasc_msgs_msg_dds__MeasurementValue_> values;  // names point into s.values
  std::uint64_t frame = 0;
};

DdsMeasurementPublisher::DdsMeasurementPublisher(const MeasurementStream& s)
    : impl_(std::make_unique<Impl>(s)) {}
DdsMeasurementPublisher::~DdsMeasurementPublisher() = default;

std::uint64_t DdsMeasurementPublisher::publish(std::int64_t stamp_ns, std::span<const double> values,
                                               std::span<const bool> valid) {
  Impl& i = *impl_;
  const std::string who = "dds measurement publisher '" + i.s.sensor + "': ";
  if (values.size() != i.values.size())
    throw std::invalid_argument(who + std::to_string(values.size()) + " values for " +
                                std::to_string(i.values.size()) + " names");
  if (!valid.empty() && valid.size() != values.size())
    throw std::invalid_argument(who + std::to_string(valid.size()) + " validity flags for " +
                                std::to_string(values.size()) + " values");
  if (stamp_ns <= 0) throw std::invalid_argument(who + "stamp_ns " + std::to_string(stamp_ns) + " (not > 0)");
  for (std::size_t k = 0; k < values.size(); ++k) {
    const bool ok = valid.empty() || valid[k];
    if (ok && !std::isfinite(values[k]))
      throw std::invalid_argument(who + "value '" + i.s.values[k] + "' is " + std::to_string(values[k]) +
                                  " (a valid value must be finite)");
    i.values[k].value = ok ? values[k] : 0.0;
    i.values[k].valid = ok;
  }
  Sample x{};
  x.source = const_cast<char*>(i.s.sensor.c_str());
  x.stamp_ns = stamp_ns;
  x.frame = ++i.frame;
  x.values._buffer = i.values.data();
  x.values._length = x.values._maximum = static_cast<std::uint32_t>(i.values.size());
  x.values._release = false;
  i.writer.write(x);
  return x.frame;
}

int DdsMeasurementPublisher::matched() const {
  return impl_->writer.matched();
}
const std::string& DdsMeasurementPublisher::topic() const noexcept {
  return impl_->topic;
}

}  // namespace tasc::dds
