#include <tasc/dds/run_inputs.hpp>

#include <stdexcept>
#include <string>

namespace tasc::dds {

loop::SourceFactory measurement_input_factory(const NetworkSettings& network,
                                              std::shared_ptr<MeasurementInputRegistry> registry) {
  return [network, registry](const hal::SensorConfig& sc) -> std::unique_ptr<hal::MeasurementSource> {
    if (sc.value_names.empty())
      throw std::invalid_argument("sensor '" + sc.name +
                                  "' (kind dds) lists no values (values: [name, ...])");
    DdsMeasurementInput::Settings in;
    in.stream.network = network;
    in.stream.sensor = sc.name;
    in.stream.topic = sc.topic;
    in.stream.values = sc.value_names;
    return std::make_unique<DdsMeasurementInput>(in, registry);
  };
}

}  // namespace tasc::dds
