// Shared by the hal tests: a configuration's parse error as text, and the master's bring-up
// against simulated drives in simulated time.
#pragma once

#include <gtest/gtest.h>
#include <tasc/hal/canopen/master.hpp>
#include <tasc/hal/hal_config.hpp>

#include <cstdint>
#include <string>

namespace tasc::hal::test {

/// The ConfigError of parsing text (named source), or "no error".
inline std::string config_error_of(const std::string& text, const std::string& source) {
  try {
    parse_hal_config(text, source);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

/// configure() until configured (settle(ns) runs the drives while the master waits), then
/// start() and cycle() until every drive is operation enabled.
template <class Settle, class Cycle>
::testing::AssertionResult bring_up_master(canopen::CanopenMaster& master, const std::int64_t& now,
                                           Settle settle, Cycle cycle) {
  using canopen::MasterPhase;
  master.configure(now);
  for (int k = 0; k < 2000 && master.phase() == MasterPhase::configuring; ++k) {
    settle(100'000);
    master.read(now);
  }
  if (master.phase() != MasterPhase::configured)
    return ::testing::AssertionFailure() << "not configured: " << master.fault().describe();
  master.start(now);
  for (int k = 0; k < 100 && master.phase() == MasterPhase::enabling; ++k) cycle();
  if (master.phase() != MasterPhase::operational)
    return ::testing::AssertionFailure() << "not operational: " << master.fault().describe();
  return ::testing::AssertionSuccess();
}

}  // namespace tasc::hal::test
