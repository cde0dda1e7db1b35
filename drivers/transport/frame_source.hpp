#pragma once
// What the daemon sees of any frame source (a SocketCAN interface, a serial slcan adapter, a
// replayed log): it delivers ReceivedFrames to a callback inside the one io_context, says
// whether it is up, and counts what it received and what it lost.

#include <cstdint>
#include <functional>
#include <string>

#include "drivers/can_frame.hpp"

namespace rimu::drivers {

enum class SourceState : std::uint8_t {
  stopped,   // not started, or stopped
  up,        // open and delivering
  retrying,  // failed; a timer will try to reopen it
  down,      // ended and will not retry (a replay that reached its end)
};
const char* to_string(SourceState state);

struct SourceStatus {
  SourceState state = SourceState::stopped;
  std::string error;             // why it is not up; empty when up
  int consecutive_failures = 0;  // failed opens since it was last up
  std::int64_t retry_in_ms = 0;  // when retrying: the delay that was scheduled

  friend bool operator==(const SourceStatus&, const SourceStatus&) = default;
};

struct SourceCounters {
  std::uint64_t frames = 0;        // delivered to the callback
  std::uint64_t bytes = 0;         // read from the device
  std::uint64_t kernel_drops = 0;  // SO_RXQ_OVFL: frames the socket queue dropped
  std::uint64_t malformed = 0;     // datagrams or lines that were not a frame
  std::uint64_t truncated = 0;     // MSG_TRUNC / MSG_CTRUNC reads
  std::uint64_t opens = 0;         // successful opens (1 + reconnects)
  std::uint64_t failures = 0;      // failed opens and lost devices

  friend bool operator==(const SourceCounters&, const SourceCounters&) = default;
};

class FrameSource {
 public:
  using FrameHandler = std::function<void(const ReceivedFrame&)>;
  using StatusHandler = std::function<void(const std::string& name, const SourceStatus&)>;

  FrameSource(std::string name, std::uint16_t index) : name_(std::move(name)), index_(index) {}
  virtual ~FrameSource() = default;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;

  // Frames are stamped with index() in ReceivedFrame::source.
  void on_frame(FrameHandler handler) { on_frame_ = std::move(handler); }
  // Called on every change of state (and of the error text).
  void on_status(StatusHandler handler) { on_status_ = std::move(handler); }

  // Opens the device (or schedules the retry when it cannot) and starts reading; everything
  // runs in the io_context the source was made with. Idempotent.
  virtual void start() = 0;
  // Closes the device and cancels any retry; the handlers are not called afterwards.
  virtual void stop() = 0;

  const std::string& name() const { return name_; }
  std::uint16_t index() const { return index_; }
  const SourceStatus& status() const { return status_; }
  const SourceCounters& counters() const { return counters_; }

 protected:
  void deliver(const ReceivedFrame& frame) {
    ++counters_.frames;
    if (on_frame_) on_frame_(frame);
  }
  void set_status(SourceStatus status) {
    if (status == status_) return;
    status_ = std::move(status);
    if (on_status_) on_status_(name_, status_);
  }
  SourceCounters& mutable_counters() { return counters_; }
  // For destructors: whoever set the handlers may be gone already, so a source that is being
  // destroyed reports nothing.
  void drop_handlers() {
    on_frame_ = nullptr;
    on_status_ = nullptr;
  }

 private:
  std::string name_;
  std::uint16_t index_;
  FrameHandler on_frame_;
  StatusHandler on_status_;
  SourceStatus status_;
  SourceCounters counters_;
};

}  // namespace rimu::drivers
