// The real-time section of a cycle: what runs between the cycle's wake-up and its next
// sleep. PeriodicRunner calls Hooks::begin(cycle) / Hooks::end(cycle) around it.
//
// DefaultCycleHooks does nothing, except in a build with -DTASC_RTSAN (the RealtimeSanitizer
// test, tests/realtime/rtsan/), where it enters and leaves RealtimeSanitizer's real-time
// context: any malloc, free, mutex lock, sleep, file or socket call inside the section then
// aborts the program with a stack trace. Tests may pass their own hooks (e.g. an allocation
// counter around each cycle).
#pragma once

#include <cstdint>

#if defined(TASC_RTSAN)
// LLVM 19 ships the runtime (libclang_rt.rtsan) but no header and no -fsanitize=realtime.
extern "C" void __rtsan_realtime_enter();
extern "C" void __rtsan_realtime_exit();
#endif

namespace tasc::realtime {

struct DefaultCycleHooks {
  static void begin(std::uint64_t /*cycle*/) noexcept {
#if defined(TASC_RTSAN)
    __rtsan_realtime_enter();
#endif
  }
  static void end(std::uint64_t /*cycle*/) noexcept {
#if defined(TASC_RTSAN)
    __rtsan_realtime_exit();
#endif
  }
};

}  // namespace tasc::realtime
