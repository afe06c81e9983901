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
  o["received_after_s"] = seconds_after_start;
  return json::line(Json{{"diagnostics", o}});
}

std::string reply_json(bool accepted, const std::string& reason, std::uint64_t applied_cycle) {
  return json::line(Json{{"accepted", accepted}, {"reason", reason}, {"applied_cycle", applied_cycle}});
}

}  // namespace tasc::dds
