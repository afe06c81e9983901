#include "journal.hpp"

#include <tasc/loop/log.hpp>

#include <sys/stat.h>
#include <systemd/sd-journal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace tasc::cli {

namespace {

bool journal_sink(loop::LogLevel level, const char* message) {
  return sd_journal_send("MESSAGE=%s", message, "PRIORITY=%d", static_cast<int>(level),
                         "SYSLOG_IDENTIFIER=tasc", "TASC_LOG_LEVEL=%s", loop::log_level_name(level),
                         nullptr) >= 0;
}

}  // namespace

bool stderr_is_journal() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (!stream) return false;
  unsigned long long device = 0, inode = 0;
  char rest = 0;
  if (std::sscanf(stream, "%llu:%llu%c", &device, &inode, &rest) != 2) return false;
  struct stat st {};
  if (fstat(STDERR_FILENO, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == device &&
         static_cast<unsigned long long>(st.st_ino) == inode;
}

bool log_to_journal_under_systemd() {
  // sd-journal drops a message silently when journald's socket is not there: stderr then.
  if (!stderr_is_journal() || access("/run/systemd/journal/socket", W_OK) != 0) return false;
  loop::set_log_sink(&journal_sink);
  return true;
}

}  // namespace tasc::cli
