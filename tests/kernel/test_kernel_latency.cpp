// Measurements older than the cycle (docs/kernel.md, "Measurement ages"): what the kernel
// does with a reading captured before the current cycle, and with a reading held between
// the frames of a slower sensor.
#include <gtest/gtest.h>
#include <rosta/rosta.hpp>
#include <tasc/model_history.hpp>
#include <tasc/sim/teaching.hpp>
#include <tasc/task_kernel.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <tasc/realtime/allocation_counter.hpp>

namespace {

using Rosta = tasc::tasks::rosta::Task;
using Kernel = tasc::TaskKernel<Rosta>;
using VectorQ = Rosta::VectorQ;
using VectorZ = Rosta::VectorZ;
using VectorU = Rosta::VectorU;
using VectorF = Rosta::VectorF;
constexpr int nz = Rosta::nz, ny = Rosta::ny, na = Kernel::na;
constexpr double kDt = 1e-3;  // 1 kHz, as `tasc run`

// ----- the true world of these tests ------------------------------------------------------
// As `tasc run` builds it (a small world of this file's own; the shared simulated world
// lives elsewhere): every chi_u a few mm / mrad away from its nominal value, the pressed,
// aligned pose (a.z = -5 mm) taught in that true world, the taught readings the references,
// the start away from the goal.
struct World {
  Rosta::VectorP P = Rosta::default_parameters();
  VectorU u_nominal = Kernel::nominal_uncertainty();
  VectorU u_true;
  VectorQ q_taught, q_start;
  Rosta::VectorY targets;

  World() {
    u_true = u_nominal;
    for (int i = 0; i < Rosta::nu; ++i) u_true[i] += 0.005 * std::sin(2.3 * i + 0.7);
    VectorQ q0;
    for (int i = 0; i < Rosta::nq; ++i) q0[i] = Rosta::info().robot[static_cast<size_t>(i)].nominal;
    Eigen::Matrix<double, 6, 1> fa = Eigen::Matrix<double, 6, 1>::Zero();
    fa[5] = -0.005;
    const auto t = tasc::sim::teach<Rosta>(P, q0, u_true, 0, fa, {0, 1, 2, 3, 4, 5});
    if (!t.ok) throw std::runtime_error("teaching failed");
    q_taught = t.q;
    for (int i = 0; i < ny; ++i) targets[i] = t.z[Rosta::output_measurement[static_cast<size_t>(i)]];
    q_start = q_taught;
    const double arm[6] = {0.06, -0.08, 0.1, 0.05, -0.08, 0.1};
    for (int i = 0; i < 6; ++i) q_start[i] += arm[i];
    q_start[Rosta::drive_x] += 0.15;
    q_start[Rosta::drive_y] += 0.1;
    q_start[Rosta::drive_psi] += 0.1;
  }

  /// What the sensors read at the true robot coordinates q (noise-free); outside a
  /// measurement's domain it reads 0 and not valid.
  void measure(const VectorQ& q, VectorZ& z, std::array<bool, nz>& valid) const {
    VectorF f = VectorF::Zero();
    if (!Rosta::features_direct(P, q, u_true, f)) throw std::runtime_error("no true features");
    Rosta::measurements(P, q, f, z);
    Rosta::measurement_domain(P, q, f, valid);
    for (int i = 0; i < nz; ++i)
      if (!valid[static_cast<size_t>(i)]) z[i] = 0;
  }

  /// `tasc run`'s kernel settings: K_p 2/s, its velocity and acceleration limits, the
  /// workpiece estimated (measurement std 0.1 tolerance).
  static Kernel::Settings settings(bool estimate = true) {
    Kernel::Settings s;
    s.gain.setConstant(2.0);
    for (int j = 0; j < na; ++j) {
      const bool wheel = j >= na - 2;
      s.max_velocity[j] = wheel ? 5.0 : 1.0;
      s.max_acceleration[j] = wheel ? 20.0 : 10.0;
    }
    s.estimate = estimate;
    if (estimate) {
      s.estimated_count = 6;
      for (int k = 0; k < 6; ++k) s.estimated[static_cast<size_t>(k)] = k;  // workpiece
    }
    s.estimator.initial_std = 0.02;
    for (int i = 0; i < nz; ++i)
      s.estimator.measurement_std[i] = 0.1 * Rosta::info().measurements[static_cast<size_t>(i)].tolerance;
    return s;
  }

