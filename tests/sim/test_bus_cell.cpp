// BusCell (kernel/sim/include/tasc/sim/bus_cell.hpp), the true world behind a configuration's
// bus (`tasc simcart`): the drives bound to the task by name (errors naming file:line:field),
// the true chi_q from the drives' positions in any order of the file, the cart pose by wheel
// odometry from the world's start pose, and the readings: what the world reads there.
#include <gtest/gtest.h>

#include <rosta/rosta.hpp>
#include <tasc/differential_drive.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/names.hpp>
#include <tasc/sim/bus_cell.hpp>
#include <tasc/sim/world.hpp>

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace {

using namespace tasc;
using Rosta = tasc::tasks::rosta::Task;
using World = sim::SimulatedWorld<Rosta>;
using Cell = sim::BusCell<Rosta>;

// RoSta's cell with the joints in reverse order in the file and the F/T sensor's values bound.
const char* kCell = R"(backend: socketcan
canopen: {interface: vcan0}
cart: {wheel_radius: 0.1, track: 0.5}
drives:
  - {name: j6, coordinate: arm.q6, node_id: 6}
  - {name: j5, coordinate: arm.q5, node_id: 5}
  - {name: j4, coordinate: arm.q4, node_id: 4}
  - {name: j3, coordinate: arm.q3, node_id: 3}
  - {name: j2, coordinate: arm.q2, node_id: 2}
  - {name: j1, coordinate: arm.q1, node_id: 1}
  - {name: wl, wheel: left, node_id: 7}
  - {name: wr, wheel: right, node_id: 8}
sensors:
  - name: ft
    kind: canopen
    node_id: 20
    values:
      - {name: fz, cob_id: 0x194, byte: 0, type: INTEGER16, scale: 0.01}
      - {name: spare, cob_id: 0x194, byte: 2, type: INTEGER16}
measurements:
  a.force_z: {sensor: ft, value: fz}
)";

std::string error_of(const std::string& text) {
  try {
    World w;
    const hal::HalConfig c = hal::parse_hal_config(text, "cell.yaml");
    Cell cell(w, c);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}

TEST(BusCell, TheJointsAreBoundByNameInAnyOrderOfTheFile) {
  World w;
  const hal::HalConfig c = hal::parse_hal_config(kCell, "cell.yaml");
  Cell cell(w, c);
  std::vector<double> pos(8, 0.0);
  for (int j = 0; j < 6; ++j) pos[static_cast<size_t>(5 - j)] = 0.1 * (j + 1);  // file order: q6 .. q1
  cell.update(1'000'000'000, pos);
  for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(cell.q()[j], 0.1 * (j + 1)) << "arm.q" << j + 1;
}

TEST(BusCell, TheCartStartsAtTheWorldsStartPoseAndFollowsTheWheels) {
  World w;
  const hal::HalConfig c = hal::parse_hal_config(kCell, "cell.yaml");
  Cell cell(w, c);
  std::vector<double> pos(8, 0.0);
  pos[6] = 1.5, pos[7] = 1.5;  // the wheels' angles at power-on: not zero
  cell.update(1'000'000'000, pos);
  const Rosta::VectorQ& s = w.start();
  EXPECT_NEAR(cell.q()[Rosta::drive_x], s[Rosta::drive_x], 1e-12);
  EXPECT_NEAR(cell.q()[Rosta::drive_y], s[Rosta::drive_y], 1e-12);
  EXPECT_NEAR(cell.q()[Rosta::drive_psi], s[Rosta::drive_psi], 1e-12);
  // Both wheels 1 rad forward: the cart 0.1 m along its heading.
  pos[6] += 1.0, pos[7] += 1.0;
  cell.update(1'100'000'000, pos);
  const auto w0 = world_pose_from_cart_coordinates(s[Rosta::drive_x], s[Rosta::drive_y], s[Rosta::drive_psi]);
  const auto w1 = world_pose_from_cart_coordinates(cell.q()[Rosta::drive_x], cell.q()[Rosta::drive_y],
                                                   cell.q()[Rosta::drive_psi]);
  EXPECT_NEAR(w1[0] - w0[0], 0.1 * std::cos(w0[2]), 1e-9);
  EXPECT_NEAR(w1[1] - w0[1], 0.1 * std::sin(w0[2]), 1e-9);
  EXPECT_NEAR(w1[2], w0[2], 1e-12);
}

TEST(BusCell, TheReadingsAreTheWorldsAtTheTrueChiQ) {
  World w, reference;
  const hal::HalConfig c = hal::parse_hal_config(kCell, "cell.yaml");
  Cell cell(w, c);
  // The drives at the world's start pose (file order q6 .. q1; the wheels at 0).
  std::vector<double> pos(8, 0.0);
  for (int j = 0; j < 6; ++j) pos[static_cast<size_t>(5 - j)] = w.start()[j];
  ASSERT_TRUE(cell.update(2'000'000'000, pos));
  Rosta::VectorZ z;
  std::array<bool, Rosta::nz> valid{};
  ASSERT_TRUE(reference.measure_now(reference.start(), z, valid));
  const int fz = cell.measurement_of("ft", "fz");
  ASSERT_EQ(fz, names::measurement(Rosta::info(), "a.force_z"));
  EXPECT_EQ(cell.measurement_of("ft", "spare"), -1) << "a value bound to nothing";
  for (int i = 0; i < Rosta::nz; ++i) {
    const auto r = cell.reading(i);
    EXPECT_EQ(r.valid, valid[static_cast<size_t>(i)])
        << Rosta::info().measurements[static_cast<size_t>(i)].name;
    if (r.valid) {
      EXPECT_NEAR(r.value, z[i], 1e-12) << Rosta::info().measurements[static_cast<size_t>(i)].name;
    }
    EXPECT_EQ(r.stamp_ns, 2'000'000'000) << "no sensor timing: captured now";
  }
}

TEST(BusCell, BindingErrorsNameTheFileLineAndField) {
  EXPECT_EQ(error_of(replaced(kCell, "coordinate: arm.q6", "coordinate: arm.q9")),
            "cell.yaml:5:1: error: field 'drives[0].coordinate': task 'rosta' has no robot coordinate named "
            "'arm.q9'");
  EXPECT_EQ(
      error_of(replaced(kCell, "a.force_z: {sensor: ft, value: fz}", "a.force: {sensor: ft, value: fz}")),
      "cell.yaml:21:1: error: field 'measurements.a.force': task 'rosta' has no measurement named 'a.force'");
}

}  // namespace
