// The kernel's short memory of its own model (docs/kernel.md, "Measurement ages"): for each
// committed cycle, the cycle's time, the model measurements z_model = h(chi_q, chi_f_hat)
// and the estimate chi_u_hat it was computed with. A reading captured `age` seconds before
// the current cycle is compared with the model at its capture time, interpolated linearly
// between the two cycles around it (or between the last committed cycle and the current
// one, which is not in the history yet).
//
// Fixed capacity, allocated by the constructor: push() and at() never allocate. When it is
// full, the oldest entry drops out.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <vector>

namespace tasc {

template <int NZ, int NU>
class ModelHistory {
 public:
  using VectorZ = Eigen::Matrix<double, NZ, 1>;
  using VectorU = Eigen::Matrix<double, NU, 1>;

  struct Entry {
    double t = 0;                 // s, the cycle's time
    VectorZ z = VectorZ::Zero();  // the model measurements at the cycle's state
    VectorU u = VectorU::Zero();  // chi_u_hat of that state
  };

  /// `capacity` cycles (at least 0).
  explicit ModelHistory(int capacity = 0) : entries_(static_cast<std::size_t>(std::max(capacity, 0))) {}

  int capacity() const { return static_cast<int>(entries_.size()); }
  int size() const { return size_; }
  void clear() { size_ = head_ = 0; }

  /// The i-th entry, 0 the oldest (0 <= i < size()).
  const Entry& operator[](int i) const {
    return entries_[static_cast<std::size_t>((head_ + capacity() - size_ + i) % capacity())];
  }
  /// The time of the oldest entry (size() > 0).
  double oldest() const { return (*this)[0].t; }

  /// Appends the newest entry (its time after every earlier entry's); the oldest drops out
  /// when the history is full. Does nothing when the capacity is 0.
  void push(double t, const VectorZ& z, const VectorU& u) {
    if (entries_.empty()) return;
    Entry& e = entries_[static_cast<std::size_t>(head_)];
    e.t = t;
    e.z = z;
    e.u = u;
    head_ = (head_ + 1) % capacity();
    size_ = std::min(size_ + 1, capacity());
  }

  /// True if at() can answer for time t with `now_t` the current cycle's time: t is not
  /// after now_t, and it is now_t itself or not before the oldest entry.
  bool reaches(double t, double now_t) const {
    return t == now_t || (t < now_t && size_ > 0 && t >= oldest());
  }

  /// z_model and chi_u_hat at time t, linearly interpolated between the entries around it,
  /// `now` (the current cycle, not pushed yet) the newest point. At an entry's own time its
  /// values exactly. False (nothing written) unless reaches(t, now.t).
  bool at(double t, const Entry& now, VectorZ& z, VectorU& u) const {
    if (!reaches(t, now.t)) return false;
    if (t == now.t) {
      z = now.z;
      u = now.u;
      return true;
    }
    // The last entry at or before t (binary search; the entries' times increase).
    int lo = 0, hi = size_ - 1;
    while (lo < hi) {
      const int mid = (lo + hi + 1) / 2;
      if ((*this)[mid].t <= t)
        lo = mid;
      else
        hi = mid - 1;
    }
    const Entry& a = (*this)[lo];
    const Entry& b = lo + 1 < size_ ? (*this)[lo + 1] : now;
    const double w = (t - a.t) / (b.t - a.t);
    z = a.z + w * (b.z - a.z);
    u = a.u + w * (b.u - a.u);
    return true;
  }

 private:
  std::vector<Entry> entries_;
  int size_ = 0, head_ = 0;  // head_: the slot the next push() writes
};

}  // namespace tasc