  /// A kernel started at q, references at the taught targets.
  void start(Kernel& k, const VectorQ& q) const {
    VectorF f = VectorF::Zero();
    Rosta::features_direct(P, q, u_nominal, f);
    if (!k.start(q, f, targets)) throw std::runtime_error("kernel start failed");
    k.references().set_target(targets);
  }
};

const World& world() {
  static const World w;
  return w;
}

/// The velocity-controlled robot: chi_q' = S(chi_q) qa' over one period (S from the cycle).
void move(VectorQ& q, const Kernel& k, const Kernel::VectorA& cmd, double dt) {
  q.noalias() += k.controller().S() * cmd * dt;
}

// ----- ages 0 and every sample fresh: today's cycle, bit for bit ---------------------------
// A closed RoSta loop with the estimator and a camera occlusion, the kernel's inputs set as
// every caller set them before measurement ages existed. The numbers below were produced by
// this same scenario on main at 06d62a9 (before ages), in the Release build of this
// repository (GCC 12, x86-64). A deliberate change of the cycle's numbers renews them: the
// failure message lists the new ones.
std::vector<double> fingerprint_run() {
  const World& w = world();
  Kernel k(World::settings(true));
  VectorQ q = w.q_start;
  w.start(k, q);
  Kernel::Inputs in;
  Kernel::VectorA cmd;
  std::vector<double> out;
  const int record[] = {0, 1, 10, 100, 299, 300, 600, 601, 1499};
  for (int c = 0; c < 1500; ++c) {
    w.measure(q, in.z, in.valid);
    if (c >= 300 && c < 600)
      for (int i = 3; i < 5; ++i) in.valid[static_cast<size_t>(i)] = false;  // b occluded
    in.q = q;
    const auto r = k.step(in, kDt, cmd);
    if (r.faults) throw std::runtime_error("fault in the fingerprint run");
    if (std::find(std::begin(record), std::end(record), c) != std::end(record))
      for (int j = 0; j < na; ++j) out.push_back(cmd[j]);
    move(q, k, cmd, kDt);
  }
  for (int i = 0; i < 6; ++i) out.push_back(k.uncertainty_estimate()[i]);
  for (int i = 0; i < Rosta::nf; ++i) out.push_back(k.feature_estimate()[i]);
  return out;
}

const std::vector<double> kFingerprint = {
    -0x1.8e0cc2f02975fp-10, 0x1.8c23beaae434bp-10,  -0x1.f9529207538adp-10, -0x1.12a27761369c4p-11,
    0x1.90c57db4fe50dp-11,  -0x1.2f9a60a0a1096p-11, 0x1.07d3cfa47bfe9p-6,   0x1.47ae147ae147bp-6,
    -0x1.8e0ce496795c4p-9,  0x1.8c22885060149p-9,   -0x1.f950fd96e2448p-9,  -0x1.12a05131b308ap-10,
    0x1.90c760ae10a47p-10,  -0x1.2fb127352b1cp-10,  0x1.07d3ccf5a093ap-5,   0x1.47ae147ae147bp-5,
    -0x1.580f060e0e6b2p-6,  0x1.7b046a527c98dp-7,   -0x1.e0624fbb8f387p-7,  -0x1.ce47388cc8271p-8,
    0x1.82ef616b47afdp-7,   -0x1.e4a6825e2013p-9,   0x1.5dedb249374b5p-3,   0x1.c28f5c28f5c28p-3,
    -0x1.7b8d2283351p-3,    0x1.b522a2c06ba2ep-4,   -0x1.15223ddd163ddp-3,  -0x1.bc7a6bca43787p-5,
    0x1.b4c74cc27940cp-4,   -0x1.e8084782cc3a1p-4,  0x1.95bf3de5368d2p+0,   0x1.028f5c28f5c2cp+1,
    -0x1.680abbcc65e99p-3,  0x1.ded71bb29efdap-4,   -0x1.2cdc548513d3cp-3,  -0x1.c282b5d5759b1p-5,
    0x1.a40c1c1af961cp-4,   -0x1.1132e6f37b211p-2,  0x1.c4c676b50af7p+0,    0x1.1b024b6ffb4aep+1,
    -0x1.6a51ea252c3d3p-3,  0x1.d2870376e0e1dp-4,   -0x1.25252cfec94edp-3,  -0x1.c6589df8ff0a3p-5,
    0x1.a6016b00eb4c4p-4,   -0x1.0942441ba4a1p-2,   0x1.bfbb97c1ef605p+0,   0x1.1872ef4705885p+1,
    -0x1.c80809178ad2ap-4,  0x1.19e0211b376b8p-4,   -0x1.5c119bc82ea3ap-4,  -0x1.3d80abc87be76p-5,
    0x1.aab786c77e2d2p-5,   -0x1.eaa9485bf1d0bp-5,  0x1.d8783a4d2fb29p-1,   0x1.2c24f585aa78ep+0,
    -0x1.c3f4d025c82bap-4,  0x1.12d369fef8e3cp-4,   -0x1.535ec9e3d24edp-4,  -0x1.3a97b27056301p-5,
    0x1.af37b59c34ea9p-5,   -0x1.1e4a66bd55115p-4,  0x1.d9d8f9566b917p-1,   0x1.2ccb8544b9b9dp+0,
    -0x1.b95db3833883cp-7,  0x1.f9f77d62149c5p-11,  -0x1.f7041dceceacap-11, -0x1.cac670d974e9fp-8,
    0x1.59a41a48aef22p-7,   -0x1.697d3517eab96p-5,  0x1.42a515aec3c0bp-3,   0x1.99bd76efdb02ep-3,
    0x1.e425518e7a663p-8,   0x1.1d6c65d20ad28p-9,   -0x1.f70caef5be15ep-9,  0x1.b3e8834ace4bfp-7,
    -0x1.45aac4afcdd6cp-11, 0x1.5547dcd46073p-10,   -0x1.46b6fc69e18fp-7,   -0x1.22f4f8241fbcap-8,
    0x1.2711a92396813p-8,   -0x1.221d24d12348p-12,  -0x1.c3b70b297cec7p-10, -0x1.48d1533543d91p-8,
    -0x1.460f4c5926addp-7,  -0x1.25e1a7f55d39ep-8,  -0x1.24280465b2b37p-8,  0x1.51f3278442e57p-10,
    0x1.9678a9964f2cep-4,   0x1.f1dd15d054778p-3,   -0x1.460f4c5926addp-7,  -0x1.25e1a7f55d3abp-8,
    -0x1.24280465b2b39p-8,  -0x1.718f5fd27e084p-11, -0x1.9cae07a35b623p-4,  0x1.f3b08771159c2p-3,
    0x1.98fcbf2ef495ap-3,   -0x1.c994165a60e3cp-10, -0x1.46b6fc69e18eap-7,  -0x1.22f4f8241fbc3p-8,
    -0x1.918c2c6fb1064p+1,  0x1.2e0fe72b2a9b9p-2};

TEST(KernelLatency, AgesZeroAndFreshAreTodaysCycleBitForBit) {
  const std::vector<double> got = fingerprint_run();
  std::string listing;
  char b[40];
  for (double v : got) {
    std::snprintf(b, sizeof b, "%a, ", v);
    listing += b;
  }
  ASSERT_EQ(got.size(), kFingerprint.size()) << listing;
  int differ = 0, first = -1;
  for (size_t i = 0; i < got.size(); ++i)
    if (got[i] != kFingerprint[i]) first = differ++ == 0 ? static_cast<int>(i) : first;
  EXPECT_EQ(differ, 0) << "values differ, the first at " << first << "; the new values:\n" << listing;
}

// ----- the model history --------------------------------------------------------------------
using History = tasc::ModelHistory<2, 1>;

History::Entry entry(double t, double z0, double z1, double u) {
  History::Entry e;
  e.t = t;
  e.z << z0, z1;
  e.u << u;
  return e;
}

TEST(ModelHistory, InterpolatesBetweenTheCyclesAroundTheTime) {
  History h(4);
  EXPECT_EQ(h.capacity(), 4);
  h.push(1.0, History::VectorZ(10, 20), History::VectorU(1));
  h.push(2.0, History::VectorZ(20, 40), History::VectorU(3));
  const History::Entry now = entry(3.0, 40, 0, 5);
  History::VectorZ z;
  History::VectorU u;
  ASSERT_TRUE(h.at(1.25, now, z, u));
  EXPECT_DOUBLE_EQ(z[0], 12.5);
  EXPECT_DOUBLE_EQ(z[1], 25);
  EXPECT_DOUBLE_EQ(u[0], 1.5);
  // Between the last entry and the current cycle (not in the history yet).
  ASSERT_TRUE(h.at(2.5, now, z, u));
  EXPECT_DOUBLE_EQ(z[0], 30);
  EXPECT_DOUBLE_EQ(z[1], 20);
  EXPECT_DOUBLE_EQ(u[0], 4);
  // At an entry's own time and at now: exactly its values.
  ASSERT_TRUE(h.at(2.0, now, z, u));
  EXPECT_EQ(z, History::VectorZ(20, 40));
  ASSERT_TRUE(h.at(3.0, now, z, u));
  EXPECT_EQ(z, now.z);
  ASSERT_TRUE(h.at(1.0, now, z, u));
  EXPECT_EQ(z, History::VectorZ(10, 20));
  // Before the oldest entry or after now: no answer, nothing written.
  z.setConstant(-7);
  EXPECT_FALSE(h.at(0.999, now, z, u));
  EXPECT_FALSE(h.at(3.001, now, z, u));
  EXPECT_EQ(z, History::VectorZ(-7, -7));
  EXPECT_FALSE(h.reaches(0.5, 3.0));
  EXPECT_TRUE(h.reaches(1.0, 3.0));
}

TEST(ModelHistory, KeepsTheNewestCapacityEntries) {
  History h(3);
  for (int k = 1; k <= 5; ++k) h.push(k, History::VectorZ(k, -k), History::VectorU(10 * k));
  ASSERT_EQ(h.size(), 3);
  EXPECT_EQ(h.oldest(), 3.0);
  EXPECT_EQ(h[0].t, 3.0);
  EXPECT_EQ(h[2].t, 5.0);
  const History::Entry now = entry(6, 6, -6, 60);
  History::VectorZ z;
  History::VectorU u;
  EXPECT_FALSE(h.at(2.5, now, z, u)) << "the entries of t = 1 and 2 dropped out";
  // Every interval of the ring, after wrapping, is found by the binary search.
  for (double t : {3.0, 3.5, 4.25, 4.75, 5.5, 5.9}) {
    ASSERT_TRUE(h.at(t, now, z, u)) << t;
    EXPECT_DOUBLE_EQ(z[0], t) << t;
    EXPECT_DOUBLE_EQ(u[0], 10 * t) << t;
  }
  h.clear();
  EXPECT_EQ(h.size(), 0);
  EXPECT_FALSE(h.at(5.5, now, z, u));
  ASSERT_TRUE(h.at(6, now, z, u)) << "now itself needs no history";
}

TEST(ModelHistory, CapacityZeroAnswersOnlyForNow) {
  History h(0);
  h.push(1, History::VectorZ(1, 1), History::VectorU(1));
  EXPECT_EQ(h.size(), 0);
  History::VectorZ z;
  History::VectorU u;
  EXPECT_FALSE(h.at(1.5, entry(2, 0, 0, 0), z, u));
  EXPECT_TRUE(h.at(2, entry(2, 0, 0, 0), z, u));
}

// ----- the kernel with measurement ages -----------------------------------------------------
constexpr int kCamera = 3, kCameraCount = 4;  // b.u, b.v, c.u, c.v
const char* measurement_name(int i) {
  return Rosta::info().measurements[static_cast<size_t>(i)].name;
}

/// A kernel without the estimator at the taught pose (true world = model world: u nominal),
/// the world's readings there, run for `cycles` cycles with the camera's ages set to `age`.
struct StillScene {
  Rosta::VectorP P = Rosta::default_parameters();
  VectorQ q;
  Rosta::Task::VectorY targets;
  Kernel::Inputs in;

