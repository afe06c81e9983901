// SimulatedWorld<Task>: the one simulated world every simulation uses (`tasc run` on the
// built-in backend, the Python SimulatedCell and the C API through tasc::embed, the
// benchmarks, the kernel tests). It owns what is true in the simulated cell and what its
// sensors read:
//
//   true chi_u     nominal + U(-d, d) per coordinate from `seed` (d = disturbance), then the
//                  named offsets (`uncertainty`, replacing the random draw of their coordinate)
//   teaching       the first loop's features at the desired pose (default: its z = -0.005,
//                  i.e. the tool pressed 5 mm), taught by moving the non-cart coordinates
//                  from the nominal robot in the TRUE world; the targets are the outputs'
//                  measurements there (tasc::sim::teach, the study's compute_ref.m)
//   start          the taught chi_q plus `start_offset` (default: the fixed offset below)
//   noise          Gaussian, std = noise x each measurement's tolerance (seed + 1)
//   blackouts      named measurements (or prefixes) invalid in [from, to) of world time
//   sensor timing  named measurements (or prefixes) read by a sensor with a frame rate and a
//                  latency: the reading at world time t is the value captured at the last
//                  frame time t_c <= t - latency (frames at k / rate), with its capture stamp
//                  t_c; between frames the same value and stamp are held. The world sees the
//                  robot at its measure() calls: a frame at t_c captures the robot as the first
//                  call at or after t_c saw it (exact when the frames fall on cycles).
//
// measure() is allocation-free (the cycle calls it); the constructor is not real-time.
#pragma once

#include <tasc/names.hpp>
#include <tasc/sim/simulated_sensors.hpp>
#include <tasc/sim/teaching.hpp>
#include <tasc/sim/world_settings.hpp>
#include <tasc/task_controller.hpp>
#include <tasc/task_kernel.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace tasc::sim {

/// What the sensors read at one time: per measurement value, validity and capture stamp
/// (ns on the hardware clock). An invalid measurement reads 0.
template <class Task>
struct Readings {
  typename Task::VectorZ z = Task::VectorZ::Zero();
  std::array<bool, Task::nz> valid{};
  std::array<std::int64_t, Task::nz> stamp_ns{};
};

template <class Task>
class SimulatedWorld {
 public:
  using VectorP = typename Task::VectorP;
  using VectorQ = typename Task::VectorQ;
  using VectorF = typename Task::VectorF;
  using VectorU = typename Task::VectorU;
  using VectorY = typename Task::VectorY;
  using VectorZ = typename Task::VectorZ;
  static constexpr int nq = Task::nq, nu = Task::nu, ny = Task::ny, nz = Task::nz;

