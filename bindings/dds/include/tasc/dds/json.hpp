// The DDS messages as JSON (`tasc monitor --json`, `tasc set --json`), one line each, by the
// one JSON writer (tasc/json.hpp): NaN and inf are null, as in `tasc run --json`.
#pragma once

#include <cstdint>
#include <string>

#include "tasc_msgs.h"

namespace tasc::dds {

/// {"state": {...}} of one State sample; take_ns: when it was taken (CLOCK_MONOTONIC).
std::string state_json(const tasc_msgs_msg_dds__State_& s, std::int64_t take_ns);
/// {"diagnostics": {...}}; seconds_after_start: when it arrived, after the monitor started.
std::string diagnostics_json(const tasc_msgs_msg_dds__Diagnostics_& d, double seconds_after_start);
/// {"accepted": ..., "reason": ..., "applied_cycle": ...}: the reply to `tasc set`.
std::string reply_json(bool accepted, const std::string& reason, std::uint64_t applied_cycle);

}  // namespace tasc::dds
