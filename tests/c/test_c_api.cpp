// The C API from C++: errors with their messages, state and setters, and no heap
// allocation in tasc_kernel_step over thousands of cycles of the simulated cell.
#include <gtest/gtest.h>
#include <tasc/tasc.h>
#include <tasc/realtime/allocation_counter.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

struct Loop {
  tasc_kernel* k = nullptr;
  tasc_sim* sim = nullptr;
  tasc_dimensions d{};
  std::vector<double> q, z, y, cmd;
  std::vector<unsigned char> valid;

  explicit Loop(const char* task, const char* estimate = "default") {
    tasc_kernel_settings ks;
    tasc_kernel_settings_init(&ks);
    ks.estimate = estimate;
    EXPECT_EQ(tasc_kernel_create(task, &ks, &k), TASC_OK) << tasc_last_error();
    EXPECT_EQ(tasc_sim_create(task, nullptr, &sim), TASC_OK) << tasc_last_error();
    EXPECT_EQ(tasc_kernel_dimensions(k, &d), TASC_OK);
    q.resize(static_cast<size_t>(d.nq));
    z.resize(static_cast<size_t>(d.nz));
    valid.resize(static_cast<size_t>(d.nz));
    y.resize(static_cast<size_t>(d.ny));
    cmd.resize(static_cast<size_t>(d.na));
    EXPECT_EQ(tasc_sim_targets(sim, y.data()), TASC_OK);
    EXPECT_EQ(tasc_sim_read(sim, q.data(), z.data(), valid.data()), TASC_OK);
    EXPECT_EQ(tasc_kernel_start(k, q.data(), y.data()), TASC_OK) << tasc_last_error();
  }
  ~Loop() {
    tasc_kernel_destroy(k);
    tasc_sim_destroy(sim);
  }
  // One cycle; statuses summed so that the caller asserts outside any allocation guard.
  int cycle(tasc_cycle_report* r) {
    int bad = 0;
    bad += tasc_sim_read(sim, q.data(), z.data(), valid.data()) != TASC_OK;
    bad += tasc_kernel_step(k, q.data(), z.data(), valid.data(), 1e-3, cmd.data(), r) != TASC_OK;
    bad += tasc_sim_write(sim, cmd.data(), 1e-3) != TASC_OK;
    return bad;
  }
};

TEST(CApi, TasksAndDimensions) {
  ASSERT_GE(tasc_task_count(), 2);
  EXPECT_STREQ(tasc_task_name(0), "rosta");
  EXPECT_EQ(tasc_task_name(-1), nullptr);
  EXPECT_EQ(tasc_task_name(tasc_task_count()), nullptr);
  Loop l("rosta");
  EXPECT_EQ(l.d.nq, 9);
  EXPECT_EQ(l.d.nf, 24);
  EXPECT_EQ(l.d.nu, 30);
  EXPECT_EQ(l.d.ny, 11);
  EXPECT_EQ(l.d.na, 8);
  EXPECT_EQ(l.d.nloops, 4);
  EXPECT_STREQ(tasc_kernel_name(l.k, TASC_OUTPUT, 0), "a.force_z");
  EXPECT_EQ(tasc_kernel_name(l.k, TASC_OUTPUT, 11), nullptr);
  int i = -1;
  EXPECT_EQ(tasc_kernel_index(l.k, TASC_MEASUREMENT, "d.range", &i), TASC_OK);
  EXPECT_EQ(i, 7);
  tasc_output_info o;
  EXPECT_EQ(tasc_kernel_output_info(l.k, 7, &o), TASC_OK);
  EXPECT_STREQ(o.name, "d.range");
  EXPECT_EQ(o.measurement, 7);
  EXPECT_GT(o.tolerance, 0);
}

