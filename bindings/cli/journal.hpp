// The run's log to the journal when `tasc` runs under systemd (tasc@.service): the loop's
// log (tasc/loop/log.hpp) goes through sd-journal with its priority instead of as plain
// lines on stderr, which the journal would file all at one priority.
#pragma once

namespace tasc::cli {

/// stderr is the journal's stream: JOURNAL_STREAM ("DEVICE:INODE", set by systemd for a
/// service whose stderr goes to the journal) names stderr's device and inode.
bool stderr_is_journal();
/// Sends the log to the journal (loop::set_log_sink) if stderr_is_journal() and journald's
/// socket is there; returns whether. A message the journal refuses goes to stderr.
bool log_to_journal_under_systemd();

}  // namespace tasc::cli
