// The DDS measurement inputs of a run (`tasc run --hal` with `kind: dds` sensors): the factory
// the loop calls for each such sensor (loop::RunSettings::sensor_sources). The hardware owns
// what it makes; each input is in a MeasurementInputRegistry for the bridge's diagnostics.
#pragma once

#include <tasc/loop/settings.hpp>

#include <memory>

#include "measurement.hpp"
#include "participant.hpp"

namespace tasc::dds {

/// The hal configuration's `kind: dds` sensors as DDS measurement inputs on `network`
/// (loop::RunSettings::sensor_sources), each in `registry` (if not null) for the diagnostics.
/// The factory throws std::invalid_argument naming the sensor when it lists no values or its
/// stream is not valid (measurement_topic()).
loop::SourceFactory measurement_input_factory(const NetworkSettings& network,
                                              std::shared_ptr<MeasurementInputRegistry> registry);

}  // namespace tasc::dds
