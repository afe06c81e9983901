// tasc-simcart: the simulated cart's CiA 402 drives and CANopen sensor nodes (from the
// hardware configuration) on a CAN interface, with fault injection and, with --record, the
// checks of what the master did (simcart_runner.hpp). It knows no task: its sensor nodes send
// what the `value` command sets; `tasc simcart` is the same cart with the true world behind
// the sensors (F/T and laser computed from the drives' positions, a vision process on DDS).
#include "simcart_runner.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tasc-simcart: simulated CiA 402 drives and sensor nodes on a CAN interface"};
  tasc::hal::tools::SimcartOptions o;
  tasc::hal::tools::add_simcart_options(app, o);
  CLI11_PARSE(app, argc, argv);
  return tasc::hal::tools::run_simcart(o);
}
