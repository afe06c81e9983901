#include <tasc/dds/json.hpp>
#include <tasc/json.hpp>

#include <type_traits>

namespace tasc::dds {
namespace {

using json::Json;

Json text(const char* s) {
  return std::string(s ? s : "");
}

template <class Seq>
Json seq(const Seq& s) {
  Json a = Json::array();
  for (std::uint32_t i = 0; i < s._length; ++i) {
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(s._buffer[0])>, char*>)
      a.push_back(text(s._buffer[i]));
    else
      a.push_back(s._buffer[i]);
  }
  return a;
}

}  // namespace

std::string state_json(const tasc_msgs_msg_dds__State_& s, std::int64_t take_ns) {
  Json o;
  o["cycle"] = s.cycle;
  o["period"] = s.period;
  o["t"] = s.t;
  o["mode"] = int(s.mode);
  o["kernel_faults"] = s.kernel_faults;
  o["runner_faults"] = s.runner_faults;
  o["y"] = seq(s.y);
  o["y_d"] = seq(s.y_d);
  o["valid"] = seq(s.valid);
  o["z"] = seq(s.z);
  o["z_valid"] = seq(s.z_valid);
  o["z_age"] = seq(s.z_age);
  o["stale"] = s.stale;
  o["q"] = seq(s.q);
  o["command"] = seq(s.command);
  o["f_hat"] = seq(s.f_hat);
  o["u_hat"] = seq(s.u_hat);
  o["latency_ns"] = s.latency_ns;
  o["compute_ns"] = s.compute_ns;
  o["overrun"] = bool(s.overrun);
  o["overruns"] = s.overruns;
  o["missed_periods"] = s.missed_periods;
  o["ring_dropped"] = s.ring_dropped;
  o["publish_ns"] = s.publish_ns;
  o["take_ns"] = take_ns;
  return json::line(Json{{"state", o}});
}

std::string diagnostics_json(const tasc_msgs_msg_dds__Diagnostics_& d, double seconds_after_start) {
  Json o;
  o["task"] = text(d.task);
  o["version"] = text(d.version);
  o["cycle"] = d.cycle;
  o["rate"] = d.rate;
  o["mode"] = int(d.mode);
  o["commands_enabled"] = bool(d.commands_enabled);
  o["kernel_faults"] = d.kernel_faults;
  o["runner_faults"] = d.runner_faults;
  Json faults = Json::array();
  for (std::uint32_t i = 0; i < d.faults._length; ++i)
    faults.push_back(Json{{"node", text(d.faults._buffer[i].node)},
                          {"code", d.faults._buffer[i].code},
                          {"text", text(d.faults._buffer[i].text)}});
  o["faults"] = faults;
  o["overruns"] = d.overruns;
  o["missed_periods"] = d.missed_periods;
  o["ring_dropped"] = d.ring_dropped;
  o["dds_dropped"] = d.dds_dropped;
  o["latency_max_ns"] = d.latency_max_ns;
  o["compute_max_ns"] = d.compute_max_ns;
  Json drives = Json::array();
  for (std::uint32_t i = 0; i < d.drives._length; ++i)
    drives.push_back(
        Json{{"name", text(d.drives._buffer[i].name)}, {"state", text(d.drives._buffer[i].state)}});
  o["drives"] = drives;
  o["outputs"] = seq(d.outputs);
  o["units"] = seq(d.units);
  o["tolerances"] = seq(d.tolerances);
  o["robot"] = seq(d.robot);
  o["estimated"] = seq(d.estimated);
  o["targets"] = seq(d.targets);
  o["target_rates"] = seq(d.target_rates);
  o["gains"] = seq(d.gains);
  o["weights"] = seq(d.weights);
  o["parameters"] = seq(d.parameters);
  o["parameter_values"] = seq(d.parameter_values);
  o["finished"] = bool(d.finished);
  o["measurements"] = seq(d.measurements);
  Json health = Json::array();
  for (std::uint32_t i = 0; i < d.measurement_health._length; ++i) {
    const auto& h = d.measurement_health._buffer[i];
    health.push_back(Json{{"name", text(h.name)},
                          {"source", text(h.source)},
                          {"states", h.states},
                          {"valid", h.valid},
                          {"valid_fraction", h.valid_fraction},
                          {"max_age_s", h.max_age}});
  }
  o["measurement_health"] = health;
  Json inputs = Json::array();
  for (std::uint32_t i = 0; i < d.measurement_inputs._length; ++i) {
    const auto& m = d.measurement_inputs._buffer[i];
    inputs.push_back(Json{{"sensor", text(m.sensor)},
                          {"topic", text(m.topic)},
                          {"received", m.received},
                          {"accepted", m.accepted},
                          {"rejected", m.rejected},
                          {"rejected_by", Json{{"wrong_source", m.wrong_source},
                                               {"too_many_values", m.too_many_values},
                                               {"unknown_name", m.unknown_name},
                                               {"duplicate_name", m.duplicate_name},
                                               {"not_finite", m.not_finite},
                                               {"stamp_missing", m.stamp_missing},
                                               {"stamp_future", m.stamp_future},
                                               {"stamp_older", m.stamp_older}}},
                          {"last_frame", m.last_frame},
                          {"last_stamp_ns", m.last_stamp_ns},
                          {"last_rejection", text(m.last_rejection)}});
  }
  o["measurement_inputs"] = inputs;
  o["received_after_s"] = seconds_after_start;
  return json::line(Json{{"diagnostics", o}});
}

std::string reply_json(bool accepted, const std::string& reason, std::uint64_t applied_cycle) {
  return json::line(Json{{"accepted", accepted}, {"reason", reason}, {"applied_cycle", applied_cycle}});
}

}  // namespace tasc::dds
