// Measurements older than the cycle (docs/kernel.md, "Measurement ages"): what the kernel
// does with a reading captured before the current cycle, and with a reading held between
// the frames of a slower sensor.
#include <gtest/gtest.h>
#include <rosta/rosta.hpp>
#include <tasc/model_history.hpp>
#include <tasc/sim/teaching.hpp>
#include <tasc/sim/world.hpp>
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
// As `tasc run` builds it (a small world of this file's own for the kernel's inputs; the
// figure at the end runs the shared simulated world in this true world): every chi_u a few
// mm / mrad away from its nominal value, the pressed, aligned pose (a.z = -5 mm) taught in
// that true world, the taught readings the references, the start away from the goal.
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
    -0x1.8e0cc2f291d89p-10, 0x1.8c23be8f32356p-10,  -0x1.f95291e39f30fp-10, -0x1.12a2772fe2487p-11,
    0x1.90c57dd519e91p-11,  -0x1.2f9a626aade08p-11, 0x1.07d3cfa531133p-6,   0x1.47ae147ae147bp-6,
    -0x1.8e0ce49480f86p-9,  0x1.8c22885f34fbep-9,   -0x1.f950fdaa0250ep-9,  -0x1.12a0514a099eap-10,
    0x1.90c7609cbf0aep-10,  -0x1.2fb1265001fe9p-10, 0x1.07d3ccf5587bep-5,   0x1.47ae147ae147bp-5,
    -0x1.11aecc10083cbp-6,  0x1.1055a951344ep-6,    -0x1.5b63b41956a58p-6,  -0x1.799ccab00435bp-8,
    0x1.138e1a64b955ap-7,   -0x1.a1d00a35a55e2p-8,  0x1.6ac2a6020420ap-3,   0x1.c28f5c28f5c28p-3,
    -0x1.413699b76884fp-3,  0x1.21ff9f894764p-3,    -0x1.70f3f66796aacp-3,  -0x1.85d5524f1677ap-5,
    0x1.56a91ba604752p-4,   -0x1.e975f6fc8df41p-4,  0x1.a004f97f6cd64p+0,   0x1.028f5c28f5c2cp+1,
    -0x1.7079ca22115bfp-3,  0x1.c9f23cc0bec91p-4,   -0x1.1ee949258581fp-3,  -0x1.cb7a544da5923p-5,
    0x1.b3a7cd5f34192p-4,   -0x1.0ece7c41d3c0dp-2,  0x1.c344759b7e692p+0,   0x1.1b1c16dc736d1p+1,
    -0x1.70f2d488f8e11p-3,  0x1.d27d442dce2cep-4,   -0x1.244711f3ee6f5p-3,  -0x1.d086315f9baa1p-5,
    0x1.afe8dcdee4e9ap-4,   -0x1.04910b9dfcb69p-2,  0x1.c3375508a40d4p+0,   0x1.1b1401fc9abf9p+1,
    -0x1.c91a437b1a56dp-4,  0x1.27e43ba2a37e4p-4,   -0x1.6baaa45ad5e1ep-4,  -0x1.4058e153eda03p-5,
    0x1.ae1815137284bp-5,   -0x1.fcb252dde4043p-5,  0x1.e4aa953b87ad2p-1,   0x1.32f8f67a74535p+0,
    -0x1.c5e542a5230aep-4,  0x1.1dd01aada8fcep-4,   -0x1.5f4eb54ceda27p-4,  -0x1.3d8be67daee2cp-5,
    0x1.b434e2777b8d9p-5,   -0x1.274eebfe4e2b1p-4,  0x1.e48f37ebf809fp-1,   0x1.32e7d80872aa5p+0,
    -0x1.d208689019426p-7,  -0x1.7120c4a7bdc9ep-11, 0x1.15a92c4e09273p-10,  -0x1.d58fb90719863p-8,
    0x1.6c9d0d50e0a3ap-7,   -0x1.689522fbf1bffp-5,  0x1.3819cbeaebb1ap-3,   0x1.90bb65bf5dcap-3,
    0x1.e0ed899b04f09p-8,   0x1.1d64390cfd559p-9,   -0x1.f7431ab533d7ep-9,  0x1.b3c7a99965a95p-7,
    -0x1.4326cc53a4603p-11, 0x1.55531d7721cdcp-10,  -0x1.3c9b8d91d0d61p-7,  -0x1.292172b447058p-8,
    0x1.2decdd46e3088p-8,   -0x1.6ee688119e968p-12, -0x1.a7efe0c05fb0ap-10, -0x1.48a191f36a5a8p-8,
    -0x1.3bec53099bfb7p-7,  -0x1.2c07e51f1acfap-8,  -0x1.2b0b1ef73b8bep-8,  0x1.5d8b7b79eb01fp-10,
    0x1.96c64c7310d77p-4,   0x1.f1d42ea7435c2p-3,   -0x1.3bec53099bfb7p-7,  -0x1.2c07e51f1acfap-8,
    -0x1.2b0b1ef73b8bep-8,  -0x1.3a074dc21de3bp-11, -0x1.9c60ede136a8bp-4,  0x1.f3b2a523635p-3,
    0x1.98d61d0c0b4b4p-3,   -0x1.adef6f6ba0e66p-10, -0x1.3c9b8d91d0d61p-7,  -0x1.292172b447059p-8,
    -0x1.9188bed59f6p+1,    0x1.2e10a5e3b5455p-2};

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

