// The run's log: messages with a level, to stderr or, through a sink the face sets, to the
// journal (`tasc` under systemd: bindings/cli/journal.cpp). Not real-time: never from the
// cycle (it formats and writes); the fast loop, the logging thread and the set-up only.
#pragma once

#include <string_view>

namespace tasc::loop {

/// The levels, with the journal's (syslog's) priority numbers.
enum class LogLevel : int { error = 3, warn = 4, info = 6, debug = 7 };

/// "error", "warn", "info", "debug" into `level`; false (level untouched) for anything else.
bool parse_log_level(std::string_view text, LogLevel& level);
/// "error", "warn", "info", "debug".
const char* log_level_name(LogLevel level);
/// Messages above `level` are dropped (process-wide; the default is info).
void set_log_level(LogLevel level);
LogLevel log_level();
bool log_enabled(LogLevel level);

/// Where a message that passed the level goes: nullptr (the default) writes
/// "tasc: warning: MESSAGE" to stderr. A sink that returns false could not deliver it: the
/// message then goes to stderr.
using LogSink = bool (*)(LogLevel level, const char* message);
void set_log_sink(LogSink sink);

/// One message (printf format, no trailing newline), if `level` passes the log level.
void log(LogLevel level, const char* format, ...) __attribute__((format(printf, 2, 3)));

}  // namespace tasc::loop
