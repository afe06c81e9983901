#include <tasc/loop/log.hpp>

#include <atomic>
#include <cstdarg>
#include <cstdio>

namespace tasc::loop {

namespace {

std::atomic<int> g_level{static_cast<int>(LogLevel::info)};
std::atomic<LogSink> g_sink{nullptr};

constexpr struct {
  LogLevel level;
  const char* name;
  const char* prefix;  // on stderr, after "tasc: "
} kLevels[] = {{LogLevel::error, "error", "error: "},
               {LogLevel::warn, "warn", "warning: "},
               {LogLevel::info, "info", ""},
               {LogLevel::debug, "debug", "debug: "}};

}  // namespace

bool parse_log_level(std::string_view text, LogLevel& level) {
  for (const auto& l : kLevels)
    if (text == l.name) {
      level = l.level;
      return true;
    }
  return false;
}

const char* log_level_name(LogLevel level) {
  for (const auto& l : kLevels)
    if (l.level == level) return l.name;
  return "?";
}

void set_log_level(LogLevel level) {
  g_level.store(static_cast<int>(level), std::memory_order_relaxed);
}
LogLevel log_level() {
  return static_cast<LogLevel>(g_level.load(std::memory_order_relaxed));
}
bool log_enabled(LogLevel level) {
  return static_cast<int>(level) <= g_level.load(std::memory_order_relaxed);
}

void set_log_sink(LogSink sink) {
  g_sink.store(sink, std::memory_order_release);
}

void log(LogLevel level, const char* format, ...) {
  if (!log_enabled(level)) return;
  char message[2048];
  va_list args;
  va_start(args, format);
  std::vsnprintf(message, sizeof message, format, args);
  va_end(args);
  const LogSink sink = g_sink.load(std::memory_order_acquire);
  if (sink && sink(level, message)) return;
  const char* prefix = "";
  for (const auto& l : kLevels)
    if (l.level == level) prefix = l.prefix;
  std::fprintf(stderr, "tasc: %s%s\n", prefix, message);
  std::fflush(stderr);
}

}  // namespace tasc::loop
