#pragma once

#include <tasc/dds/bridge.hpp>
#include <tasc/loop/cell_config.hpp>
#include <tasc/loop/settings.hpp>

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace tasc::cli {

/// The --dds... options of `tasc run`.
struct DdsRunOptions {
  bool enabled = false;
  dds::BridgeSettings bridge;
};
void add_dds_run_options(CLI::App& run, DdsRunOptions& o);
/// A cell file's `dds:` section onto the options (the fields it gives).
void apply_cell_dds(const loop::CellDds& d, DdsRunOptions& o);
/// The bridge of a run (nullptr without --dds).
std::unique_ptr<dds::DdsBridge> make_dds_bridge(const DdsRunOptions& o);
/// The hal configuration's `kind: dds` sensors as DDS measurement inputs on the run's DDS
/// network (--dds-domain, --dds-interface, --dds-namespace): RunSettings::sensor_sources.
loop::SourceFactory dds_sensor_sources(const DdsRunOptions& o);
/// One line on the bridge after the run; throws if its publisher thread failed.
std::string dds_summary(const dds::DdsBridge& b, const DdsRunOptions& o);

/// `tasc monitor` and `tasc set`.
void add_dds_commands(CLI::App& app);

}  // namespace tasc::cli
