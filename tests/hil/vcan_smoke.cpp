// tasc-hil-vcan-smoke: the first hardware-in-the-loop check, run inside the HIL VM
// (tests/hil/run-vm.sh) on vcan0. Two CAN_RAW sockets, a receive filter, error frames
// enabled, non-blocking I/O with poll; then timing figures of the emulated machine
// (1 ms clock_nanosleep periods, CAN round trips) for choosing rates of later tests.
// Prints PASS/FAIL lines; exit 0 only if every check passed.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <vector>

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  std::printf("%s: %s\n", ok ? "PASS" : "FAIL", what);
  if (!ok) ++failures;
}

int open_can(const char* ifname) {
  const int s = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    std::printf("FAIL: socket(PF_CAN, SOCK_RAW, CAN_RAW): %s\n", std::strerror(errno));
    return -1;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(ifname));
  if (addr.can_ifindex == 0 || bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    std::printf("FAIL: bind to %s: %s\n", ifname, std::strerror(errno));
    close(s);
    return -1;
  }
  return s;
}

can_frame make_frame(canid_t id, std::uint8_t len, std::uint8_t seed) {
  can_frame f{};
  f.can_id = id;
  f.len = len;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(seed + 17 * i);
  return f;
}

bool send_frame(int s, const can_frame& f) {
  const ssize_t n = write(s, &f, sizeof f);
  if (n != static_cast<ssize_t>(sizeof f)) {
    std::printf("FAIL: write id 0x%x: %s\n", f.can_id, n < 0 ? std::strerror(errno) : "short write");
    return false;
  }
  return true;
}

// One frame within timeout_ms, or false.
bool recv_frame(int s, can_frame& f, int timeout_ms) {
  pollfd p{s, POLLIN, 0};
  const int r = poll(&p, 1, timeout_ms);
  if (r <= 0 || !(p.revents & POLLIN)) return false;
  return read(s, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
}

bool same(const can_frame& a, const can_frame& b) {
  return a.can_id == b.can_id && a.len == b.len && std::memcmp(a.data, b.data, a.len) == 0;
}

double now_s() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void percentiles(const char* what, std::vector<double>& us) {
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) {
    return us[static_cast<std::size_t>(q * static_cast<double>(us.size() - 1))];
  };
  double sum = 0;
  for (double v : us) sum += v;
  std::printf("TIMING: %s: n %zu, mean %.1f us, p50 %.1f us, p99 %.1f us, max %.1f us\n", what, us.size(),
              sum / static_cast<double>(us.size()), at(0.5), at(0.99), us.back());
}

}  // namespace

int main(int argc, char** argv) {
  const char* ifname = argc > 1 ? argv[1] : "vcan0";
  std::setvbuf(stdout, nullptr, _IOLBF, 0);

  const int tx = open_can(ifname);
  const int rx = open_can(ifname);
  check(tx >= 0 && rx >= 0, "two CAN_RAW sockets bound to vcan0");
  if (tx < 0 || rx < 0) return 1;

  // Standard ids 0x100..0x10f only (no extended, no RTR frames), plus every error class.
  can_filter filter{};
  filter.can_id = 0x100;
  filter.can_mask = (CAN_SFF_MASK & ~0x00fU) | CAN_EFF_FLAG | CAN_RTR_FLAG;
  check(setsockopt(rx, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter) == 0,
        "CAN_RAW_FILTER 0x100/0x7f0");
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  check(setsockopt(rx, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) == 0,
        "CAN_RAW_ERR_FILTER all error classes");
  can_err_mask_t got_mask = 0;
  socklen_t got_len = sizeof got_mask;
  check(getsockopt(rx, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &got_mask, &got_len) == 0 && got_mask == CAN_ERR_MASK,
        "CAN_RAW_ERR_FILTER reads back");

  can_frame f{};
  check(read(rx, &f, sizeof f) < 0 && (errno == EAGAIN || errno == EWOULDBLOCK),
        "non-blocking read on an empty socket gives EAGAIN");

  // Sent in this order; the bus keeps the order, so receiving the last one proves the
  // filtered-out ones in between were dropped, not late.
  const can_frame a = make_frame(0x101, 8, 1);
  const can_frame out_sff = make_frame(0x200, 4, 2);
  const can_frame b = make_frame(0x10a, 3, 3);
  const can_frame out_eff = make_frame(0x105 | CAN_EFF_FLAG, 8, 4);  // same low bits, extended
  const can_frame c = make_frame(0x10f, 0, 5);
  bool sent = true;
  for (const can_frame* s : {&a, &out_sff, &b, &out_eff, &c}) sent = send_frame(tx, *s) && sent;
  check(sent, "5 frames written");

  can_frame r1{}, r2{}, r3{}, extra{};
  check(recv_frame(rx, r1, 1000) && same(r1, a), "frame 0x101 (8 bytes) received with its data");
  check(recv_frame(rx, r2, 1000) && same(r2, b),
        "frame 0x10a (3 bytes) received next: 0x200 was filtered out");
  check(recv_frame(rx, r3, 1000) && same(r3, c),
        "frame 0x10f (0 bytes) received next: extended 0x105 was filtered out");
  check(!recv_frame(rx, extra, 200), "nothing else received (filtered ids stay out)");
  check(!recv_frame(tx, extra, 50), "the sending socket does not see its own frames");

  // ----- timing of the emulated machine --------------------------------------------------
  {
    constexpr int n = 1000;
    std::vector<double> late_us;
    late_us.reserve(n);
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    const double t0 = now_s();
    for (int i = 0; i < n; ++i) {
      next.tv_nsec += 1000000;
      if (next.tv_nsec >= 1000000000) {
        next.tv_nsec -= 1000000000;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      timespec t{};
      clock_gettime(CLOCK_MONOTONIC, &t);
      late_us.push_back(1e6 * static_cast<double>(t.tv_sec - next.tv_sec) +
                        1e-3 * static_cast<double>(t.tv_nsec - next.tv_nsec));
    }
    const double total = now_s() - t0;
    std::printf("TIMING: 1000 x 1 ms clock_nanosleep (absolute, periodic): %.3f s total\n", total);
    percentiles("wake-up lateness", late_us);
  }
  {
    constexpr int n = 1000;
    const double t0 = now_s();
    for (int i = 0; i < n; ++i) {
      const timespec d{0, 1000000};
      clock_nanosleep(CLOCK_MONOTONIC, 0, &d, nullptr);
    }
    std::printf("TIMING: 1000 x 1 ms clock_nanosleep (relative): %.3f s total\n", now_s() - t0);
  }
  {
    constexpr int n = 1000;
    std::vector<double> rtt_us;
    rtt_us.reserve(n);
    bool ok = true;
    for (int i = 0; i < n && ok; ++i) {
      const can_frame p = make_frame(0x100 | static_cast<canid_t>(i & 0xf), 8, static_cast<std::uint8_t>(i));
      const double t0 = now_s();
      can_frame q{};
      ok = send_frame(tx, p) && recv_frame(rx, q, 1000) && same(p, q);
      rtt_us.push_back(1e6 * (now_s() - t0));
    }
    check(ok, "1000 frames sent and received in order");
    if (ok) percentiles("CAN write->poll->read on vcan0", rtt_us);
  }

  close(tx);
  close(rx);
  std::printf("%s: vcan smoke test, %d failure(s)\n", failures == 0 ? "PASS" : "FAIL", failures);
  return failures == 0 ? 0 : 1;
}