TEST(CApi, ErrorsNameWhatWasWrong) {
  tasc_kernel* k = reinterpret_cast<tasc_kernel*>(1);
  EXPECT_EQ(tasc_kernel_create("nosuchtask", nullptr, &k), TASC_ERROR_UNKNOWN_NAME);
  EXPECT_EQ(k, nullptr);
  EXPECT_NE(std::string(tasc_last_error()).find("unknown task 'nosuchtask' (compiled tasks: rosta"),
            std::string::npos)
      << tasc_last_error();
  EXPECT_EQ(tasc_kernel_create("rosta", nullptr, nullptr), TASC_ERROR_INVALID_ARGUMENT);

  tasc_kernel_settings ks;
  tasc_kernel_settings_init(&ks);
  ks.estimate = "tool, nosuchgroup";
  EXPECT_EQ(tasc_kernel_create("rosta", &ks, &k), TASC_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(tasc_last_error()).find("'nosuchgroup'"), std::string::npos) << tasc_last_error();
  ks.estimate = "default";
  ks.max_joint_velocity = -1;
  EXPECT_EQ(tasc_kernel_create("rosta", &ks, &k), TASC_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(tasc_last_error()).find("limits must be > 0"), std::string::npos)
      << tasc_last_error();

  ASSERT_EQ(tasc_kernel_create("rosta", nullptr, &k), TASC_OK);
  std::vector<double> q(9, 0.0), z(11, 0.0), cmd(8, 1.0);
  std::vector<unsigned char> valid(11, 1);
  EXPECT_EQ(tasc_kernel_step(k, q.data(), z.data(), valid.data(), 1e-3, cmd.data(), nullptr),
            TASC_ERROR_NOT_STARTED);
  for (double c : cmd) EXPECT_EQ(c, 0.0);
  int i = 0;
  EXPECT_EQ(tasc_kernel_index(k, TASC_OUTPUT, "b.w", &i), TASC_ERROR_UNKNOWN_NAME);
  EXPECT_STREQ(tasc_last_error(), "task 'rosta' has no output named 'b.w'");
  EXPECT_EQ(tasc_kernel_set_parameter(k, "nope", 1.0), TASC_ERROR_UNKNOWN_NAME);
  EXPECT_EQ(tasc_kernel_set_parameter(k, "tool_length", 1.0), TASC_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(tasc_last_error()).find("is constant"), std::string::npos);
  EXPECT_EQ(tasc_kernel_set_parameter(k, "cart.wheel_radius", 0.0), TASC_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(tasc_last_error()).find("outside"), std::string::npos) << tasc_last_error();
  EXPECT_EQ(tasc_kernel_set_gain(k, 11, 1.0), TASC_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(tasc_kernel_set_gain(k, 0, std::nan("")), TASC_ERROR_INVALID_ARGUMENT);
  std::vector<double> f(23);
  EXPECT_EQ(tasc_kernel_state(k, TASC_STATE_FEATURES, f.data(), 23), TASC_ERROR_INVALID_ARGUMENT);
  EXPECT_STREQ(tasc_last_error(), "tasc_kernel_state: this state has 24 entries, the buffer 23");
  q[3] = std::numeric_limits<double>::infinity();
  std::vector<double> y(11, 0.0);
  EXPECT_EQ(tasc_kernel_start(k, q.data(), y.data()), TASC_ERROR_NON_FINITE);
  EXPECT_NE(std::string(tasc_last_error()).find("chi_q[3]"), std::string::npos) << tasc_last_error();
  tasc_kernel_destroy(k);
  tasc_kernel_destroy(nullptr);
}

TEST(CApi, NonFiniteMeasurementLatchesAFaultAndZeroCommands) {
  Loop l("rosta");
  tasc_cycle_report r;
  for (int k = 0; k < 50; ++k) ASSERT_EQ(l.cycle(&r), 0) << tasc_last_error();
  double moving = 0;
  for (double c : l.cmd) moving += std::abs(c);
  EXPECT_GT(moving, 0);
  ASSERT_EQ(tasc_sim_read(l.sim, l.q.data(), l.z.data(), l.valid.data()), TASC_OK);
  ASSERT_TRUE(l.valid[0]);  // a.force_z: in contact, so the NaN is a seen value
  l.z[0] = std::nan("");
  EXPECT_EQ(tasc_kernel_step(l.k, l.q.data(), l.z.data(), l.valid.data(), 1e-3, l.cmd.data(), &r),
            TASC_ERROR_FAULT);
  EXPECT_EQ(r.faults, TASC_FAULT_NON_FINITE_INPUT);
  EXPECT_NE(std::string(tasc_last_error()).find("non-finite input"), std::string::npos) << tasc_last_error();
  for (double c : l.cmd) EXPECT_EQ(c, 0.0);
  // Latched: a good cycle still commands zero until the reset.
  ASSERT_EQ(tasc_sim_read(l.sim, l.q.data(), l.z.data(), l.valid.data()), TASC_OK);
  EXPECT_EQ(tasc_kernel_step(l.k, l.q.data(), l.z.data(), l.valid.data(), 1e-3, l.cmd.data(), &r),
            TASC_ERROR_FAULT);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_EQ(r.latched, TASC_FAULT_NON_FINITE_INPUT);
  for (double c : l.cmd) EXPECT_EQ(c, 0.0);
  EXPECT_EQ(tasc_kernel_reset_faults(l.k), TASC_OK);
  EXPECT_EQ(tasc_kernel_step(l.k, l.q.data(), l.z.data(), l.valid.data(), 1e-3, l.cmd.data(), &r), TASC_OK);
}

TEST(CApi, HugePeriodIsAFaultAndResetGivesAWorkingKernel) {
  // dt = 1e300 used to be accepted and to wreck the estimator for good.
  Loop l("rosta");
  tasc_cycle_report r;
  for (int k = 0; k < 20; ++k) ASSERT_EQ(l.cycle(&r), 0) << tasc_last_error();
  ASSERT_EQ(tasc_sim_read(l.sim, l.q.data(), l.z.data(), l.valid.data()), TASC_OK);
  for (double bad : {1e300, 1e9, 0.05}) {
    EXPECT_EQ(tasc_kernel_step(l.k, l.q.data(), l.z.data(), l.valid.data(), bad, l.cmd.data(), &r),
              TASC_ERROR_FAULT)
        << bad;
    EXPECT_EQ(r.faults, TASC_FAULT_PERIOD) << bad;
    for (double c : l.cmd) EXPECT_EQ(c, 0.0);
    EXPECT_NE(std::string(tasc_last_error()).find("period out of range"), std::string::npos)
        << tasc_last_error();
    EXPECT_EQ(tasc_kernel_reset_faults(l.k), TASC_OK);
  }
  for (int k = 0; k < 20; ++k) ASSERT_EQ(l.cycle(&r), 0) << "cycle " << k << ": " << tasc_last_error();
  double moving = 0;
  for (double c : l.cmd) moving += std::abs(c);
  EXPECT_GT(moving, 0);
}

TEST(CApi, PeriodSettingWidensTheAcceptedStep) {
  tasc_kernel_settings s;
  tasc_kernel_settings_init(&s);
  EXPECT_EQ(s.period, 1e-3);
  s.period = 0.0;
  tasc_kernel* k = nullptr;
  EXPECT_EQ(tasc_kernel_create("rosta", &s, &k), TASC_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(tasc_last_error()).find("period"), std::string::npos) << tasc_last_error();
  s.period = std::nan("");
  EXPECT_EQ(tasc_kernel_create("rosta", &s, &k), TASC_ERROR_INVALID_ARGUMENT);
}

TEST(CApi, StateAndSetters) {
  Loop l("rosta");
  tasc_cycle_report r;
  for (int k = 0; k < 10; ++k) ASSERT_EQ(l.cycle(&r), 0) << tasc_last_error();
  std::vector<double> P(static_cast<size_t>(l.d.np)), yd(static_cast<size_t>(l.d.ny));
  ASSERT_EQ(tasc_kernel_state(l.k, TASC_STATE_PARAMETERS, P.data(), l.d.np), TASC_OK);
  ASSERT_EQ(tasc_kernel_set_parameter(l.k, "cart.wheel_radius", 0.11), TASC_OK);
  ASSERT_EQ(tasc_kernel_state(l.k, TASC_STATE_PARAMETERS, P.data(), l.d.np), TASC_OK);
  EXPECT_EQ(P[0], 0.11);
  ASSERT_EQ(tasc_kernel_state(l.k, TASC_STATE_REFERENCE, yd.data(), l.d.ny), TASC_OK);
  for (int i = 0; i < l.d.ny; ++i) EXPECT_EQ(yd[static_cast<size_t>(i)], l.y[static_cast<size_t>(i)]);
  // Output weight 0 switches a constraint off: one output fewer is active.
  const int before = r.active_outputs;
  ASSERT_EQ(tasc_kernel_set_output_weight(l.k, 8, 0.0), TASC_OK);
  ASSERT_EQ(l.cycle(&r), 0);
  EXPECT_EQ(r.active_outputs, before - 1);
  // Gain 0 everywhere: no output error drives the robot, the commands ramp down to zero
  // (within the acceleration limit, 10 rad/s^2 joints, 20 rad/s^2 wheels).
  for (int i = 0; i < l.d.ny; ++i) ASSERT_EQ(tasc_kernel_set_gain(l.k, i, 0.0), TASC_OK);
  ASSERT_EQ(l.cycle(&r), 0);
  double first = 0;
  for (double c : l.cmd) first += std::abs(c);
  EXPECT_GT(first, 1e-3);
  for (int k = 0; k < 300; ++k) ASSERT_EQ(l.cycle(&r), 0);
  for (double c : l.cmd) EXPECT_NEAR(c, 0.0, 1e-12);
}

// tasc_kernel_step_aged: each reading's age and whether it is new. A reading older than the
// kernel's max measurement age (0.2 s) is not used; the report's stale count says so.
TEST(CApi, AnOldMeasurementIsNotUsedAndTheReportSaysSo) {
  Loop l("rosta");
  tasc_cycle_report r;
  for (int k = 0; k < 50; ++k) ASSERT_EQ(l.cycle(&r), 0) << tasc_last_error();
  const auto nz = static_cast<size_t>(l.d.nz);
  int cu = -1, cv = -1;
  ASSERT_EQ(tasc_kernel_index(l.k, TASC_MEASUREMENT, "c.u", &cu), TASC_OK);
  ASSERT_EQ(tasc_kernel_index(l.k, TASC_MEASUREMENT, "c.v", &cv), TASC_OK);
  std::vector<double> age(nz, 0.0);
  std::vector<unsigned char> fresh(nz, 1);
  const auto step = [&](const double* a, const unsigned char* f) {
    EXPECT_EQ(tasc_sim_read(l.sim, l.q.data(), l.z.data(), l.valid.data()), TASC_OK);
    r.stale = -1;  // written by every step
    const tasc_status st =
        tasc_kernel_step_aged(l.k, l.q.data(), l.z.data(), l.valid.data(), a, f, 1e-3, l.cmd.data(), &r);
    EXPECT_EQ(tasc_sim_write(l.sim, l.cmd.data(), 1e-3), TASC_OK);
    return st;
  };
  // No ages (NULL) and ages 0: every reading new and used.
  ASSERT_EQ(step(nullptr, nullptr), TASC_OK) << tasc_last_error();
  EXPECT_EQ(r.stale, 0);
  ASSERT_EQ(step(age.data(), fresh.data()), TASC_OK) << tasc_last_error();
  EXPECT_EQ(r.stale, 0);
  const int all_active = r.active_outputs;
  ASSERT_TRUE(l.valid[static_cast<size_t>(cu)] && l.valid[static_cast<size_t>(cv)]) << "c in view";
  // The camera point c half a second old: older than 0.2 s, its two outputs drop out.
  age[static_cast<size_t>(cu)] = age[static_cast<size_t>(cv)] = 0.5;
  for (int k = 0; k < 300; ++k) {  // also once the history is long (256 cycles)
    ASSERT_EQ(step(age.data(), fresh.data()), TASC_OK) << tasc_last_error();
    ASSERT_EQ(r.stale, 2) << "cycle " << k;
    ASSERT_EQ(r.faults, 0u) << "too old is not a fault";
  }
  EXPECT_EQ(r.active_outputs, all_active - 2);
  // 20 ms old: used once the kernel's history reaches back that far (it starts with the first
  // aged reading; the half-second ones were never within reach).
  age[static_cast<size_t>(cu)] = age[static_cast<size_t>(cv)] = 0.020;
  int used_from = -1;
  for (int k = 0; k < 300 && used_from < 0; ++k) {
    ASSERT_EQ(step(age.data(), fresh.data()), TASC_OK) << tasc_last_error();
    if (r.stale == 0) used_from = k;
  }
  EXPECT_GE(used_from, 0) << "a 20 ms old reading is used";
  EXPECT_LE(used_from, 25);
  EXPECT_EQ(r.active_outputs, all_active);
  // The old call: no ages, nothing stale (its report's stale is written too).
  ASSERT_EQ(tasc_sim_read(l.sim, l.q.data(), l.z.data(), l.valid.data()), TASC_OK);
  r.stale = -1;
  ASSERT_EQ(tasc_kernel_step(l.k, l.q.data(), l.z.data(), l.valid.data(), 1e-3, l.cmd.data(), &r), TASC_OK);
  EXPECT_EQ(r.stale, 0);
  // Held samples (not new): the controller uses them, the estimator does not.
  std::fill(age.begin(), age.end(), 0.0);
  ASSERT_EQ(step(age.data(), fresh.data()), TASC_OK);
  EXPECT_GT(r.estimator_used, 0);
  std::fill(fresh.begin(), fresh.end(), 0);
  ASSERT_EQ(step(age.data(), fresh.data()), TASC_OK);
  EXPECT_EQ(r.estimator_used, 0) << "no new sample";
  EXPECT_EQ(r.active_outputs, all_active) << "held samples still control";
}

TEST(CApi, ABadAgeIsRefusedNamingItsMeasurement) {
  Loop l("rosta");
  tasc_cycle_report r;
  for (int k = 0; k < 20; ++k) ASSERT_EQ(l.cycle(&r), 0) << tasc_last_error();
  std::vector<double> age(static_cast<size_t>(l.d.nz), 0.0);
  struct Case {
    double age;
    tasc_status status;
    const char* text;
  };
  for (const Case& c : {Case{std::nan(""), TASC_ERROR_NON_FINITE, "age[5] (measurement c.u) is nan"},
                        Case{INFINITY, TASC_ERROR_NON_FINITE, "age[5] (measurement c.u) is inf"},
                        Case{-0.001, TASC_ERROR_INVALID_ARGUMENT, "age[5] (measurement c.u) is -0.001"}}) {
    age[5] = c.age;
    std::fill(l.cmd.begin(), l.cmd.end(), 1.0);
    EXPECT_EQ(tasc_kernel_step_aged(l.k, l.q.data(), l.z.data(), l.valid.data(), age.data(), nullptr, 1e-3,
                                    l.cmd.data(), &r),
              c.status);
    EXPECT_NE(std::string(tasc_last_error())
                  .find(std::string("tasc_kernel_step_aged: ") + c.text + ": an age is finite seconds >= 0"),
              std::string::npos)
        << tasc_last_error();
    for (double v : l.cmd) EXPECT_EQ(v, 0.0) << "commands zero";
  }
  // Refused before the kernel ran: nothing latched, the next good cycle runs.
  age[5] = 0;
  ASSERT_EQ(tasc_sim_read(l.sim, l.q.data(), l.z.data(), l.valid.data()), TASC_OK);
  EXPECT_EQ(tasc_kernel_step_aged(l.k, l.q.data(), l.z.data(), l.valid.data(), age.data(), nullptr, 1e-3,
                                  l.cmd.data(), &r),
            TASC_OK)
      << tasc_last_error();
  EXPECT_EQ(r.latched, 0u);
  EXPECT_EQ(tasc_kernel_step_aged(nullptr, l.q.data(), l.z.data(), l.valid.data(), age.data(), nullptr, 1e-3,
                                  l.cmd.data(), &r),
            TASC_ERROR_INVALID_ARGUMENT);
  EXPECT_STREQ(tasc_last_error(), "tasc_kernel_step_aged: NULL argument");
}

TEST(CApi, StepDoesNotAllocate) {
  for (const char* task : {"rosta", "tripod_laser"}) {
    Loop l(task);
    tasc_cycle_report r;
    for (int k = 0; k < 100; ++k) ASSERT_EQ(l.cycle(&r), 0) << tasc_last_error();  // warm up
    std::vector<double> age(static_cast<size_t>(l.d.nz), 0.0);
    for (int i = 0; i < std::min(4, l.d.nz); ++i) age[static_cast<size_t>(i)] = 0.020;
    long bad = 0;
    tasc::realtime::AllocationCounts n;
    {
      tasc::realtime::AllocationGuard guard;
      for (int k = 0; k < 5000; ++k) {
        bad += tasc_sim_read(l.sim, l.q.data(), l.z.data(), l.valid.data()) != TASC_OK;
        tasc::realtime::AllocationGuard step_only;
        if (k % 2)  // every other cycle with ages (20 ms, the camera's)
          bad += tasc_kernel_step_aged(l.k, l.q.data(), l.z.data(), l.valid.data(), age.data(), nullptr, 1e-3,
                                       l.cmd.data(), &r) != TASC_OK;
        else
          bad += tasc_kernel_step(l.k, l.q.data(), l.z.data(), l.valid.data(), 1e-3, l.cmd.data(), &r) !=
                 TASC_OK;
        n.allocations += step_only.counts().allocations;
        n.deallocations += step_only.counts().deallocations;
        bad += tasc_sim_write(l.sim, l.cmd.data(), 1e-3) != TASC_OK;
      }
    }
    EXPECT_EQ(bad, 0) << task;
    EXPECT_EQ(n.allocations, 0) << task;
    EXPECT_EQ(n.deallocations, 0) << task;
    EXPECT_GT(r.estimator_used, 0) << task << ": the estimator ran in these cycles";
  }
}

// The counter really counts through the C API's allocating calls (the test above can fail).
TEST(CApi, AllocationCounterSeesCreate) {
  long n = 0;
  tasc_kernel* k = nullptr;
  {
    tasc::realtime::AllocationGuard guard;
    tasc_kernel_create("rosta", nullptr, &k);
    n = guard.allocations();
  }
  EXPECT_GT(n, 0);
  tasc_kernel_destroy(k);
}

}  // namespace