/// The world of the figure: the one simulated world, in the true world of the tests above
/// (World: every chi_u displaced by 0.005 sin(2.3 i + 0.7) m or rad, the pressed pose a.z =
/// -5 mm taught there, `tasc run`'s start away from it), noise-free; the camera's b.u b.v
/// c.u c.v read every cycle (ideal) or by the world's sensor timing, 30 Hz and 40 ms late
/// (`tasc run --sensor-timing b,c:30:0.04`).
tasc::sim::WorldSettings figure_world(Camera camera) {
  tasc::sim::WorldSettings s;
  const World& w = world();
  for (int i = 0; i < Rosta::nu; ++i)
    s.uncertainty[Rosta::info().uncertainty[static_cast<size_t>(i)].name] = w.u_true[i] - w.u_nominal[i];
  s.context = "kernel latency figure";
  if (camera != Camera::ideal) s.timing.push_back({{"b", "c"}, 30.0, 0.040});
  return s;
}

RunResult closed_loop(Camera camera, double camera_gain, double seconds) {
  const auto& info = Rosta::info();
  tasc::sim::SimulatedWorld<Rosta> w(figure_world(camera));
  Kernel::Settings ks = World::settings(true);
  for (int i = kCamera; i < kCamera + kCameraCount; ++i) ks.gain[i] = camera_gain;
  Kernel k(ks);
  VectorQ q = w.start();
  {
    VectorF f = VectorF::Zero();
    Rosta::features_direct(w.parameters(), q, Kernel::nominal_uncertainty(), f);
    if (!k.start(q, f, w.targets())) throw std::runtime_error("kernel start failed");
    k.references().set_target(w.targets());
  }
  // What the world's sensors deliver: value, validity and capture stamp. A reading is new
  // when its stamp changed (as the loop tells it); its age is now - stamp. Without
  // compensation the ages are reported as 0 (the kernel before ages took every reading as
  // current).
  tasc::sim::Readings<Rosta> readings;
  std::array<std::int64_t, nz> last_stamp;
  last_stamp.fill(-1);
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
    const std::int64_t now_ns = std::llround(t * 1e9);
    if (!w.measure_now(q, z, valid)) throw std::runtime_error("no true features");
    for (int i = 0; i < ny; ++i) {
      const auto u = static_cast<size_t>(i);
      const int m = Rosta::output_measurement[u];
      const double tol = info.outputs[u].tolerance;
      const double e = z[m] - w.targets()[i];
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
    if (!w.measure(q, t, now_ns, readings)) throw std::runtime_error("no true features");
    in.q = q;
    in.z = readings.z;
    in.valid = readings.valid;
    for (size_t i = 0; i < static_cast<size_t>(nz); ++i) {
      in.age[i] =
          camera == Camera::uncompensated ? 0.0 : static_cast<double>(now_ns - readings.stamp_ns[i]) * 1e-9;
      in.fresh[i] = readings.stamp_ns[i] != last_stamp[i];
      last_stamp[i] = readings.stamp_ns[i];
    }
    const auto rep = k.step(in, kDt, cmd);
    r.faults |= rep.faults;
    r.stale += rep.stale;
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
// latency (the world's sensor timing, as `tasc run --sensor-timing b,c:30:0.04`) and its
// ages reported (compensated), and the same camera with ages reported as 0 (what the
// kernel did before ages: held, old readings taken as current). At the task's gain (K_p
// 2/s) and at a stiffer camera loop (10/s), where the latency starts to matter.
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