  StillScene() {
    const World& w = world();
    q = w.q_taught;
    VectorF f = VectorF::Zero();
    Rosta::features_direct(P, q, w.u_nominal, f);
    Rosta::measurements(P, q, f, in.z);
    Rosta::measurement_domain(P, q, f, in.valid);
    in.q = q;
    for (int i = 0; i < ny; ++i) targets[i] = in.z[Rosta::output_measurement[static_cast<size_t>(i)]];
  }
  Kernel make(Kernel::Settings s = World::settings(false)) const {
    Kernel k(s);
    VectorF f = VectorF::Zero();
    Rosta::features_direct(P, q, world().u_nominal, f);
    if (!k.start(q, f, targets)) throw std::runtime_error("start failed");
    k.references().set_target(targets);
    return k;
  }
  void set_camera_age(double age) {
    for (int i = kCamera; i < kCamera + kCameraCount; ++i) in.age[static_cast<size_t>(i)] = age;
  }
};

TEST(KernelLatency, InputsDefaultToAgeZeroAndFresh) {
  const Kernel::Inputs in;
  for (int i = 0; i < nz; ++i) {
    EXPECT_EQ(in.age[static_cast<size_t>(i)], 0.0);
    EXPECT_TRUE(in.fresh[static_cast<size_t>(i)]);
  }
  // While every age is 0 the kernel keeps no history (no model evaluation is added).
  StillScene scene;
  Kernel k = scene.make(World::settings(true));
  Kernel::VectorA cmd;
  for (int c = 0; c < 20; ++c) ASSERT_EQ(k.step(scene.in, kDt, cmd).faults, 0u);
  EXPECT_EQ(k.history().size(), 0);
  EXPECT_NEAR(k.time(), 20 * kDt, 1e-15);
}

TEST(KernelLatency, TheHistoryIsKeptFromTheFirstAgedMeasurementOn) {
  StillScene scene;
  Kernel k = scene.make();
  Kernel::VectorA cmd;
  for (int c = 0; c < 5; ++c) ASSERT_EQ(k.step(scene.in, kDt, cmd).faults, 0u);
  EXPECT_EQ(k.history().size(), 0);
  scene.set_camera_age(0.0105);
  auto r = k.step(scene.in, kDt, cmd);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_EQ(r.stale, kCameraCount) << "nothing to compare the first aged reading with";
  EXPECT_EQ(k.history().size(), 1);
  for (int c = 0; c < 9; ++c) EXPECT_EQ(k.step(scene.in, kDt, cmd).stale, kCameraCount) << c;
  EXPECT_EQ(k.history().size(), 10);
  // 10 cycles of history reach back 10 ms from the current cycle: 10.5 ms is still too old.
  EXPECT_EQ(k.step(scene.in, kDt, cmd).stale, kCameraCount);
  r = k.step(scene.in, kDt, cmd);  // now 11 ms reached
  EXPECT_EQ(r.stale, 0);
  EXPECT_EQ(r.faults, 0u);
  for (int i = kCamera; i < kCamera + kCameraCount; ++i)
    EXPECT_TRUE(k.output_active()[static_cast<size_t>(i)]) << measurement_name(i);
  // The history times are the kernel's: the sum of the periods.
  EXPECT_EQ(k.history()[k.history().size() - 1].t, k.time());
  // start() starts it afresh.
  VectorF f = VectorF::Zero();
  Rosta::features_direct(scene.P, scene.q, world().u_nominal, f);
  ASSERT_TRUE(k.start(scene.q, f, scene.targets));
  EXPECT_EQ(k.history().size(), 0);
  EXPECT_EQ(k.step(scene.in, kDt, cmd).stale, kCameraCount);
}

TEST(KernelLatency, TooOldIsInvalidNotAFault) {
  StillScene scene;
  Kernel::Settings s = World::settings(false);
  s.max_measurement_age = 0.05;
  s.history_length = 100;
  Kernel k = scene.make(s);
  Kernel::VectorA cmd;
  scene.set_camera_age(0.02);
  for (int c = 0; c < 100; ++c) ASSERT_EQ(k.step(scene.in, kDt, cmd).faults, 0u);
  auto r = k.step(scene.in, kDt, cmd);
  EXPECT_EQ(r.stale, 0);
  const int all_active = r.active_outputs;
  EXPECT_EQ(all_active, ny);
  // Older than max_measurement_age (the history reaches 99 ms): the camera drops out.
  scene.set_camera_age(0.0501);
  r = k.step(scene.in, kDt, cmd);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_EQ(r.latched, 0u);
  EXPECT_EQ(r.stale, kCameraCount);
  for (int i = 0; i < nz; ++i)  // which ones: the camera's, by measurement
    EXPECT_EQ(r.stale_measurements[static_cast<size_t>(i)], i >= kCamera && i < kCamera + kCameraCount)
        << measurement_name(i);
  EXPECT_EQ(r.active_outputs, all_active - kCameraCount);
  for (int i = 0; i < ny; ++i)
    EXPECT_EQ(k.output_active()[static_cast<size_t>(i)], i < kCamera || i >= kCamera + kCameraCount)
        << measurement_name(i);
  EXPECT_TRUE(std::isfinite(cmd.sum()));
  // Older than the history (100 cycles), with a max age that would allow it.
  s.max_measurement_age = 1;
  Kernel k2 = scene.make(s);
  scene.set_camera_age(0.02);
  for (int c = 0; c < 150; ++c) ASSERT_EQ(k2.step(scene.in, kDt, cmd).faults, 0u);
  scene.set_camera_age(0.1005);  // 100 cycles of history reach back 100 ms
  r = k2.step(scene.in, kDt, cmd);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_EQ(r.stale, kCameraCount);
  scene.set_camera_age(0.098);
  EXPECT_EQ(k2.step(scene.in, kDt, cmd).stale, 0) << "within the 100 cycles";
  // An invalid measurement is never stale.
  scene.set_camera_age(0.5);
  for (int i = kCamera; i < kCamera + kCameraCount; ++i) scene.in.valid[static_cast<size_t>(i)] = false;
  r = k2.step(scene.in, kDt, cmd);
  EXPECT_EQ(r.stale, 0);
  for (int i = 0; i < nz; ++i)
    EXPECT_FALSE(r.stale_measurements[static_cast<size_t>(i)]) << measurement_name(i);
  EXPECT_EQ(r.faults, 0u);
}

TEST(KernelLatency, NonFiniteOrNegativeAgeIsAFault) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Case {
    double age;
    std::uint32_t fault;
  };
  for (const Case& c :
       {Case{nan, tasc::kFaultNonFiniteInput}, Case{inf, tasc::kFaultNonFiniteInput},
        Case{-inf, tasc::kFaultNonFiniteInput}, Case{-1e-9, tasc::kFaultImplausibleMeasurement}}) {
    StillScene scene;
    Kernel k = scene.make(World::settings(true));
    Kernel::VectorA cmd;
    ASSERT_EQ(k.step(scene.in, kDt, cmd).faults, 0u);
    const VectorU u_before = k.uncertainty_estimate();
    scene.in.age[7] = c.age;  // d.range
    const auto r = k.step(scene.in, kDt, cmd);
    EXPECT_EQ(r.faults, c.fault) << "age " << c.age;
    EXPECT_TRUE(cmd.isZero(0)) << "age " << c.age;
    EXPECT_EQ(k.uncertainty_estimate(), u_before) << "a faulted cycle changes no state";
    EXPECT_EQ(k.history().size(), 0) << "nothing recorded in a faulted cycle";
    EXPECT_NEAR(k.time(), 2 * kDt, 1e-15) << "the kernel's clock still advances";
    // The same age on a measurement that is not valid is not looked at, like its value.
    k.reset_faults();
    scene.in.valid[7] = false;
    EXPECT_EQ(k.step(scene.in, kDt, cmd).faults, 0u) << "age " << c.age;
  }
}

