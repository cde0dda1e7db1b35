#pragma once
// The lifecycle every device-backed frame source shares (a SocketCAN interface, a serial slcan
// adapter): start() opens the device or, when it cannot, reports why, counts the failure and
// schedules a reopen after RetryBackoff's delay; a device lost while reading goes the same
// way; an open reports up, and valid frames from it for a while reset the backoff
// (retry_backoff.hpp); stop() cancels the retry and closes. A
// source supplies only its Device: how to open, read and close that kind of device.

#include "drivers/transport/asio.hpp"
#include <cstdint>
#include <memory>
#include <string>

#include "drivers/transport/frame_source.hpp"
#include "drivers/transport/retry_backoff.hpp"

namespace rimu::drivers {

class ReopeningSource : public FrameSource {
 public:
  // Should stop() throw (it only cancels and closes), a destructor can only terminate.
  ~ReopeningSource() override;  // NOLINT(bugprone-exception-escape)

  void start() final;
  void stop() final;

 protected:
  // The device's half. It lives in a shared_ptr because Asio handlers still queued when the
  // source is destroyed hold it; they check attached() before touching the source.
  class Device : public std::enable_shared_from_this<Device> {
   public:
    Device(boost::asio::io_context& io, RetryPolicy policy) : retry_timer_(io), backoff_(policy) {}
    virtual ~Device() = default;
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

   protected:
    // Empty on success, otherwise what failed, naming the device and the step; a failed open
    // leaves the device closed.
    virtual std::string try_open() = 0;
    virtual bool is_open() const = 0;
    // Closes the device if it is open; never fails.
    virtual void close() = 0;
    // The source has just reported up: begin reading.
    virtual void start_reading() = 0;
    // stop() calls this before close(), with the device still open if it was.
    virtual void before_stop() {}

    // The open device failed or vanished: close it, count it, report retrying, and reopen
    // after the backoff. Only while attached().
    void fail(const std::string& error);

    // False once the source is destroyed: a late handler then does nothing.
    bool attached() const { return owner_ != nullptr; }
    // Between start() and stop().
    bool running() const { return running_; }
    // The source's hooks; only while attached(). A delivered frame is a valid one: it counts
    // towards forgiving the device its failures (RetryBackoff::valid_frame).
    void deliver(const ReceivedFrame& frame);
    SourceCounters& counters() { return owner_->mutable_counters(); }
    std::uint16_t source_index() const { return owner_->index(); }

    // shared_from_this() as the derived device, for its own handlers to hold.
    template <class Derived>
    std::shared_ptr<Derived> shared_as() {
      return std::static_pointer_cast<Derived>(shared_from_this());
    }

   private:
    friend class ReopeningSource;
    void open();

    boost::asio::steady_timer retry_timer_;
    RetryBackoff backoff_;
    ReopeningSource* owner_ = nullptr;
    bool running_ = false;
  };

  ReopeningSource(std::string name, std::uint16_t index, std::shared_ptr<Device> device);

 private:
  std::shared_ptr<Device> device_;
};

}  // namespace rimu::drivers
