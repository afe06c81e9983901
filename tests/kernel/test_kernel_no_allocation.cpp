// The full kernel cycle (resolve chi_f, estimator update, re-resolve, controller solve,
// limits) does not touch the heap after start-up: counted by the replaced global
// allocation functions and by Eigen's own no-malloc check.
#include <gtest/gtest.h>

#include <tasc/realtime/allocation_counter.hpp>
#include "kernel_fixture.hpp"

namespace {

using namespace tasc;
using namespace tasc::test;
using tasc::realtime::AllocationGuard;

TEST(KernelNoAllocation, FullCycleWithEstimator) {
  RostaScene scene(0.05);
  auto kernel = scene.make_kernel(true);
  RostaKernel::VectorA cmd;
  // Warm-up outside the guard.
  ASSERT_EQ(kernel.step(scene.in, 1e-3, cmd).faults, 0u);
  RostaKernel::Inputs in = scene.in;
  long allocations = 0, failures = 0;
  {
    Eigen::internal::set_is_malloc_allowed(false);
    AllocationGuard guard;
    for (int k = 0; k < 5000; ++k) {
      in.q[k % 6] += 1e-6 * ((k & 1) ? 1 : -1);                            // a moving robot: Newton iterates
      in.valid[static_cast<size_t>(3 + (k / 500) % 4)] = (k % 700) > 100;  // sensors come and go
      const auto r = kernel.step(in, 1e-3, cmd);
      if (r.faults) ++failures;
    }
    allocations = guard.allocations();
    Eigen::internal::set_is_malloc_allowed(true);
  }
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(allocations, 0) << "the kernel cycle allocated";
}

TEST(KernelNoAllocation, TheCounterSeesAnAllocationInTheSameScope) {
  // Proves the check above can fail.
  long allocations = 0;
  {
    AllocationGuard guard;
    auto* p = new Rosta::LoopJacobians;  // what a careless cycle might do
    delete p;
    allocations = guard.allocations();
  }
  EXPECT_GE(allocations, 1);
}

}  // namespace