/// The kernel's feedback value of output i this cycle (references constant at their targets:
/// ydot° = K_p (y_d - y)).
double feedback_value(const Kernel& k, int i) {
  return k.references().position()[i] - k.desired_rates()[i] / k.settings().gain[i];
}

TEST(KernelLatency, AnAgedReadingIsMovedByTheRobotsMotionSinceItsCapture) {
  // The robot moves at a steady rate; the camera's readings are the world's 40 ms earlier.
  // Compensated, the controller's feedback is within a small fraction of what the current
  // reading gives; uncompensated (age 0) it is off by the motion of 40 ms.
  StillScene scene;
  Kernel delayed = scene.make(), ideal = scene.make(), naive = scene.make();
  const World& w = world();
  VectorQ rate;
  rate << 0.05, -0.04, 0.06, 0.05, -0.05, 0.04, 0.02, 0.01, 0.03;
  constexpr double kLatency = 0.040;
  Kernel::VectorA cmd;
  double worst_compensated = 0, worst_naive = 0;
  for (int c = 0; c < 200; ++c) {
    const double t = c * kDt;
    VectorQ qt = scene.q + rate * t;
    Kernel::Inputs now;
    now.q = qt;
    VectorF f = VectorF::Zero();
    Rosta::features_direct(scene.P, qt, w.u_nominal, f);
    Rosta::measurements(scene.P, qt, f, now.z);
    Rosta::measurement_domain(scene.P, qt, f, now.valid);
    // The capture 40.5 ms ago: between two cycles, as the robot was then.
    Kernel::Inputs old = now;
    const double t_cap = t - kLatency - 0.0005;
    if (t_cap >= 0) {
      VectorQ qc = scene.q + rate * t_cap;
      Rosta::features_direct(scene.P, qc, w.u_nominal, f);
      VectorZ zc;
      Rosta::measurements(scene.P, qc, f, zc);
      for (int i = kCamera; i < kCamera + kCameraCount; ++i) old.z[i] = zc[i];
    }
    Kernel::Inputs aged = old;
    for (int i = kCamera; i < kCamera + kCameraCount; ++i) aged.age[static_cast<size_t>(i)] = t - t_cap;
    ASSERT_EQ(ideal.step(now, kDt, cmd).faults, 0u);
    ASSERT_EQ(naive.step(old, kDt, cmd).faults, 0u);
    const auto r = delayed.step(aged, kDt, cmd);
    ASSERT_EQ(r.faults, 0u);
    if (c < 60) continue;  // the history reaches back 40.5 ms from cycle 41 on
    ASSERT_EQ(r.stale, 0) << c;
    for (int i = kCamera; i < kCamera + kCameraCount; ++i) {
      worst_compensated =
          std::max(worst_compensated, std::abs(feedback_value(delayed, i) - feedback_value(ideal, i)));
      worst_naive = std::max(worst_naive, std::abs(feedback_value(naive, i) - feedback_value(ideal, i)));
    }
  }
  std::printf("feedback error of the 40.5 ms old camera: compensated %.3g, uncompensated %.3g\n",
              worst_compensated, worst_naive);
  EXPECT_GT(worst_naive, 5e-3) << "the motion of 40 ms moves the features by several tolerances";
  EXPECT_LT(worst_compensated, 0.01 * worst_naive);
}