  explicit SimulatedWorld(const WorldSettings& s = {}) : s_(s) {
    const auto& info = Task::info();
    const std::string& ctx = s.context;
    if (!(s.disturbance >= 0) || !(s.noise >= 0) || !std::isfinite(s.disturbance) || !std::isfinite(s.noise))
      throw std::invalid_argument(ctx + ": disturbance and noise must be >= 0");

    // The true world: nominal uncertainty plus small constant disturbances.
    u_nominal_ = TaskKernel<Task>::nominal_uncertainty();
    u_true_ = u_nominal_;
    std::mt19937_64 rng(s.seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (int i = 0; i < nu; ++i) u_true_[i] += s.disturbance * unit(rng);
    for (const auto& [name, value] : s.uncertainty) {
      const int k = names::index_of(info.uncertainty, name);
      if (k < 0)
        throw std::invalid_argument(ctx + ": " + names::no_such(info.name, "uncertainty coordinate", name));
      u_true_[k] = u_nominal_[k] + value;
    }

    // Teaching in the true world: the first loop's features at the desired pose.
    VectorQ q_nominal;
    for (int i = 0; i < nq; ++i) q_nominal[i] = info.robot[static_cast<size_t>(i)].nominal;
    Eigen::Matrix<double, 6, 1> teach_f = Eigen::Matrix<double, 6, 1>::Zero();
    const auto& g0 = info.feature_groups[0];
    std::map<std::string, double> teach_values = s.teach;
    if (teach_values.empty()) teach_values[std::string(g0.name) + ".z"] = -0.005;
    for (const auto& [name, value] : teach_values) {
      int k = -1;
      for (int j = 0; j < 6; ++j)
        if (name == info.feature[static_cast<size_t>(g0.offset + j)].name) k = j;
      if (k < 0)
        throw std::invalid_argument(ctx + ": --teach names '" + name +
                                    "', which is not a coordinate of the taught loop '" + info.loops[0].name +
                                    "'");
      const auto& c = info.feature[static_cast<size_t>(g0.offset + k)];
      if (!std::isfinite(value) || value < c.min || value > c.max)
        throw std::invalid_argument(ctx + ": teach " + name + ": must be a finite number in [" + num(c.min) +
                                    ", " + num(c.max) + "] m or rad, got " + num(value) + " (the range of '" +
                                    c.name + "')");
      teach_f[k] = value;
    }
    for (int j = 0; j < nq; ++j)
      if (!TaskController<Task>::is_cart_coordinate(j)) free_.push_back(j);
    taught_ = teach<Task>(P_, q_nominal, u_true_, 0, teach_f, free_);
    if (!taught_.ok)
      throw std::runtime_error(ctx + ": teaching failed (the desired pose is not reachable; residual " +
                               std::to_string(taught_.residual) + ")");
    for (int i = 0; i < ny; ++i) {
      const int m = Task::output_measurement[static_cast<size_t>(i)];
      targets_[i] = m >= 0 ? taught_.z[m] : 0.0;
    }

    // The start: away from the goal.
    q_start_ = taught_.q;
    if (!s.start_offset.empty()) {
      if (static_cast<int>(s.start_offset.size()) != nq)
        throw std::invalid_argument(ctx + ": the start offset needs " + std::to_string(nq) + " values");
      for (int i = 0; i < nq; ++i) q_start_[i] += s.start_offset[static_cast<size_t>(i)];
    } else {
      const double arm[6] = {0.06, -0.08, 0.1, 0.05, -0.08, 0.1};
      int a = 0;
      for (int i = 0; i < nq; ++i)
        if (!TaskController<Task>::is_cart_coordinate(i)) q_start_[i] += arm[a++ % 6];
      if constexpr (Task::has_differential_drive) {
        q_start_[Task::drive_x] += 0.15;
        q_start_[Task::drive_y] += 0.1;
        q_start_[Task::drive_psi] += 0.1;
      }
    }

    // The sensors.
    noise_std_.setZero();
    for (int i = 0; i < nz; ++i)
      noise_std_[i] = s.noise * info.measurements[static_cast<size_t>(i)].tolerance;
    sensors_ = std::make_unique<SimulatedSensors<Task>>(P_, u_true_, noise_std_, s.seed + 1);
    blind_.assign(s.blackouts.size(), std::array<bool, nz>{});
    for (size_t b = 0; b < s.blackouts.size(); ++b)
      for (const auto& name : s.blackouts[b].measurements) {
        const std::vector<int> g = names::measurement_group(info, name);
        if (g.empty())
          throw std::invalid_argument(ctx + ": blackout names '" + name + "', which matches no measurement");
        for (int i : g) blind_[b][static_cast<size_t>(i)] = true;
      }
    group_of_.fill(-1);
    for (size_t k = 0; k < s.timing.size(); ++k) {
      const SensorTiming& st = s.timing[k];
      if (!(st.rate > 0) || !std::isfinite(st.rate) || !(st.latency >= 0) || !std::isfinite(st.latency))
        throw std::invalid_argument(ctx +
                                    ": sensor timing: the rate must be > 0 Hz and the latency >= 0 s, got " +
                                    num(st.rate) + " Hz, " + num(st.latency) + " s");
      Group grp;
      grp.rate = st.rate;
      grp.latency = st.latency;
      // Frames captured but not delivered yet: at most those within one latency, plus two.
      grp.pending.resize(static_cast<size_t>(std::ceil(st.latency * st.rate)) + 2);
      for (const auto& name : st.measurements) {
        const std::vector<int> g = names::measurement_group(info, name);
        if (g.empty())
          throw std::invalid_argument(ctx + ": sensor timing names '" + name +
                                      "', which matches no measurement");
        for (int i : g) {
          if (group_of_[static_cast<size_t>(i)] >= 0 &&
              group_of_[static_cast<size_t>(i)] != static_cast<int>(k))
            throw std::invalid_argument(ctx + ": sensor timing names measurement '" +
                                        info.measurements[static_cast<size_t>(i)].name + "' twice");
          group_of_[static_cast<size_t>(i)] = static_cast<int>(k);
        }
      }
      groups_.push_back(std::move(grp));
    }
  }

  SimulatedWorld(const SimulatedWorld&) = delete;
  SimulatedWorld& operator=(const SimulatedWorld&) = delete;

  const WorldSettings& settings() const { return s_; }
  const VectorP& parameters() const { return P_; }
  const VectorU& nominal_uncertainty() const { return u_nominal_; }
  const VectorU& true_uncertainty() const { return u_true_; }
  /// The taught pose, its readings and the outputs' targets there.
  const TeachingResult<Task>& taught() const { return taught_; }
  const VectorY& targets() const { return targets_; }
  const VectorQ& start() const { return q_start_; }
  /// The coordinates the drives move (the non-cart ones), in drive order.
  const std::vector<int>& free() const { return free_; }
  /// The true chi_f of the last measurement.
  const VectorF& true_features() const { return sensors_->true_features(); }

  /// What the sensors read at true chi_q `q`, now (noise, no blackouts or sensor timing).
  /// False if the true features cannot be computed (a degenerate geometry).
  bool measure_now(const VectorQ& q, VectorZ& z, std::array<bool, nz>& valid) {
    return sensors_->measure(q, z, valid);
  }

  /// What the sensors read at world time t (s) with the robot at true chi_q `q`; now_ns is the
  /// hardware clock at t, the stamps are on it. Blackouts and sensor timing apply. False if
  /// the true features cannot be computed. Real-time: no allocation.
  bool measure(const VectorQ& q, double t, std::int64_t now_ns, Readings<Task>& r) {
    if (!sensors_->measure(q, z_now_, valid_now_)) return false;
    for (int i = 0; i < nz; ++i) {
      const auto k = static_cast<size_t>(i);
      if (group_of_[k] >= 0) continue;
      r.z[i] = z_now_[i];
      r.valid[k] = valid_now_[k];
      r.stamp_ns[k] = now_ns;
    }
    for (size_t g = 0; g < groups_.size(); ++g) deliver(static_cast<int>(g), t, now_ns, r);
    for (size_t b = 0; b < s_.blackouts.size(); ++b)
      if (t >= s_.blackouts[b].from && t < s_.blackouts[b].to)
        for (int i = 0; i < nz; ++i)
          if (blind_[b][static_cast<size_t>(i)]) r.valid[static_cast<size_t>(i)] = false, r.z[i] = 0;
    return true;
  }

 private:
  struct Frame {
    double t = 0;  // capture time, world time
    VectorZ z = VectorZ::Zero();
    std::array<bool, nz> valid{};
  };
  struct Group {
    double rate = 0, latency = 0;
    long long next_frame = 0;    // the next frame to capture: k / rate
    std::vector<Frame> pending;  // ring of captured, not yet delivered frames
    size_t head = 0, count = 0;
    bool held = false;  // a frame was delivered
    Frame current;      // the delivered frame, held between frames
  };

  void deliver(int gi, double t, std::int64_t now_ns, Readings<Task>& r) {
    Group& g = groups_[static_cast<size_t>(gi)];
    constexpr double eps = 1e-9;
    // Capture every frame whose time has come (the robot as this call sees it).
    while (static_cast<double>(g.next_frame) / g.rate <= t + eps) {
      Frame& f = g.pending[(g.head + g.count) % g.pending.size()];
      f.t = static_cast<double>(g.next_frame) / g.rate;
      f.z = z_now_;
      f.valid = valid_now_;
      if (g.count < g.pending.size())
        ++g.count;
      else
        g.head = (g.head + 1) % g.pending.size();  // a long gap: the oldest frame is superseded
      ++g.next_frame;
    }
    // Deliver the latest frame captured at or before t - latency.
    while (g.count > 0 && g.pending[g.head].t <= t - g.latency + eps) {
      g.current = g.pending[g.head];
      g.held = true;
      g.head = (g.head + 1) % g.pending.size();
      --g.count;
    }
    const auto stamp = now_ns - static_cast<std::int64_t>(std::llround((t - g.current.t) * 1e9));
    for (int i = 0; i < nz; ++i) {
      const auto k = static_cast<size_t>(i);
      if (group_of_[k] != gi) continue;
      r.valid[k] = g.held && g.current.valid[k];
      r.z[i] = r.valid[k] ? g.current.z[i] : 0.0;
      r.stamp_ns[k] = g.held ? stamp : now_ns;
    }
  }

  static std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }

  WorldSettings s_;
  VectorP P_ = Task::default_parameters();
  VectorU u_nominal_, u_true_;
  TeachingResult<Task> taught_;
  VectorY targets_ = VectorY::Zero();
  VectorQ q_start_;
  std::vector<int> free_;
  VectorZ noise_std_;
  std::unique_ptr<SimulatedSensors<Task>> sensors_;
  std::vector<std::array<bool, nz>> blind_;
  std::array<int, nz> group_of_{};
  std::vector<Group> groups_;
  VectorZ z_now_ = VectorZ::Zero();
  std::array<bool, nz> valid_now_{};
};

}  // namespace tasc::sim
