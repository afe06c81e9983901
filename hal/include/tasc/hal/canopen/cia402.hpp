// The CiA 402 power state machine: the states as the statusword shows them, the
// controlword commands, the drive's transitions (used by the simulated drives) and the
// master's next controlword towards "operation enabled" (used by the master). Pure.
#pragma once

#include <cstdint>
#include <string_view>

namespace tasc::hal::canopen {

enum class Cia402State : std::uint8_t {
  not_ready_to_switch_on,
  switch_on_disabled,
  ready_to_switch_on,
  switched_on,
  operation_enabled,
  quick_stop_active,
  fault_reaction_active,
  fault,
  unknown,  // a statusword that matches no state
};
std::string_view to_string(Cia402State s);

/// The state a statusword shows (bits 0-3, 5, 6).
Cia402State state_from_statusword(std::uint16_t statusword);
/// A statusword for a state (voltage enabled while powered; remote bit 9 set).
std::uint16_t statusword_for(Cia402State s);
inline constexpr std::uint16_t kStatusFault = 0x0008, kStatusWarning = 0x0080;

// Controlwords the master sends (CiA 402 Table 29).
inline constexpr std::uint16_t kCwShutdown = 0x0006;
inline constexpr std::uint16_t kCwSwitchOn = 0x0007;  // also "disable operation"
inline constexpr std::uint16_t kCwEnableOperation = 0x000F;
inline constexpr std::uint16_t kCwQuickStop = 0x0002;
inline constexpr std::uint16_t kCwDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCwFaultReset = 0x0080;  // acts on the rising edge of bit 7

enum class Cia402Command : std::uint8_t {
  none,
  shutdown,
  switch_on,
  enable_operation,
  disable_voltage,
  quick_stop,
  fault_reset,
};
/// The command of a controlword; fault_reset needs the previous controlword (edge).
Cia402Command command_from_controlword(std::uint16_t controlword, std::uint16_t previous);

/// A drive's transition on a command (CiA 402 transitions 2..12, 15; faults are raised by
/// the drive itself, transitions 13 and 14). stopped: the motor is at standstill, which
/// completes a quick stop (transition 12).
Cia402State drive_transition(Cia402State s, Cia402Command c, bool stopped);

/// The master's controlword for a drive in state s towards operation enabled; with
/// enable false it holds the drive in "switched on" at most. reset_edge alternates the
/// fault-reset bit so that the drive sees a rising edge.
std::uint16_t controlword_towards_enabled(Cia402State s, bool enable, bool reset_edge);

}  // namespace tasc::hal::canopen