TEST(KernelLatency, TheChangeOfTheEstimateSinceTheCaptureIsNotAddedAsMotion) {
  // The robot stands still; chi_u_hat of the workpiece is changed between two cycles (as
  // set_uncertainty_estimate or the estimator do). A reading captured before the change
  // and the robot did not move: the controller's feedback stays the reading. The model's
  // measurements did change (the H_u term takes that part out).
  StillScene scene;
  Kernel k = scene.make();
  Kernel::VectorA cmd;
  scene.set_camera_age(0.02);
  for (int c = 0; c < 50; ++c) ASSERT_EQ(k.step(scene.in, kDt, cmd).faults, 0u);
  VectorU u = k.uncertainty_estimate();
  const double delta[6] = {0.002, -0.001, 0.0015, 0.002, -0.002, 0.001};
  for (int i = 0; i < 6; ++i) u[i] += delta[i];
  k.set_uncertainty_estimate(u);
  ASSERT_EQ(k.step(scene.in, kDt, cmd).faults, 0u);
  VectorF f = VectorF::Zero();
  Rosta::features_direct(scene.P, scene.q, u, f);
  VectorZ z_model_after;
  Rosta::measurements(scene.P, scene.q, f, z_model_after);
  double model_change = 0, feedback_change = 0;
  for (int i = kCamera; i < kCamera + kCameraCount; ++i) {
    model_change = std::max(model_change, std::abs(z_model_after[i] - scene.in.z[i]));
    feedback_change = std::max(feedback_change, std::abs(feedback_value(k, i) - scene.in.z[i]));
  }
  std::printf("estimate changed: model features moved %.3g, feedback moved %.3g\n", model_change,
              feedback_change);
  EXPECT_GT(model_change, 2e-3);
  EXPECT_LT(feedback_change, 0.02 * model_change);
}

