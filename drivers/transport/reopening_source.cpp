#include "drivers/transport/reopening_source.hpp"

#include <chrono>
#include <utility>

#include "drivers/transport/host_clock.hpp"

namespace rimu::drivers {

ReopeningSource::ReopeningSource(std::string name, std::uint16_t index, std::shared_ptr<Device> device)
    : FrameSource(std::move(name), index), device_(std::move(device)) {
  device_->owner_ = this;
}

ReopeningSource::~ReopeningSource() {  // NOLINT(bugprone-exception-escape): see the header
  drop_handlers();
  stop();
  device_->owner_ = nullptr;
}

void ReopeningSource::start() {
  Device& d = *device_;
  if (d.running_) return;
  d.owner_ = this;
  d.running_ = true;
  d.backoff_.reset();
  d.open();
}

void ReopeningSource::stop() {
  Device& d = *device_;
  if (!d.running_) return;
  d.running_ = false;
  d.retry_timer_.cancel();
  d.before_stop();
  d.close();
  set_status(SourceStatus{SourceState::stopped, {}, 0, 0});
}

void ReopeningSource::Device::open() {
  // A retry that was already queued when stop() and start() ran finds the device open.
  if (!running_ || is_open()) return;
  const std::string error = try_open();
  if (!error.empty()) {
    fail(error);
    return;
  }
#ifdef RIMUD_TEST_BACKOFF_RESETS_ON_OPEN
  // The negative control of system_daemon's 80-usb-serial-hang-up (a test build only): the
  // backoff as it was before issue 17, forgiven by any open.
  backoff_.reset();
#else
  backoff_.opened();
#endif
  ++owner_->mutable_counters().opens;
  owner_->set_status(SourceStatus{SourceState::up, {}, 0, 0});
  start_reading();
}

void ReopeningSource::Device::fail(const std::string& error) {
  close();
  ++owner_->mutable_counters().failures;
  const std::int64_t delay_ms = backoff_.next_delay_ms();
  owner_->set_status(SourceStatus{SourceState::retrying, error, backoff_.failures(), delay_ms});
  retry_timer_.expires_after(std::chrono::milliseconds(delay_ms));
  retry_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
    if (ec || self->owner_ == nullptr) return;
    self->open();
  });
}

void ReopeningSource::Device::deliver(const ReceivedFrame& frame) {
  if (backoff_.failures() > 0) backoff_.valid_frame(monotonic_now_ns() / 1'000'000);
  owner_->deliver(frame);
}

}  // namespace rimu::drivers
