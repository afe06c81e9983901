// The version of this build: `tasc --version`, the run summary (summary_text, summary_json)
// and the DDS diagnostics say it.
#pragma once

namespace tasc::loop {

/// "tasc 0.1.0 (git 0123456789ab)": the project version and the source's git commit at build
/// time ("-dirty" with uncommitted changes, "unknown" without git).
const char* version_text();

}  // namespace tasc::loop