/// u_hat after `cycles` cycles of a kernel with the estimator fed the world's readings at
/// the taught pose (u_true displaced), the camera's entries set by `camera(c, in)`.
template <class Camera>
VectorU estimate_after(int cycles, Camera camera) {
  const World& w = world();
  Kernel k(World::settings(true));
  w.start(k, w.q_taught);
  Kernel::Inputs in;
  in.q = w.q_taught;
  Kernel::VectorA cmd;
  for (int c = 0; c < cycles; ++c) {
    w.measure(w.q_taught, in.z, in.valid);
    camera(c, in);
    if (k.step(in, kDt, cmd).faults) throw std::runtime_error("fault");
  }
  return k.uncertainty_estimate();
}

TEST(KernelLatency, TheEstimatorIgnoresHeldSamples) {
  // A held camera reading (fresh false) is no new information: the estimate is the one of a
  // kernel that does not see the camera at all, bit for bit, whatever the held value is.
  const auto held = [](int, Kernel::Inputs& in) {
    for (int i = kCamera; i < kCamera + kCameraCount; ++i) {
      in.fresh[static_cast<size_t>(i)] = false;
      in.z[i] += 0.01;  // far off: would pull the estimate if it were used
    }
  };
  const auto unseen = [](int, Kernel::Inputs& in) {
    for (int i = kCamera; i < kCamera + kCameraCount; ++i) in.valid[static_cast<size_t>(i)] = false;
  };
  const auto fresh = [](int, Kernel::Inputs&) {};
  const VectorU a = estimate_after(300, held), b = estimate_after(300, unseen),
                c = estimate_after(300, fresh);
  EXPECT_EQ(a, b);
  EXPECT_GT((c - b).cwiseAbs().maxCoeff(), 1e-5) << "the camera does inform the estimate when fresh";
  // One frame in 33 cycles: only those cycles count. The estimate equals that of a kernel
  // that sees the camera only in those cycles.
  const auto frames = [](int c, Kernel::Inputs& in) {
    for (int i = kCamera; i < kCamera + kCameraCount; ++i) in.fresh[static_cast<size_t>(i)] = c % 33 == 0;
  };
  const auto only_frames = [](int c, Kernel::Inputs& in) {
    for (int i = kCamera; i < kCamera + kCameraCount; ++i) in.valid[static_cast<size_t>(i)] = c % 33 == 0;
  };
  EXPECT_EQ(estimate_after(300, frames), estimate_after(300, only_frames));
}

TEST(KernelLatency, NoAllocationWithAges) {
  // The delayed-camera cycle (history push and lookups, compensation with and without the
  // estimator, H_f computed for a moved estimate, stale readings) does not touch the heap.
  StillScene scene;
  Kernel with = scene.make(World::settings(true)), without = scene.make();
  Kernel::VectorA cmd;
  Kernel::Inputs in = scene.in;
  for (int c = 0; c < 300; ++c) {  // warm-up: the history fills
    for (int i = kCamera; i < kCamera + kCameraCount; ++i)
      in.age[static_cast<size_t>(i)] = 0.04 + 0.001 * (c % 33);
    ASSERT_EQ(with.step(in, kDt, cmd).faults, 0u);
    ASSERT_EQ(without.step(in, kDt, cmd).faults, 0u);
  }
  VectorU u = without.uncertainty_estimate();
  u[3] += 0.001;
  without.set_uncertainty_estimate(u);  // the lookups see a moved estimate: H_f in the cycle
  long allocations = 0, faults = 0, stale = 0;
  {
    tasc::realtime::AllocationGuard guard;
    for (int c = 0; c < 3000; ++c) {
      in.q[c % 6] += 1e-6 * ((c & 1) ? 1 : -1);
      for (int i = kCamera; i < kCamera + kCameraCount; ++i) {
        in.age[static_cast<size_t>(i)] = 0.04 + 0.001 * (c % 33) + (c % 500 == 7 ? 1.0 : 0.0);
        in.fresh[static_cast<size_t>(i)] = c % 33 == 0;
      }
      in.valid[7] = (c % 700) > 100;
      const auto a = with.step(in, kDt, cmd);
      const auto b = without.step(in, kDt, cmd);
      faults += (a.faults ? 1 : 0) + (b.faults ? 1 : 0);
      stale += a.stale + b.stale;
    }
    allocations = guard.allocations();
  }
  EXPECT_EQ(faults, 0);
  EXPECT_GT(stale, 0) << "the too-old readings were exercised";
  EXPECT_EQ(allocations, 0) << "the cycle with ages allocated";
}

