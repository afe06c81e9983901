// The CiA 402 state machine: statusword decoding of every state, controlword commands,
// every drive transition and the master's controlword towards operation enabled.
#include <gtest/gtest.h>
#include <tasc/hal/canopen/cia402.hpp>

namespace {
using namespace tasc::hal::canopen;
using S = Cia402State;
using C = Cia402Command;

TEST(Cia402, StatuswordOfEveryStateDecodesBack) {
  for (S s : {S::not_ready_to_switch_on, S::switch_on_disabled, S::ready_to_switch_on, S::switched_on,
              S::operation_enabled, S::quick_stop_active, S::fault_reaction_active, S::fault})
    EXPECT_EQ(state_from_statusword(statusword_for(s)), s) << to_string(s);
}

TEST(Cia402, StatuswordPatternsFromTheStandard) {
  EXPECT_EQ(state_from_statusword(0x0000), S::not_ready_to_switch_on);
  EXPECT_EQ(state_from_statusword(0x0040), S::switch_on_disabled);
  EXPECT_EQ(state_from_statusword(0x0060), S::switch_on_disabled);  // bit 5 is "don't care" here
  EXPECT_EQ(state_from_statusword(0x0021), S::ready_to_switch_on);
  EXPECT_EQ(state_from_statusword(0x0233), S::switched_on);        // + voltage, remote
  EXPECT_EQ(state_from_statusword(0x0637), S::operation_enabled);  // + target reached
  EXPECT_EQ(state_from_statusword(0x0007), S::quick_stop_active);
  EXPECT_EQ(state_from_statusword(0x000F), S::fault_reaction_active);
  EXPECT_EQ(state_from_statusword(0x0008), S::fault);
  EXPECT_EQ(state_from_statusword(0x0028), S::fault);
  EXPECT_EQ(state_from_statusword(0x0001), S::unknown);
  EXPECT_EQ(state_from_statusword(0x0061), S::unknown);  // ready with switch-on-disabled bit
}

TEST(Cia402, ControlwordCommands) {
  EXPECT_EQ(command_from_controlword(kCwShutdown, 0), C::shutdown);
  EXPECT_EQ(command_from_controlword(kCwSwitchOn, 0), C::switch_on);
  EXPECT_EQ(command_from_controlword(kCwEnableOperation, 0), C::enable_operation);
  EXPECT_EQ(command_from_controlword(kCwQuickStop, 0), C::quick_stop);
  EXPECT_EQ(command_from_controlword(kCwDisableVoltage, 0), C::disable_voltage);
  EXPECT_EQ(command_from_controlword(0x000B, 0), C::quick_stop);  // 0xxx x01x
  EXPECT_EQ(command_from_controlword(kCwFaultReset, 0), C::fault_reset);
  EXPECT_EQ(command_from_controlword(kCwFaultReset, kCwFaultReset), C::none);  // no edge
}

struct Transition {
  S from;
  C command;
  S to;
};

TEST(Cia402, EveryDriveTransition) {
  const Transition table[] = {
      {S::not_ready_to_switch_on, C::none, S::switch_on_disabled},  // 1
      {S::switch_on_disabled, C::shutdown, S::ready_to_switch_on},  // 2
      {S::switch_on_disabled, C::enable_operation, S::switch_on_disabled},
      {S::ready_to_switch_on, C::switch_on, S::switched_on},  // 3
      {S::ready_to_switch_on, C::enable_operation, S::operation_enabled},
      {S::switched_on, C::enable_operation, S::operation_enabled},         // 4
      {S::operation_enabled, C::switch_on, S::switched_on},                // 5 disable operation
      {S::switched_on, C::shutdown, S::ready_to_switch_on},                // 6
      {S::ready_to_switch_on, C::disable_voltage, S::switch_on_disabled},  // 7
      {S::ready_to_switch_on, C::quick_stop, S::switch_on_disabled},       // 7
      {S::operation_enabled, C::shutdown, S::ready_to_switch_on},          // 8
      {S::operation_enabled, C::disable_voltage, S::switch_on_disabled},   // 9
      {S::switched_on, C::disable_voltage, S::switch_on_disabled},         // 10
      {S::switched_on, C::quick_stop, S::switch_on_disabled},              // 10
      {S::operation_enabled, C::quick_stop, S::quick_stop_active},         // 11
      {S::quick_stop_active, C::disable_voltage, S::switch_on_disabled},   // 12
      {S::quick_stop_active, C::enable_operation, S::quick_stop_active},   // 16 not supported: stays
      {S::fault_reaction_active, C::none, S::fault},                       // 14
      {S::fault, C::enable_operation, S::fault},
      {S::fault, C::fault_reset, S::switch_on_disabled},  // 15
  };
  for (const auto& t : table)
    EXPECT_EQ(drive_transition(t.from, t.command, false), t.to)
        << to_string(t.from) << " + command " << static_cast<int>(t.command);
  EXPECT_EQ(drive_transition(S::quick_stop_active, C::quick_stop, true),
            S::switch_on_disabled);  // 12, stopped
  EXPECT_EQ(drive_transition(S::quick_stop_active, C::quick_stop, false), S::quick_stop_active);
}

TEST(Cia402, MasterWalksEveryDriveToOperationEnabled) {
  for (S start : {S::switch_on_disabled, S::ready_to_switch_on, S::switched_on, S::fault}) {
    S s = start;
    std::uint16_t previous = 0;
    bool edge = false;
    for (int k = 0; k < 10 && s != S::operation_enabled; ++k) {
      edge = !edge;
      const std::uint16_t cw = controlword_towards_enabled(s, true, edge);
      s = drive_transition(s, command_from_controlword(cw, previous), true);
      previous = cw;
    }
    EXPECT_EQ(s, S::operation_enabled) << "from " << to_string(start);
  }
  EXPECT_EQ(controlword_towards_enabled(S::operation_enabled, false, false), kCwSwitchOn);
  EXPECT_EQ(controlword_towards_enabled(S::quick_stop_active, true, false), kCwQuickStop);
  EXPECT_EQ(controlword_towards_enabled(S::fault, true, true), kCwFaultReset);
  EXPECT_EQ(controlword_towards_enabled(S::fault, true, false), kCwDisableVoltage);
}

}  // namespace
