#include <tasc/hal/backend_factory.hpp>
#include <tasc/hal/canopen_backend.hpp>
#include <tasc/hal/sim_backend.hpp>
#include <tasc/hal/socketcan_bus.hpp>

namespace tasc::hal {

std::unique_ptr<RobotHardware> make_hardware(const HalConfig& config) {
  if (config.backend == BackendKind::sim) return std::make_unique<SimBackend>(config);
  // The bus and the clock in a base constructed before and destroyed after the backend,
  // whose destructor may still run the stop sequence on them.
  struct Resources {
    SocketCanBus bus;
    MonotonicClock clock;
  };
  struct Owning : private Resources, CanopenBackend {
    explicit Owning(const HalConfig& c)
        : Resources{SocketCanBus(c.canopen.interface), {}},
          CanopenBackend(c, Resources::bus, Resources::clock) {}
  };
  return std::make_unique<Owning>(config);
}

}  // namespace tasc::hal
