#include "drivers/transport/bus_state.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

namespace rimu::drivers {

static_assert(can_error::kTxTimeout == CAN_ERR_TX_TIMEOUT);
static_assert(can_error::kLostArbitration == CAN_ERR_LOSTARB);
static_assert(can_error::kController == CAN_ERR_CRTL);
static_assert(can_error::kProtocol == CAN_ERR_PROT);
static_assert(can_error::kTransceiver == CAN_ERR_TRX);
static_assert(can_error::kNoAck == CAN_ERR_ACK);
static_assert(can_error::kBusOff == CAN_ERR_BUSOFF);
static_assert(can_error::kBusError == CAN_ERR_BUSERROR);
static_assert(can_error::kRestarted == CAN_ERR_RESTARTED);
static_assert(can_error::kCounters == CAN_ERR_CNT);
static_assert(can_error::kCtrlRxOverflow == CAN_ERR_CRTL_RX_OVERFLOW);
static_assert(can_error::kCtrlTxOverflow == CAN_ERR_CRTL_TX_OVERFLOW);
static_assert(can_error::kCtrlRxWarning == CAN_ERR_CRTL_RX_WARNING);
static_assert(can_error::kCtrlTxWarning == CAN_ERR_CRTL_TX_WARNING);
static_assert(can_error::kCtrlRxPassive == CAN_ERR_CRTL_RX_PASSIVE);
static_assert(can_error::kCtrlTxPassive == CAN_ERR_CRTL_TX_PASSIVE);
static_assert(can_error::kCtrlActive == CAN_ERR_CRTL_ACTIVE);
static_assert(can_error::kProtActive == CAN_ERR_PROT_ACTIVE);

namespace {

// Sets a level and reports whether it rose, so entries are counted once per episode and not
// once per repeated error frame.
bool set_level(bool& level, bool value, bool& changed) {
  const bool rose = value && !level;
  if (level != value) changed = true;
  level = value;
  return rose;
}

}  // namespace

void BusState::apply(const CanFrame& frame, std::int64_t host_time_ns) {
  if (!frame.error) return;
  const std::uint32_t cls = frame.id & CAN_ERR_MASK;
  const auto& d = frame.data;
  ++error_frames;
  last_error_frame_ns = host_time_ns;

  bool changed = false;
  bool warning = error_warning;
  bool passive = error_passive;
  bool off = bus_off;

  if (cls & CAN_ERR_TX_TIMEOUT) ++tx_timeouts;
  if (cls & CAN_ERR_LOSTARB) ++lost_arbitrations;
  if (cls & CAN_ERR_TRX) ++transceiver_faults;
  if (cls & CAN_ERR_ACK) ++missing_acks;
  if (cls & CAN_ERR_BUSERROR) ++bus_errors;
  if (cls & CAN_ERR_CRTL) {
    const std::uint8_t problem = d[1];
    if (problem & CAN_ERR_CRTL_RX_OVERFLOW) ++rx_overflows;
    if (problem & CAN_ERR_CRTL_TX_OVERFLOW) ++tx_overflows;
    if (problem & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) warning = true;
    if (problem & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      // Passive is past warning: a controller that reports passive is also above warning.
      passive = true;
      warning = true;
    }
    if (problem & CAN_ERR_CRTL_ACTIVE) {
      warning = false;
      passive = false;
    }
  }
  if (cls & CAN_ERR_PROT) {
    ++protocol_violations;
    if (d[2] & CAN_ERR_PROT_ACTIVE) {
      warning = false;
      passive = false;
    }
  }
  if (cls & CAN_ERR_BUSOFF) off = true;
  if (cls & CAN_ERR_RESTARTED) {
    // The kernel restarts a bus-off controller into error-active with cleared counters.
    ++restarts;
    off = false;
    warning = false;
    passive = false;
  }
  if ((cls & CAN_ERR_CNT) || d[6] != 0 || d[7] != 0) {
    tx_error_count = d[6];
    rx_error_count = d[7];
  }

  if (set_level(error_warning, warning, changed)) ++warning_entries;
  if (set_level(error_passive, passive, changed)) ++passive_entries;
  if (set_level(bus_off, off, changed)) ++bus_off_entries;
  if (changed) last_change_ns = host_time_ns;
}

}  // namespace rimu::drivers
