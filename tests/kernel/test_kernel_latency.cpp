// Measurements older than the cycle (docs/kernel.md, "Measurement ages"): what the kernel
// does with a reading captured before the current cycle, and with a reading held between
// the frames of a slower sensor.
#include <gtest/gtest.h>
#include <rosta/rosta.hpp>
#include <tasc/task_kernel.hpp>
#include <tasc/teaching.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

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
    const auto t = tasc::teach<Rosta>(P, q0, u_true, 0, fa, {0, 1, 2, 3, 4, 5});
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
// this same scenario on main at 06d62a9 (before ages), Release build of this repository.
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
  for (size_t i = 0; i < got.size(); ++i)
    EXPECT_EQ(got[i], kFingerprint[i]) << "value " << i << "\n" << listing;
}

}  // namespace
