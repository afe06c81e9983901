// The simulated process's sensors (the study's compute_feat_coord.m): from the TRUE robot
// coordinates (as read from the drives) and the true uncertainty, chi_f is computed
// directly from the chains, without iteration, and the measurement equations give what
// the force/torque sensor, the camera, the laser and the cart localisation would read.
// A measurement outside its model's domain (no contact, point outside the image, beam
// off the surface) reads zero and "not valid". Optional Gaussian noise.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include <tasc/feature_resolver.hpp>

namespace tasc::sim {

template <class Task>
class SimulatedSensors {
 public:
  using VectorP = typename Task::VectorP;
  using VectorQ = typename Task::VectorQ;
  using VectorF = typename Task::VectorF;
  using VectorU = typename Task::VectorU;
  using VectorZ = typename Task::VectorZ;

  SimulatedSensors(const VectorP& P, const VectorU& u_true, const VectorZ& noise_std, std::uint64_t seed)
      : P_(P), u_(u_true), noise_std_(noise_std), rng_(seed) {
    f_.setZero();
  }

  /// Returns false when the true features could not be computed (a degenerate geometry).
  bool measure(const VectorQ& q_true, VectorZ& z, std::array<bool, Task::nz>& valid) {
    VectorF f = f_;
    if (!Task::features_direct(P_, q_true, u_, f)) {
      // A loop without a direct solution: Newton from the last true value.
      if (!resolver_.resolve(P_, q_true, u_, f).converged) return false;
    }
    f_ = f;
    Task::measurements(P_, q_true, f_, z);
    Task::measurement_domain(P_, q_true, f_, valid);
    for (int i = 0; i < Task::nz; ++i) {
      if (!valid[static_cast<size_t>(i)]) {
        z[i] = 0;
        continue;
      }
      if (noise_std_[i] > 0) z[i] += noise_std_[i] * normal_(rng_);
    }
    return true;
  }

  const VectorF& true_features() const { return f_; }
  const VectorU& true_uncertainty() const { return u_; }
  void set_true_uncertainty(const VectorU& u) { u_ = u; }

 private:
  VectorP P_;
  VectorU u_;
  VectorZ noise_std_;
  VectorF f_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  FeatureResolver<Task> resolver_;
};

}  // namespace tasc::sim
