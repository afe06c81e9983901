// The QoS of the state topics against ROS 2's: a default ROS 2 subscription (reliable, volatile,
// keep last 10) and a sensor-data one (best effort, keep last 5) both match the state and
// joint_states writers, and a default one matches no best-effort writer (what tasc had before);
// a reliable reader that never takes costs the RoSta loop nothing: every cycle's state published,
// none dropped or timed out, the runner's ring drops nothing. Counts only, no timing.
#include <gtest/gtest.h>
#include <tasc/dds/bridge.hpp>
#include <tasc/dds/endpoint.hpp>
#include <tasc/loop/closed_loop.hpp>

#include <rosta/rosta.hpp>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "dds_test_network.hpp"
#include "tasc_msgs.h"

namespace {

using namespace tasc;

enum class RosQos { default_qos, sensor_data };

/// A reader with rclcpp's QoS (rmw_cyclonedds: XCDR1), on a topic of `Type` (its own topic entity).
class RosReader {
 public:
  RosReader(const dds::Participant& p, const dds_topic_descriptor_t& type, const std::string& name,
            RosQos kind) {
    dds::Qos q;
    if (kind == RosQos::default_qos) {
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 10);
    } else {
      dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 5);
    }
    dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
    const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
    dds_qset_data_representation(q.get(), 1, &xcdr1);
    topic_ =
        dds::Entity(dds_create_topic(p.get(), &type, name.c_str(), nullptr, nullptr), "dds_create_topic");
    reader_ = dds::Entity(dds_create_reader(p.get(), topic_.get(), q.get(), nullptr), "dds_create_reader");
  }
  int matched() const {
    dds_subscription_matched_status_t st;
    dds::check(dds_get_subscription_matched_status(reader_.get(), &st), "matched status");
    return static_cast<int>(st.current_count);
  }
  dds_requested_incompatible_qos_status_t incompatible() const {
    dds_requested_incompatible_qos_status_t st;
    dds::check(dds_get_requested_incompatible_qos_status(reader_.get(), &st), "incompatible qos status");
    return st;
  }
  /// Samples held (read, not taken: the reader keeps them).
  int held() const {
    std::array<void*, 32> samples{};
    std::array<dds_sample_info_t, 32> infos{};
    const dds_return_t n =
        dds::check(dds_read(reader_.get(), samples.data(), infos.data(), 32, 32), "dds_read");
    if (n > 0) dds_return_loan(reader_.get(), samples.data(), n);
    return static_cast<int>(n);
  }

 private:
  dds::Entity topic_, reader_;
};

