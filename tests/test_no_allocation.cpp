// The fixed-size Task API (what the real-time cycle calls) never touches the heap:
// l, h, z and every Jacobian, over many calls, counted by the replaced global allocation
// functions of tasc_test_support, and once more under Eigen's EIGEN_RUNTIME_NO_MALLOC.
//
// This target is compiled with EIGEN_RUNTIME_NO_MALLOC. Eigen reports a forbidden
// allocation through eigen_assert, which NDEBUG (the Release build) turns off, so this file
// routes eigen_assert to a counter before any Eigen header is seen.
#include <cstdio>

namespace tasc_test {
int g_eigen_assert_failures = 0;
void eigen_assert_failed(const char* condition, const char* file, int line) {
  ++g_eigen_assert_failures;
  std::fprintf(stderr, "eigen_assert failed: %s (%s:%d)\n", condition, file, line);
}
}  // namespace tasc_test
#define eigen_assert(x) \
  ((x) ? static_cast<void>(0) : ::tasc_test::eigen_assert_failed(#x, __FILE__, __LINE__))

#include <gtest/gtest.h>
#include <rosta/rosta.hpp>
#include <tripod_laser/tripod_laser.hpp>

#include <Eigen/Core>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>
#include <thread>
#include <vector>

#include <tasc/realtime/allocation_counter.hpp>
#include "support/task_test_util.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "test_no_allocation must be compiled with EIGEN_RUNTIME_NO_MALLOC"
#endif

namespace {

using tasc::realtime::AllocationCounts;
using tasc::realtime::AllocationGuard;
using tasc::realtime::do_not_optimize;

// ----- the counter itself ------------------------------------------------------------------

TEST(AllocationCounter, SeesVectorPushBack) {
  AllocationCounts c;
  {
    AllocationGuard guard;
    std::vector<int> v;
    v.push_back(1);
    do_not_optimize(v.data());
    c = guard.counts();
  }
  EXPECT_GT(c.allocations, 0);
  EXPECT_GE(c.bytes, sizeof(int));
}

TEST(AllocationCounter, SeesMallocCallocReallocAndFree) {
  AllocationCounts c;
  {
    AllocationGuard guard;
    void* p = std::malloc(64);
    do_not_optimize(p);
    c = guard.counts();
    std::free(p);
  }
  EXPECT_EQ(c.allocations, 1);
  EXPECT_EQ(c.bytes, 64u);
  {
    AllocationGuard guard;
    void* p = std::calloc(4, 16);
    do_not_optimize(p);
    p = std::realloc(p, 256);
    do_not_optimize(p);
    std::free(p);
    c = guard.counts();
  }
  EXPECT_EQ(c.allocations, 2);
  EXPECT_EQ(c.deallocations, 1);
}

struct alignas(64) Overaligned {
  double x[8];
};

TEST(AllocationCounter, SeesEveryOperatorNewVariant) {
  AllocationCounts c;
  {
    AllocationGuard guard;
    auto* a = new int(1);
    do_not_optimize(a);
    delete a;
    auto* b = new int[8];
    do_not_optimize(b);
    delete[] b;
    auto* n = new (std::nothrow) int(2);
    do_not_optimize(n);
    delete n;
    auto* nb = new (std::nothrow) int[3];
    do_not_optimize(nb);
    delete[] nb;
    auto* o = new Overaligned();
    do_not_optimize(o);
    delete o;
    auto* ob = new Overaligned[2];
    do_not_optimize(ob);
    delete[] ob;
    auto* on = new (std::nothrow) Overaligned();
    do_not_optimize(on);
    delete on;
    auto shared = std::make_shared<double>(3.0);  // allocator-based new
    do_not_optimize(shared.get());
    shared.reset();
    c = guard.counts();
  }
  EXPECT_EQ(c.allocations, 8);
  EXPECT_EQ(c.deallocations, 8);
}

TEST(AllocationCounter, CountsOnlyInsideTheGuardAndOnlyItsThread) {
  EXPECT_FALSE(tasc::realtime::counting_allocations());

  std::atomic<int> stage{0};
  long worker_count = -1;
  std::thread worker([&] {
    while (stage.load() != 1) std::this_thread::yield();
    {
      AllocationGuard own;
      std::vector<double> v(1000, 1.0);
      do_not_optimize(v.data());
      worker_count = own.allocations();
    }
    std::vector<double> unguarded(1000, 1.0);
    do_not_optimize(unguarded.data());
    stage.store(2);
  });
  AllocationCounts main_counts;
  {
    AllocationGuard guard;
    EXPECT_TRUE(tasc::realtime::counting_allocations());
    stage.store(1);
    while (stage.load() != 2) std::this_thread::yield();
    main_counts = guard.counts();
    {
      AllocationGuard nested;
      void* p = std::malloc(8);
      do_not_optimize(p);
      std::free(p);
      EXPECT_EQ(nested.allocations(), 1);
    }
    EXPECT_EQ(guard.allocations(), main_counts.allocations + 1) << "the outer guard sees the nested one's";
    {
      tasc::realtime::AllocationPause pause;
      EXPECT_FALSE(tasc::realtime::counting_allocations());
      std::vector<int> paused(10);
      do_not_optimize(paused.data());
    }
    EXPECT_EQ(guard.allocations(), main_counts.allocations + 1) << "nothing counted while paused";
  }
  worker.join();
  EXPECT_FALSE(tasc::realtime::counting_allocations());
  EXPECT_EQ(main_counts.allocations, 0) << "another thread's allocations leaked into this thread's count";
  EXPECT_GT(worker_count, 0);
}

// ----- the task API --------------------------------------------------------------------------

/// Every function of the fixed-size API, `calls` times, at configurations that move a
/// little each call (so nothing is hoisted out of the loop).
template <class Task>
struct Workspace {
  typename Task::VectorP P = Task::default_parameters();
  typename Task::VectorQ q0 = tasc::test::nominal_q<Task>(), q = q0;
  typename Task::VectorU u = tasc::test::nominal_u<Task>();
  typename Task::VectorF f = tasc::test::nominal_f<Task>();
  typename Task::VectorL l;
  typename Task::LoopJacobians J;
  typename Task::FeatureBlocks Lf;
  typename Task::VectorY y;
  typename Task::OutputJacobians F;
  typename Task::VectorZ z;
  typename Task::MeasurementJacobians H;
  double checksum = 0;
  bool direct_ok = true;

  void run(int calls) {
    for (int k = 0; k < calls; ++k) {
      for (int i = 0; i < Task::nq; ++i) q[i] = q0[i] + 1e-4 * ((k + i) % 7 - 3);
      direct_ok = Task::features_direct(P, q, u, f) && direct_ok;
      Task::loop_constraints(P, q, f, u, l);
      checksum += l[0];
      Task::loop_jacobians(P, q, f, u, l, J);
      checksum += J.Lq(0, 0) + J.Lu(0, 0) + J.Lf[0](0, 0);
      Task::feature_jacobians(P, q, f, u, l, Lf);
      checksum += Lf[0](0, 0);
      Task::outputs(P, q, f, y);
      Task::output_jacobians(P, q, f, y, F);
      checksum += y[0] + F.dq(0, 0) + F.df(0, 0);
      Task::measurements(P, q, f, z);
      Task::measurement_jacobians(P, q, f, z, H);
      checksum += z[0] + H.dq(0, 0) + H.df(0, 0);
      do_not_optimize(checksum);
    }
  }
};

template <class Task>
void expect_no_heap_traffic() {
  SCOPED_TRACE(Task::name);
  auto ws = std::make_unique<Workspace<Task>>();  // set up (and allocate) outside the guard
  ws->run(1);                                     // first call outside too (static init, if any)
  AllocationCounts c;
  {
    AllocationGuard guard;
    ws->run(5000);
    c = guard.counts();
  }
  EXPECT_EQ(c.allocations, 0) << c.bytes << " bytes";
  EXPECT_EQ(c.deallocations, 0);
  EXPECT_TRUE(ws->direct_ok);
  EXPECT_TRUE(std::isfinite(ws->checksum));
}

TEST(NoAllocation, RostaFixedSizeApi) {
  expect_no_heap_traffic<tasc::tasks::rosta::Task>();
}
TEST(NoAllocation, TripodLaserFixedSizeApi) {
  expect_no_heap_traffic<tasc::tasks::tripod_laser::Task>();
}

TEST(NoAllocation, WorkspaceOnTheStackToo) {
  using Task = tasc::tasks::rosta::Task;
  AllocationCounts c;
  double checksum = 0;
  {
    AllocationGuard guard;
    Workspace<Task> ws;  // construction of the fixed-size containers included
    ws.run(100);
    checksum = ws.checksum;
    c = guard.counts();
  }
  EXPECT_EQ(c.allocations, 0);
  EXPECT_TRUE(std::isfinite(checksum));
}

// ----- the same under Eigen's own check -----------------------------------------------------

class EigenNoMalloc : public ::testing::Test {
 protected:
  void SetUp() override { tasc_test::g_eigen_assert_failures = 0; }
  void TearDown() override { Eigen::internal::set_is_malloc_allowed(true); }
};

TEST_F(EigenNoMalloc, CheckIsActiveInThisBuild) {
  Eigen::internal::set_is_malloc_allowed(false);
  EXPECT_FALSE(Eigen::internal::is_malloc_allowed());
  {
    Eigen::VectorXd dynamic(32);  // a heap allocation Eigen must flag
    do_not_optimize(dynamic.data());
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(tasc_test::g_eigen_assert_failures, 0) << "EIGEN_RUNTIME_NO_MALLOC is not in effect";
}

template <class Task>
void expect_no_eigen_malloc() {
  SCOPED_TRACE(Task::name);
  auto ws = std::make_unique<Workspace<Task>>();
  Eigen::internal::set_is_malloc_allowed(false);
  ws->run(1000);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(tasc_test::g_eigen_assert_failures, 0);
  EXPECT_TRUE(ws->direct_ok);
}

TEST_F(EigenNoMalloc, RostaFixedSizeApi) {
  expect_no_eigen_malloc<tasc::tasks::rosta::Task>();
}
TEST_F(EigenNoMalloc, TripodLaserFixedSizeApi) {
  expect_no_eigen_malloc<tasc::tasks::tripod_laser::Task>();
}

}  // namespace
