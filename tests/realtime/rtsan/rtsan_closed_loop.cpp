// tasc-rtsan-closed-loop: the RoSta closed loop of `tasc run` (ClosedLoop<rosta> in the
// periodic runner, real-time mode) under RealtimeSanitizer. Built with -DTASC_RTSAN, so each
// cycle's real-time section (wake-up to the next sleep: read, compute, write, statistics,
// ring hand-over) runs between __rtsan_realtime_enter() and __rtsan_realtime_exit(); a
// malloc, free, mutex lock, sleep or file call in it aborts with "Real-time violation" and a
// stack trace.
//
//   tasc-rtsan-closed-loop [--seconds S]       the real cycle: must finish, exit status 0
//   ... --allocate-in-cycle                    new/delete in cycle 100's real-time section,
//                                              after its publish step: must abort
//   ... --lock-in-cycle                        a std::mutex lock in cycle 100's section,
//                                              right after it was entered: must abort
// The two injections sit at the two ends of the section, so their detection shows that the
// whole section between them is checked.
#include <tasc/loop/closed_loop.hpp>

#include <rosta/rosta.hpp>

#include <cstdio>
#include <cstring>
#include <exception>
#include <mutex>
#include <string>

namespace {

enum class Inject { none, allocate, lock };
Inject g_inject = Inject::none;
constexpr std::uint64_t kInjectCycle = 100;
std::mutex g_mutex;

struct InjectingHooks {
  static void begin(std::uint64_t cycle) noexcept {
    tasc::realtime::DefaultCycleHooks::begin(cycle);  // __rtsan_realtime_enter()
    if (g_inject == Inject::lock && cycle == kInjectCycle) {
      g_mutex.lock();
      g_mutex.unlock();
    }
  }
  static void end(std::uint64_t cycle) noexcept {
    if (g_inject == Inject::allocate && cycle == kInjectCycle) {
      int* volatile p = new int(1);
      delete p;
    }
    tasc::realtime::DefaultCycleHooks::end(cycle);  // __rtsan_realtime_exit()
  }
};

}  // namespace

int main(int argc, char** argv) {
  tasc::loop::RunSettings s;  // RoSta, 1 kHz, as `tasc run`
  s.realtime = true;
  s.seconds = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--allocate-in-cycle") {
      g_inject = Inject::allocate;
    } else if (a == "--lock-in-cycle") {
      g_inject = Inject::lock;
    } else if (a == "--seconds" && i + 1 < argc) {
      s.seconds = std::stod(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: %s [--seconds S] [--allocate-in-cycle | --lock-in-cycle]\n", argv[0]);
      return 2;
    }
  }
  try {
    tasc::loop::ClosedLoop<tasc::tasks::rosta::Task> loop(s);
    const tasc::loop::RunResult r =
        g_inject == Inject::none ? loop.run_realtime() : loop.run_realtime<InjectingHooks>();
    const auto& p = r.realtime.report;
    std::printf(
        "rtsan: %llu cycles of the RoSta closed loop (%llu periods, %llu overruns) ran in "
        "RealtimeSanitizer's real-time context without a violation; kernel faults 0x%x, runner faults %s, "
        "%s\n",
        static_cast<unsigned long long>(p.cycles), static_cast<unsigned long long>(p.periods),
        static_cast<unsigned long long>(p.overruns), r.faults,
        tasc::realtime::runner_faults_text(p.faults).c_str(), r.converged ? "converged" : "not converged");
    if (g_inject != Inject::none) {
      std::printf("rtsan: the injected violation was NOT reported\n");
      return 3;
    }
    return p.cycles > kInjectCycle && r.faults == 0 && p.faults == 0 ? 0 : 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tasc-rtsan-closed-loop: %s\n", e.what());
    return 5;
  }
}
