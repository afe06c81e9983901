#include <tasc/hal/canopen/cia402.hpp>

namespace tasc::hal::canopen {

std::string_view to_string(Cia402State s) {
  switch (s) {
    case Cia402State::not_ready_to_switch_on: return "not ready to switch on";
    case Cia402State::switch_on_disabled: return "switch on disabled";
    case Cia402State::ready_to_switch_on: return "ready to switch on";
    case Cia402State::switched_on: return "switched on";
    case Cia402State::operation_enabled: return "operation enabled";
    case Cia402State::quick_stop_active: return "quick stop active";
    case Cia402State::fault_reaction_active: return "fault reaction active";
    case Cia402State::fault: return "fault";
    case Cia402State::unknown: break;
  }
  return "unknown";
}

Cia402State state_from_statusword(std::uint16_t sw) {
  switch (sw & 0x4F) {  // states without bit 5 in their pattern
    case 0x00: return Cia402State::not_ready_to_switch_on;
    case 0x40: return Cia402State::switch_on_disabled;
    case 0x0F: return Cia402State::fault_reaction_active;
    case 0x08: return Cia402State::fault;
    default: break;
  }
  switch (sw & 0x6F) {
    case 0x21: return Cia402State::ready_to_switch_on;
    case 0x23: return Cia402State::switched_on;
    case 0x27: return Cia402State::operation_enabled;
    case 0x07: return Cia402State::quick_stop_active;
    default: return Cia402State::unknown;
  }
}

std::uint16_t statusword_for(Cia402State s) {
  constexpr std::uint16_t remote = 0x0200, voltage = 0x0010;
  switch (s) {
    case Cia402State::not_ready_to_switch_on: return remote;
    case Cia402State::switch_on_disabled: return remote | 0x40;
    case Cia402State::ready_to_switch_on: return remote | voltage | 0x21;
    case Cia402State::switched_on: return remote | voltage | 0x23;
    case Cia402State::operation_enabled: return remote | voltage | 0x27;
    case Cia402State::quick_stop_active: return remote | voltage | 0x07;
    case Cia402State::fault_reaction_active: return remote | voltage | 0x0F;
    case Cia402State::fault: return remote | 0x08;
    case Cia402State::unknown: break;
  }
  return 0x00FF;  // no valid state
}

Cia402Command command_from_controlword(std::uint16_t cw, std::uint16_t previous) {
  if ((cw & 0x80) != 0) return (previous & 0x80) == 0 ? Cia402Command::fault_reset : Cia402Command::none;
  if ((cw & 0x02) == 0) return Cia402Command::disable_voltage;  // 0xxx xx0x
  if ((cw & 0x06) == 0x02) return Cia402Command::quick_stop;    // 0xxx x01x
  if ((cw & 0x07) == 0x06) return Cia402Command::shutdown;      // 0xxx x110
  if ((cw & 0x0F) == 0x07) return Cia402Command::switch_on;     // 0xxx 0111 (= disable operation)
  return Cia402Command::enable_operation;                       // 0xxx 1111
}

Cia402State drive_transition(Cia402State s, Cia402Command c, bool stopped) {
  using S = Cia402State;
  using C = Cia402Command;
  switch (s) {
    case S::not_ready_to_switch_on: return S::switch_on_disabled;  // transition 1, automatic
    case S::switch_on_disabled: return c == C::shutdown ? S::ready_to_switch_on : s;  // 2
    case S::ready_to_switch_on:
      if (c == C::switch_on) return S::switched_on;                                     // 3
      if (c == C::enable_operation) return S::operation_enabled;                        // 3 + 4
      if (c == C::disable_voltage || c == C::quick_stop) return S::switch_on_disabled;  // 7
      return s;
    case S::switched_on:
      if (c == C::enable_operation) return S::operation_enabled;                        // 4
      if (c == C::shutdown) return S::ready_to_switch_on;                               // 6
      if (c == C::disable_voltage || c == C::quick_stop) return S::switch_on_disabled;  // 10
      return s;
    case S::operation_enabled:
      if (c == C::switch_on) return S::switched_on;               // 5
      if (c == C::shutdown) return S::ready_to_switch_on;         // 8
      if (c == C::disable_voltage) return S::switch_on_disabled;  // 9
      if (c == C::quick_stop) return S::quick_stop_active;        // 11
      return s;
    case S::quick_stop_active:
      if (c == C::disable_voltage || stopped) return S::switch_on_disabled;  // 12
      return s;
    case S::fault_reaction_active: return S::fault;                         // 14, once the reaction is done
    case S::fault: return c == C::fault_reset ? S::switch_on_disabled : s;  // 15
    case S::unknown: break;
  }
  return s;
}

std::uint16_t controlword_towards_enabled(Cia402State s, bool enable, bool reset_edge) {
  using S = Cia402State;
  switch (s) {
    case S::switch_on_disabled: return kCwShutdown;
    case S::ready_to_switch_on: return kCwSwitchOn;
    case S::switched_on: return enable ? kCwEnableOperation : kCwSwitchOn;
    case S::operation_enabled: return enable ? kCwEnableOperation : kCwSwitchOn;
    case S::quick_stop_active: return kCwQuickStop;  // let the quick stop complete
    case S::fault: return reset_edge ? kCwFaultReset : kCwDisableVoltage;
    case S::not_ready_to_switch_on:
    case S::fault_reaction_active:
    case S::unknown: break;
  }
  return kCwDisableVoltage;
}

}  // namespace tasc::hal::canopen
