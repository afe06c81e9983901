// A drive's PDO layout and SDO configuration plan (hal_config.hpp): what the master writes at
// configuration, checked against the drive's EDS / DCF before anything is sent.
#include <tasc/hal/hal_config.hpp>

#include <cstdio>

namespace tasc::hal {

const char* to_string(DriveMode m) {
  switch (m) {
    case DriveMode::position: return "position";
    case DriveMode::velocity: return "velocity";
    case DriveMode::torque: return "torque";
  }
  return "?";
}

std::vector<PdoConfig> rpdo_layout(const DriveConfig& d) {
  if (!d.rpdo.empty()) return d.rpdo;
  PdoConfig p;
  p.number = 1;
  p.cob_id = d.rpdo1_cob_id;
  p.field = d.field + ".rpdo1_cob_id";
  p.mapping.push_back({0x6040, 0, 16});
  switch (d.mode) {
    case DriveMode::velocity: p.mapping.push_back({0x60FF, 0, 32}); break;
    case DriveMode::position: p.mapping.push_back({0x607A, 0, 32}); break;
    case DriveMode::torque: p.mapping.push_back({0x6071, 0, 16}); break;
  }
  return {p};
}

std::vector<PdoConfig> tpdo_layout(const DriveConfig& d) {
  if (!d.tpdo.empty()) return d.tpdo;
  PdoConfig t1, t2;
  t1.number = 1;
  t1.cob_id = d.tpdo1_cob_id;
  t1.field = d.field + ".tpdo1_cob_id";
  t1.mapping = {{0x6041, 0, 16}, {0x6064, 0, 32}};
  t2.number = 2;
  t2.cob_id = d.tpdo2_cob_id;
  t2.field = d.field + ".tpdo2_cob_id";
  t2.mapping = {{0x606C, 0, 32}, {0x6061, 0, 8}};
  return {t1, t2};
}

namespace {
bool owned_by_the_configuration(std::uint16_t index) {
  return index == 0x6060 || index == 0x6076 || index == 0x1016 || index == 0x1017 ||
         (index >= 0x1400 && index <= 0x1BFF);
}

void plan_pdo(std::vector<PlannedSdoWrite>& plan, const PdoConfig& p, std::uint16_t comm_base,
              std::uint16_t map_base) {
  const auto comm = static_cast<std::uint16_t>(comm_base + p.number - 1);
  const auto map = static_cast<std::uint16_t>(map_base + p.number - 1);
  const std::string& f = p.field;
  plan.push_back({comm, 1, 4, 0x80000000LL | p.cob_id, f});  // disable while mapping (bit 31)
  if (!p.enabled) return;
  plan.push_back({comm, 2, 1, p.transmission, f});
  plan.push_back({map, 0, 1, 0, f});  // clear the count
  std::uint8_t sub = 1;
  for (const auto& e : p.mapping) plan.push_back({map, sub++, 4, e.word(), f});
  plan.push_back({map, 0, 1, static_cast<std::int64_t>(p.mapping.size()), f});
  plan.push_back({comm, 1, 4, p.cob_id, f});  // enable
}
}  // namespace

std::vector<PlannedSdoWrite> sdo_plan(const DriveConfig& d, const CanopenConfig& bus) {
  std::vector<PlannedSdoWrite> plan;
  if (d.description && d.description->dcf)
    for (const canopen::EdsObject* o : d.description->configuration_writes())
      if (!owned_by_the_configuration(o->index))
        plan.push_back({o->index, o->subindex,
                        static_cast<std::uint8_t>(canopen::expedited_size(o->data_type)), o->parameter_value,
                        d.field + ".dcf"});
  for (const auto& s : d.sdo)
    plan.push_back({s.index, s.subindex, static_cast<std::uint8_t>(s.size), s.value, s.field});
  plan.push_back({0x6060, 0, 1, static_cast<std::int64_t>(d.mode), d.field + ".mode"});
  if (d.mode == DriveMode::torque)
    plan.push_back(
        {0x6076, 0, 4, static_cast<std::int64_t>(d.rated_torque * 1000 + 0.5), d.field + ".rated_torque"});
  for (const auto& p : rpdo_layout(d)) plan_pdo(plan, p, 0x1400, 0x1600);
  for (const auto& p : tpdo_layout(d)) plan_pdo(plan, p, 0x1800, 0x1A00);
  plan.push_back({0x1017, 0, 2, bus.heartbeat_producer_ms, "canopen.heartbeat_producer_ms"});
  const std::int64_t consumer =
      bus.drive_consumer_ms == 0
          ? 0
          : (static_cast<std::int64_t>(bus.master_node_id) << 16) | bus.drive_consumer_ms;
  plan.push_back({0x1016, 1, 4, consumer, "canopen.drive_consumer_ms"});
  return plan;
}

std::string check_sdo_plan(const DriveConfig& d, const std::vector<PlannedSdoWrite>& plan,
                           std::string* field) {
  if (!d.description) return "";
  for (const auto& w : plan) {
    const std::string why = d.description->check_write(w.index, w.subindex, w.value, w.size);
    if (why.empty()) continue;
    if (field) *field = w.field;
    char head[160];
    std::snprintf(head, sizeof head,
                  "node %d (drive '%s'): SDO write 0x%04X:%02X = %lld refused by its %s: ", d.node_id,
                  d.name.c_str(), static_cast<unsigned>(w.index), static_cast<unsigned>(w.subindex),
                  static_cast<long long>(w.value), d.description->dcf ? "DCF" : "EDS");
    return head + why;
  }
  return "";
}

}  // namespace tasc::hal