template <class Pred>
bool eventually(Pred p) {  // polls up to 20 s: discovery on a loaded machine
  for (int i = 0; i < 2000; ++i) {
    if (p()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return p();
}

TEST(DdsQos, ADefaultRos2SubscriptionMatchesTheStateWritersAndNoBestEffortOne) {
  const auto net = test::dds_test_network("qos", 155);
  dds::Participant pub(net), sub(net);
  dds::Writer<tasc_msgs_msg_dds__State_> state(pub, tasc_msgs_msg_dds__State__desc,
                                               dds::topic_name(net, "state"), dds::TopicQos::state);
  dds::Writer<sensor_msgs_msg_dds__JointState_> joints(
      pub, sensor_msgs_msg_dds__JointState__desc, dds::topic_name(net, "joint_states"), dds::TopicQos::state);
  // What the state writers were before: best effort (the measurement topics still are).
  dds::Writer<tasc_msgs_msg_dds__State_> best_effort(pub, tasc_msgs_msg_dds__State__desc,
                                                     dds::topic_name(net, "state_best_effort"),
                                                     dds::TopicQos::measurement);
  RosReader state_default(sub, tasc_msgs_msg_dds__State__desc, dds::topic_name(net, "state"),
                          RosQos::default_qos);
  RosReader state_sensor(sub, tasc_msgs_msg_dds__State__desc, dds::topic_name(net, "state"),
                         RosQos::sensor_data);
  RosReader joints_default(sub, sensor_msgs_msg_dds__JointState__desc, dds::topic_name(net, "joint_states"),
                           RosQos::default_qos);
  RosReader joints_sensor(sub, sensor_msgs_msg_dds__JointState__desc, dds::topic_name(net, "joint_states"),
                          RosQos::sensor_data);
  RosReader old_default(sub, tasc_msgs_msg_dds__State__desc, dds::topic_name(net, "state_best_effort"),
                        RosQos::default_qos);

  EXPECT_TRUE(eventually([&] { return state.matched() == 2 && joints.matched() == 2; }))
      << "state writer matched " << state.matched() << " of 2 readers, joint_states " << joints.matched();
  EXPECT_EQ(state_default.matched(), 1);
  EXPECT_EQ(state_sensor.matched(), 1);
  EXPECT_EQ(joints_default.matched(), 1);
  EXPECT_EQ(joints_sensor.matched(), 1);
  // The best-effort writer is discovered and refused for its reliability: counted, not matched.
  ASSERT_TRUE(eventually([&] { return old_default.incompatible().total_count >= 1; }))
      << "the default reader never saw the best-effort writer";
  EXPECT_EQ(old_default.incompatible().last_policy_id, DDS_RELIABILITY_QOS_POLICY_ID);
  EXPECT_EQ(old_default.matched(), 0);
  EXPECT_EQ(best_effort.matched(), 0);
  EXPECT_EQ(state_default.incompatible().total_count, 0u);
  EXPECT_EQ(joints_default.incompatible().total_count, 0u);
}

TEST(DdsQos, AReliableReaderThatNeverTakesCostsTheLoopNothing) {
  dds::BridgeSettings bs;
  bs.network = test::dds_test_network("qosloop", 155);
  dds::DdsBridge bridge(bs);
  dds::Participant sub(bs.network);
  RosReader states(sub, tasc_msgs_msg_dds__State__desc, dds::topic_name(bs.network, "state"),
                   RosQos::default_qos);
  RosReader joints(sub, sensor_msgs_msg_dds__JointState__desc, dds::topic_name(bs.network, "joint_states"),
                   RosQos::default_qos);
  ASSERT_TRUE(eventually([&] { return states.matched() == 1 && joints.matched() == 1; })) << "no discovery";

  loop::RunSettings s;
  s.realtime = true;
  s.rate = 1000;
  s.seconds = 2;
  s.rt.warn = false;
  s.telemetry = &bridge;
  loop::ClosedLoop<tasks::rosta::Task> loop(s);
  const auto r = loop.run_realtime();
  const auto& rep = r.realtime.report;
  const auto st = bridge.stats();
  std::printf(
      "[ info ] %llu cycles, %llu missed periods; %llu states published, %llu timed out, %llu dropped\n",
      static_cast<unsigned long long>(rep.cycles), static_cast<unsigned long long>(rep.missed_periods),
      static_cast<unsigned long long>(st.states_published),
      static_cast<unsigned long long>(st.states_timed_out),
      static_cast<unsigned long long>(st.states_dropped));
  EXPECT_EQ(bridge.error(), "");
  EXPECT_EQ(rep.cycles + rep.missed_periods, rep.periods) << "the run went through all its periods";
  EXPECT_EQ(rep.ring_dropped, 0u) << "the logging thread fell behind the cycle";
  EXPECT_EQ(rep.ring_pushed, rep.cycles);
  EXPECT_EQ(st.states_dropped, 0u) << "the publisher fell behind the logging thread";
  EXPECT_EQ(st.states_timed_out, 0u);
  EXPECT_EQ(st.joint_states_timed_out, 0u);
  EXPECT_EQ(st.states_published, rep.cycles) << "every cycle's state was written";
  EXPECT_EQ(st.joint_states_published, rep.cycles);
  // The readers got the states (they were matched all along) and hold their depth, never taken.
  EXPECT_EQ(states.held(), 10);
  EXPECT_EQ(joints.held(), 10);
}

}  // namespace
