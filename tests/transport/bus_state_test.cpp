// Black-box: error frames as linux/can/error.h defines them, folded into BusState.
#include "drivers/transport/bus_state.hpp"

#include <gtest/gtest.h>

#include <initializer_list>

namespace rimu::drivers {
namespace {

CanFrame error_frame(std::uint32_t classes, std::initializer_list<std::uint8_t> data = {}) {
  CanFrame f;
  f.error = true;
  f.id = classes;
  f.length = 8;
  std::size_t i = 0;
  for (const std::uint8_t b : data) f.data[i++] = b;
  return f;
}

TEST(BusState, ControllerWarningThenPassiveThenBackToActive) {
  BusState bus;
  bus.apply(error_frame(can_error::kController, {0, can_error::kCtrlRxWarning}), 100);
  EXPECT_TRUE(bus.error_warning);
  EXPECT_FALSE(bus.error_passive);
  EXPECT_EQ(bus.warning_entries, 1U);
  EXPECT_EQ(bus.last_change_ns, 100);

  // The same report again changes nothing but the frame count.
  bus.apply(error_frame(can_error::kController, {0, can_error::kCtrlTxWarning}), 150);
  EXPECT_EQ(bus.warning_entries, 1U);
  EXPECT_EQ(bus.last_change_ns, 100);
  EXPECT_EQ(bus.last_error_frame_ns, 150);

  bus.apply(error_frame(can_error::kController, {0, can_error::kCtrlTxPassive}), 200);
  EXPECT_TRUE(bus.error_passive);
  EXPECT_TRUE(bus.error_warning);
  EXPECT_EQ(bus.passive_entries, 1U);
  EXPECT_EQ(bus.last_change_ns, 200);

  bus.apply(error_frame(can_error::kController, {0, can_error::kCtrlActive}), 300);
  EXPECT_FALSE(bus.error_passive);
  EXPECT_FALSE(bus.error_warning);
  EXPECT_EQ(bus.last_change_ns, 300);
  EXPECT_EQ(bus.error_frames, 4U);
}

TEST(BusState, ProtocolActiveAnnouncementClearsPassive) {
  BusState bus;
  bus.apply(error_frame(can_error::kController, {0, can_error::kCtrlRxPassive}), 1);
  ASSERT_TRUE(bus.error_passive);
  bus.apply(error_frame(can_error::kProtocol, {0, 0, can_error::kProtActive, 0}), 2);
  EXPECT_FALSE(bus.error_passive);
  EXPECT_EQ(bus.protocol_violations, 1U);
}

TEST(BusState, BusOffUntilRestarted) {
  BusState bus;
  bus.apply(error_frame(can_error::kController, {0, can_error::kCtrlTxPassive}), 10);
  bus.apply(error_frame(can_error::kBusOff), 20);
  EXPECT_TRUE(bus.bus_off);
  EXPECT_EQ(bus.bus_off_entries, 1U);
  bus.apply(error_frame(can_error::kRestarted), 30);
  EXPECT_FALSE(bus.bus_off);
  EXPECT_FALSE(bus.error_passive);
  EXPECT_FALSE(bus.error_warning);
  EXPECT_EQ(bus.restarts, 1U);
  EXPECT_EQ(bus.last_change_ns, 30);
  bus.apply(error_frame(can_error::kBusOff), 40);
  EXPECT_EQ(bus.bus_off_entries, 2U);
}

TEST(BusState, OverflowsAreCountedEventsNotLevels) {
  BusState bus;
  bus.apply(error_frame(can_error::kController, {0, can_error::kCtrlRxOverflow}), 5);
  bus.apply(error_frame(can_error::kController, {0, can_error::kCtrlRxOverflow | can_error::kCtrlTxOverflow}), 6);
  EXPECT_EQ(bus.rx_overflows, 2U);
  EXPECT_EQ(bus.tx_overflows, 1U);
  EXPECT_FALSE(bus.error_warning);
  EXPECT_EQ(bus.last_change_ns, 0);  // no level changed
  EXPECT_EQ(bus.last_error_frame_ns, 6);
}

TEST(BusState, EveryOtherClassIsCounted) {
  BusState bus;
  bus.apply(error_frame(can_error::kTxTimeout | can_error::kLostArbitration | can_error::kTransceiver |
                        can_error::kNoAck | can_error::kBusError),
            1);
  EXPECT_EQ(bus.tx_timeouts, 1U);
  EXPECT_EQ(bus.lost_arbitrations, 1U);
  EXPECT_EQ(bus.transceiver_faults, 1U);
  EXPECT_EQ(bus.missing_acks, 1U);
  EXPECT_EQ(bus.bus_errors, 1U);
  EXPECT_EQ(bus.error_frames, 1U);
}

TEST(BusState, ErrorCountersFromData6And7) {
  BusState bus;
  bus.apply(
      error_frame(can_error::kCounters | can_error::kController, {0, can_error::kCtrlRxWarning, 0, 0, 0, 0, 97, 12}),
      1);
  EXPECT_EQ(bus.tx_error_count, 97);
  EXPECT_EQ(bus.rx_error_count, 12);
}

TEST(BusState, DataFramesAreIgnored) {
  BusState bus;
  CanFrame data = error_frame(can_error::kBusOff);
  data.error = false;
  bus.apply(data, 1);
  EXPECT_EQ(bus, BusState{});
}

}  // namespace
}  // namespace rimu::drivers