// ----- the figure: RoSta with the camera at 30 Hz and 40 ms latency ---------------------------
/// A camera of this test's own (the shared simulated world has the real one): frames
/// captured every `period` s from `phase` on, each delivered `latency` s after its capture;
/// the last delivered frame is held between frames (fresh only in the cycle it arrives). A
/// capture between two cycles sees the robot where it was then (it moves linearly over a
/// period). Before the first frame the camera's readings are not valid.
struct DelayedCamera {
  double period = 1.0 / 30, latency = 0.040, phase = 0.0005;
  bool report_ages = true;  // false: ages 0, as a kernel without compensation would take it
  struct Frame {
    double t = 0;
    std::array<double, kCameraCount> z{};
    std::array<bool, kCameraCount> valid{};
  };
  std::vector<Frame> in_flight;
  Frame held;
  bool have = false;
  int next = 0;

  /// The cycle at time t, the robot at q_prev at t - dt and at q at t: the captures in
  /// (t - dt, t], the frames due by t delivered, the camera's entries of `in` written.
  void cycle(const World& w, double t, double dt, const VectorQ& q_prev, const VectorQ& q,
             Kernel::Inputs& in) {
    for (double tc = phase + next * period; tc <= t; tc = phase + (++next) * period) {
      const double s = std::clamp((tc - (t - dt)) / dt, 0.0, 1.0);
      const VectorQ qc = q_prev + s * (q - q_prev);
      VectorZ z;
      std::array<bool, nz> valid;
      w.measure(qc, z, valid);
      Frame f;
      f.t = tc;
      for (int k = 0; k < kCameraCount; ++k) {
        f.z[static_cast<size_t>(k)] = z[kCamera + k];
        f.valid[static_cast<size_t>(k)] = valid[static_cast<size_t>(kCamera + k)];
      }
      in_flight.push_back(f);
    }
    bool arrived = false;
    while (!in_flight.empty() && in_flight.front().t + latency <= t) {
      held = in_flight.front();
      in_flight.erase(in_flight.begin());
      have = arrived = true;
    }
    for (int k = 0; k < kCameraCount; ++k) {
      const auto i = static_cast<size_t>(kCamera + k);
      in.z[static_cast<int>(i)] = have ? held.z[static_cast<size_t>(k)] : 0.0;
      in.valid[i] = have && held.valid[static_cast<size_t>(k)];
      in.age[i] = report_ages && have ? t - held.t : 0.0;
      in.fresh[i] = arrived;
    }
  }
};

enum class Camera { ideal, compensated, uncompensated };
const char* camera_name(Camera c) {
  return c == Camera::ideal         ? "ideal"
         : c == Camera::compensated ? "30 Hz / 40 ms, compensated"
                                    : "30 Hz / 40 ms, ages 0";
}

/// One closed-loop run, judged on the TRUE outputs (the world's readings at the robot's
/// current coordinates), each against its task-file tolerance.
struct RunResult {
  std::uint32_t faults = 0;
  long stale = 0;
  std::array<bool, ny> converged{};           // inside its tolerance at the end
  std::array<double, ny> time_to_converge{};  // s: the last time outside tolerance (or not seen)
  std::array<int, ny> crossings{};            // times the error went from one side of the band to the other
  std::array<double, ny> excursion{};  // largest |error| after it first reached the band, in tolerances
};

RunResult closed_loop(Camera camera, double camera_gain, double seconds) {
  const World& w = world();
  const auto& info = Rosta::info();
  Kernel::Settings ks = World::settings(true);
  for (int i = kCamera; i < kCamera + kCameraCount; ++i) ks.gain[i] = camera_gain;
  Kernel k(ks);
  VectorQ q = w.q_start, q_prev = q;
  w.start(k, q);
  DelayedCamera cam;
  cam.report_ages = camera == Camera::compensated;
  Kernel::Inputs in;
  Kernel::VectorA cmd;
  VectorZ z;
  std::array<bool, nz> valid;
  RunResult r;
  std::array<int, ny> side{};  // the side of the band the error was last outside on
  std::array<bool, ny> reached{};
  const int cycles = static_cast<int>(std::lround(seconds / kDt));
  for (int c = 0; c < cycles; ++c) {
    const double t = c * kDt;
    w.measure(q, z, valid);
    for (int i = 0; i < ny; ++i) {
      const auto u = static_cast<size_t>(i);
      const int m = Rosta::output_measurement[u];
      const double tol = info.outputs[u].tolerance;
      const double e = z[m] - w.targets[i];
      const bool seen = valid[static_cast<size_t>(m)];
      const bool inside = seen && std::abs(e) <= tol;
      if (!inside) r.time_to_converge[u] = t;
      r.converged[u] = inside;
      if (!seen) continue;
      reached[u] = reached[u] || inside;
      if (reached[u]) r.excursion[u] = std::max(r.excursion[u], std::abs(e) / tol);
      const int now_side = e > tol ? 1 : e < -tol ? -1 : 0;
      if (now_side != 0 && side[u] != 0 && now_side != side[u]) ++r.crossings[u];
      if (now_side != 0) side[u] = now_side;
    }
    in.q = q;
    in.z = z;
    in.valid = valid;
    if (camera != Camera::ideal) cam.cycle(w, t, kDt, q_prev, q, in);
    const auto rep = k.step(in, kDt, cmd);
    r.faults |= rep.faults;
    r.stale += rep.stale;
    q_prev = q;
    move(q, k, cmd, kDt);
  }
  return r;
}

