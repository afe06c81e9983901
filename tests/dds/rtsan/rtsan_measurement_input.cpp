// tasc-rtsan-dds-measurement: the cycle side of the DDS measurement input under
// RealtimeSanitizer. A publisher thread in this process sends frames of 64 values (all equal to
// the frame number) over loopback; the main thread, as the cycle would, calls
// DdsMeasurementInput::sample() inside __rtsan_realtime_enter() / __rtsan_realtime_exit() until
// it has seen --frames distinct frames arrive. A malloc, free, mutex lock, sleep or syscall in
// sample() aborts with "Real-time violation" and a stack trace.
//
//   tasc-rtsan-dds-measurement --domain N [--frames K]   must finish, exit status 0
//   ... --allocate-in-section   new/delete in the section right after sample(): must abort
//   ... --lock-in-section       a std::mutex lock in the section right before sample(): must abort
#include <tasc/dds/measurement.hpp>
#include <tasc/realtime/rt_setup.hpp>

#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

extern "C" void __rtsan_realtime_enter();
extern "C" void __rtsan_realtime_exit();

namespace {

enum class Inject { none, allocate, lock };
std::mutex g_mutex;

int run(int domain, std::uint64_t frames, Inject inject) {
  using namespace tasc;
  dds::MeasurementStream s;
  s.network.domain_id = domain;
  s.network.ns = "rtsan" + std::to_string(getpid()) + "/tasc";
  s.sensor = "camera";
  for (int k = 0; k < hal::kMaxSourceValues; ++k) s.values.push_back("p" + std::to_string(k));
  dds::DdsMeasurementInput in({s});
  std::string error;
  if (!in.start(error)) {
    std::fprintf(stderr, "FAIL: %s\n", error.c_str());
    return 1;
  }
  const std::int64_t base = realtime::monotonic_ns() - 10'000'000'000;
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> published{0};
  std::string publisher_error;
  std::thread publisher([&] {
    try {
      dds::DdsMeasurementPublisher pub(s);
      std::vector<double> v(s.values.size());
      for (std::uint64_t f = 1; !stop; ++f) {
        for (auto& x : v) x = static_cast<double>(f);
        pub.publish(base + static_cast<std::int64_t>(f), v);
        published = f;
        if (f % 16 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    } catch (const std::exception& e) {
      publisher_error = e.what();
    }
  });

  std::array<hal::MeasurementReading, hal::kMaxSourceValues> r;
  std::uint64_t reads = 0, changes = 0, torn = 0;
  double last = 0;
  const std::int64_t end = realtime::monotonic_ns() + 60'000'000'000;  // an upper bound only
  while (changes < frames && realtime::monotonic_ns() < end && publisher_error.empty()) {
    const bool inject_now = changes == 10 && inject != Inject::none;
    __rtsan_realtime_enter();
    if (inject_now && inject == Inject::lock) {
      g_mutex.lock();
      g_mutex.unlock();
    }
    in.sample(0, r);
    if (inject_now && inject == Inject::allocate) {
      int* volatile p = new int(1);
      delete p;
    }
    __rtsan_realtime_exit();
    ++reads;
    if (!r[0].valid) continue;
    for (const auto& x : r) torn += x.value != r[0].value || x.stamp_ns != r[0].stamp_ns;
    if (r[0].value != last) ++changes;
    last = r[0].value;
  }
  stop = true;
  publisher.join();
  const auto st = in.stats();
  in.stop();
  if (!publisher_error.empty()) {
    std::fprintf(stderr, "FAIL: publisher: %s\n", publisher_error.c_str());
    return 1;
  }
  if (changes < frames || torn != 0 || st.rejected_total() != 0) {
    std::fprintf(stderr, "FAIL: %llu of %llu frames seen, %llu torn reads, %llu rejected (%s)\n",
                 static_cast<unsigned long long>(changes), static_cast<unsigned long long>(frames),
                 static_cast<unsigned long long>(torn), static_cast<unsigned long long>(st.rejected_total()),
                 st.last_rejection.c_str());
    return 1;
  }
  std::printf(
      "DdsMeasurementInput::sample() ran %llu times in RealtimeSanitizer's real-time context without a "
      "violation while %llu frames arrived (%llu published, %llu accepted)\n",
      static_cast<unsigned long long>(reads), static_cast<unsigned long long>(changes),
      static_cast<unsigned long long>(published.load()), static_cast<unsigned long long>(st.accepted));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int domain = -1;
  std::uint64_t frames = 200;
  Inject inject = Inject::none;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--domain" && i + 1 < argc) {
      domain = std::atoi(argv[++i]);
    } else if (a == "--frames" && i + 1 < argc) {
      frames = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--allocate-in-section") {
      inject = Inject::allocate;
    } else if (a == "--lock-in-section") {
      inject = Inject::lock;
    } else {
      std::fprintf(stderr, "tasc-rtsan-dds-measurement: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  if (domain < 0) {
    std::fprintf(stderr, "tasc-rtsan-dds-measurement: --domain N is required\n");
    return 2;
  }
  try {
    return run(domain, frames, inject);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "FAIL: %s\n", e.what());
    return 1;
  }
}
