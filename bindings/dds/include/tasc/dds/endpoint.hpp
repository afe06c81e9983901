// A typed writer and reader on one topic, each owning its topic handle.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "entity.hpp"
#include "participant.hpp"

namespace tasc::dds {

template <class T>
class Writer {
 public:
  Writer(const Participant& p, const dds_topic_descriptor_t& type, const std::string& name, TopicQos kind)
      : name_(name) {
    Qos q;
    set_qos(q, kind);
    topic_ = Entity(dds_create_topic(p.get(), &type, name.c_str(), q.get(), nullptr),
                    "dds_create_topic(" + name + ")");
    writer_ =
        Entity(dds_create_writer(p.get(), topic_.get(), q.get(), nullptr), "dds_create_writer(" + name + ")");
  }
  void write(const T& sample) const { check(dds_write(writer_.get(), &sample), "dds_write(" + name_ + ")"); }
  /// As write(), but false when the write timed out (a reliable writer throttled past its QoS's
  /// max blocking time: the sample was not sent); other failures throw.
  bool write_or_time_out(const T& sample) const {
    const dds_return_t rc = dds_write(writer_.get(), &sample);
    if (rc == DDS_RETCODE_TIMEOUT) return false;
    check(rc, "dds_write(" + name_ + ")");
    return true;
  }
  /// Readers currently matched.
  int matched() const {
    dds_publication_matched_status_t st;
    check(dds_get_publication_matched_status(writer_.get(), &st),
          "dds_get_publication_matched_status(" + name_ + ")");
    return static_cast<int>(st.current_count);
  }
  dds_entity_t get() const noexcept { return writer_.get(); }

 private:
  std::string name_;
  Entity topic_, writer_;  // the writer is deleted before its topic
};

template <class T>
class Reader {
 public:
  /// `listener` (optional): callbacks on Cyclone's receive thread, e.g. data_available.
  Reader(const Participant& p, const dds_topic_descriptor_t& type, const std::string& name, TopicQos kind,
         const Listener* listener = nullptr)
      : name_(name) {
    Qos q;
    set_qos(q, kind, Role::reader);
    topic_ = Entity(dds_create_topic(p.get(), &type, name.c_str(), q.get(), nullptr),
                    "dds_create_topic(" + name + ")");
    reader_ = Entity(dds_create_reader(p.get(), topic_.get(), q.get(), listener ? listener->get() : nullptr),
                     "dds_create_reader(" + name + ")");
    waitset_ = Entity(dds_create_waitset(p.get()), "dds_create_waitset(" + name + ")");
    cond_ = Entity(dds_create_readcondition(reader_.get(), DDS_ANY_STATE),
                   "dds_create_readcondition(" + name + ")");
    check(dds_waitset_attach(waitset_.get(), cond_.get(), 0), "dds_waitset_attach(" + name + ")");
  }
  /// Takes up to 64 samples (loaned), calls f(sample) for each valid one; returns how many.
  template <class F>
  int take(F&& f) const {
    constexpr int kMax = 64;
    std::array<void*, kMax> samples{};
    std::array<dds_sample_info_t, kMax> infos{};
    const dds_return_t n =
        check(dds_take(reader_.get(), samples.data(), infos.data(), kMax, kMax), "dds_take(" + name_ + ")");
    int valid = 0;
    try {
      for (int i = 0; i < n; ++i)
        if (infos[static_cast<size_t>(i)].valid_data) {
          f(*static_cast<const T*>(samples[static_cast<size_t>(i)]));
          ++valid;
        }
    } catch (...) {
      (void)dds_return_loan(reader_.get(), samples.data(), n);
      throw;
    }
    if (n > 0) check(dds_return_loan(reader_.get(), samples.data(), n), "dds_return_loan(" + name_ + ")");
    return valid;
  }
  /// Waits until data is there or `timeout` passes; true if there is.
  bool wait(dds_duration_t timeout) const {
    return check(dds_waitset_wait(waitset_.get(), nullptr, 0, timeout), "dds_waitset_wait(" + name_ + ")") >
           0;
  }
  int matched() const {
    dds_subscription_matched_status_t st;
    check(dds_get_subscription_matched_status(reader_.get(), &st),
          "dds_get_subscription_matched_status(" + name_ + ")");
    return static_cast<int>(st.current_count);
  }
  dds_entity_t get() const noexcept { return reader_.get(); }

 private:
  std::string name_;
  Entity topic_, reader_, waitset_, cond_;  // deleted in reverse: condition, waitset, reader, topic
};

}  // namespace tasc::dds
