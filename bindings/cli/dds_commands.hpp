#pragma once

#include <tasc/dds/bridge.hpp>
#include <tasc/dds/measurement.hpp>
#include <tasc/dds/run_inputs.hpp>
#include <tasc/loop/cell_config.hpp>
#include <tasc/loop/settings.hpp>

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace tasc::cli {

/// --domain --namespace --dds-interface --dds-config: the DDS network of a command.
void add_network_options(CLI::App& cmd, dds::NetworkSettings& n);

/// The --dds... options of `tasc run`.
struct DdsRunOptions {
  bool enabled = false;
  dds::BridgeSettings bridge;
  /// The DDS measurement inputs of the run (made by dds_sensor_sources(), owned by the
  /// hardware), whose counters the bridge's diagnostics report.
  std::shared_ptr<dds::MeasurementInputRegistry> inputs = std::make_shared<dds::MeasurementInputRegistry>();
};
void add_dds_run_options(CLI::App& run, DdsRunOptions& o);
/// A cell file's `dds:` section onto the options (the fields it gives).
void apply_cell_dds(const loop::CellDds& d, DdsRunOptions& o);
/// The bridge of a run (nullptr without --dds).
std::unique_ptr<dds::DdsBridge> make_dds_bridge(const DdsRunOptions& o);
/// The hal configuration's `kind: dds` sensors as DDS measurement inputs on the run's DDS
/// network (--dds-domain, --dds-interface, --dds-namespace): RunSettings::sensor_sources; each
/// in o.inputs, for the bridge's diagnostics.
loop::SourceFactory dds_sensor_sources(const DdsRunOptions& o);
/// One line on the bridge after the run; throws if its publisher thread failed.
std::string dds_summary(const dds::DdsBridge& b, const DdsRunOptions& o);

/// `tasc monitor` and `tasc set`.
void add_dds_commands(CLI::App& app);

}  // namespace tasc::cli