/// The worst time to converge of the outputs whose name starts with `group` and a dot.
double group_time(const RunResult& r, const std::string& group) {
  double worst = 0;
  for (int i = 0; i < ny; ++i)
    if (std::string(Rosta::info().outputs[static_cast<size_t>(i)].name).rfind(group + ".", 0) == 0)
      worst = std::max(worst, r.time_to_converge[static_cast<size_t>(i)]);
  return worst;
}

/// "" if `run` converges without oscillation within 1.5x of the ideal camera's time to
/// converge (see below), else what it missed.
std::string judge(const RunResult& ideal, const RunResult& run) {
  std::string missed;
  char b[160];
  if (run.faults) missed += "faults; ";
  for (int i = 0; i < ny; ++i) {
    const auto u = static_cast<size_t>(i);
    const char* name = Rosta::info().outputs[u].name;
    if (!run.converged[u]) missed += std::string(name) + " did not converge; ";
    if (run.time_to_converge[u] > 1.5 * ideal.time_to_converge[u]) {
      std::snprintf(b, sizeof b, "%s converged at %.3f s, the ideal camera's at %.3f s; ", name,
                    run.time_to_converge[u], ideal.time_to_converge[u]);
      missed += b;
    }
    if (i >= kCamera && i < kCamera + kCameraCount && (run.crossings[u] > 1 || run.excursion[u] > 3.0)) {
      std::snprintf(b, sizeof b, "%s crossed its band %d times, went %.2f tolerances out again; ", name,
                    run.crossings[u], run.excursion[u]);
      missed += b;
    }
  }
  return missed;
}

// The figure of issue 12 section 3. `tasc run`'s scene (the workpiece estimated, every chi_u
// displaced, the start away from the goal), closed at 1 kHz on a velocity-controlled robot,
// three times: the ideal camera (every cycle, no latency), the camera at 30 Hz with 40 ms
// latency and its ages reported (compensated), and the same camera with ages reported as 0
// (what the kernel did before ages: held, old readings taken as current). At the task's
// gain (K_p 2/s) and at a stiffer camera loop (10/s), where the latency starts to matter.
//
// Converges without oscillation: every output ends inside its tolerance, no camera output's
// error goes from one side of its tolerance band to the other more than once, and none
// leaves the band again by more than 3 tolerances once it reached it. Time to converge (the
// last time outside tolerance): every output within 1.5x of the ideal camera's.
TEST(KernelLatencyFigure, RostaWithA30HzCameraAnd40msLatencyConverges) {
  constexpr double kSeconds = 8;
  const auto& info = Rosta::info();
  const Camera cameras[3] = {Camera::ideal, Camera::compensated, Camera::uncompensated};
  for (double gain : {2.0, 10.0}) {
    std::array<RunResult, 3> runs;
    for (int c = 0; c < 3; ++c) runs[static_cast<size_t>(c)] = closed_loop(cameras[c], gain, kSeconds);
    const RunResult &ideal = runs[0], &comp = runs[1], &naive = runs[2];
    std::printf(
        "RoSta, 1 kHz, camera K_p %g/s: time to converge (s), band crossings, excursion after reaching it "
        "(tolerances)\n  %-11s",
        gain, "output");
    for (Camera c : cameras) std::printf(" | %-27s", camera_name(c));
    std::printf("\n");
    for (int i = 0; i < ny; ++i) {
      const auto u = static_cast<size_t>(i);
      std::printf("  %-11s", info.outputs[u].name);
      for (const RunResult& x : runs)
        std::printf(" | %s%6.3f %2d %7.2f%9s", x.converged[u] ? " " : "!", x.time_to_converge[u],
                    x.crossings[u], x.excursion[u], "");
      std::printf("\n");
    }
    std::printf("  by group (worst):");
    for (const char* g : {"a", "b", "c", "d", "cart"})
      std::printf("  %s %.3f / %.3f / %.3f", g, group_time(ideal, g), group_time(comp, g),
                  group_time(naive, g));
    std::printf("\n  faults %u %u %u, stale readings %ld %ld %ld\n", ideal.faults, comp.faults, naive.faults,
                ideal.stale, comp.stale, naive.stale);

    EXPECT_EQ(ideal.faults, 0u);
    for (int i = 0; i < ny; ++i)
      EXPECT_TRUE(ideal.converged[static_cast<size_t>(i)]) << info.outputs[static_cast<size_t>(i)].name;
    EXPECT_EQ(judge(ideal, comp), "") << "K_p " << gain;
    // The criteria can fail: the same camera without compensation (today's kernel, which took
    // every reading as current) oscillates in the stiffer loop.
    if (gain == 10.0) {
      const std::string missed = judge(ideal, naive);
      std::printf("  without compensation: %s\n", missed.c_str());
      EXPECT_NE(missed, "");
    }
    // Only the first frames, before the history reaches back to their capture, are unused.
    EXPECT_LE(comp.stale, 4 * 150);
  }
}

}  // namespace
