#include "drivers/transport/serial_slcan_source.hpp"

#include <libserialport.h>
#include <boost/asio/write.hpp>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cerrno>
#include <cstring>
#include <optional>
#include <system_error>

#include "drivers/transport/device_access.hpp"
#include "drivers/transport/host_clock.hpp"

namespace rimu::drivers {
namespace {

std::string serialport_error(sp_return result) {
  switch (result) {
    case SP_ERR_FAIL: {
      char* message = sp_last_error_message();
      std::string text = message ? message : "unknown failure";
      sp_free_error_message(message);
      return text;
    }
    case SP_ERR_ARG: return "SP_ERR_ARG, invalid argument";
    case SP_ERR_MEM: return "out of memory";
    case SP_ERR_SUPP: return "not supported by this port";
    case SP_OK: break;
  }
  return "ok";
}

}  // namespace

struct SerialSlcanSource::Impl final : ReopeningSource::Device {
  Impl(boost::asio::io_context& io, SerialSlcanConfig cfg)
      : Device(io, cfg.retry), config(std::move(cfg)), stream(io), setup_timer(io) {}

  ~Impl() override { close_port(); }

  SerialSlcanConfig config;
  sp_port* port = nullptr;
  boost::asio::posix::stream_descriptor stream;  // a dup of the port's descriptor
  boost::asio::steady_timer setup_timer;
  std::string pending_setup;  // set-up bytes the tty did not take at the open
  SlcanParser parser;
  std::array<std::byte, 512> buffer{};

  void close_port() {
    boost::system::error_code ignored;
    setup_timer.cancel();
    stream.close(ignored);  // before the buffer a cancelled write used goes
    pending_setup.clear();
    if (port != nullptr) {
      sp_close(port);
      sp_free_port(port);
      port = nullptr;
    }
  }

  bool is_open() const override { return port != nullptr; }
  void close() override { close_port(); }
  void start_reading() override {
    if (!pending_setup.empty()) write_pending_setup();
    read_some();
  }
  void before_stop() override {
    if (port != nullptr) {
      // Close the CAN channel so the adapter stops sending into a port nobody reads; an
      // adapter that takes no bytes is not waited for.
      (void)sp_nonblocking_write(port, kSlcanCloseCommand, std::strlen(kSlcanCloseCommand));
    }
  }

  // The rest of the set-up, asynchronously, within setup_write_timeout_ms or the port fails.
  void write_pending_setup() {
    const std::uint64_t open_number = counters().opens;
    boost::asio::async_write(
        stream, boost::asio::buffer(pending_setup),
        [self = shared_as<Impl>()](const boost::system::error_code& ec, std::size_t) {
          if (!self->attached() || !self->running() || ec == boost::asio::error::operation_aborted) {
            return;
          }
          self->setup_timer.cancel();
          if (ec) {
            self->fail(self->config.port + ": writing the C/S/O set-up failed: " + ec.message());
            return;
          }
          self->pending_setup.clear();
        });
    setup_timer.expires_after(std::chrono::milliseconds(config.setup_write_timeout_ms));
    setup_timer.async_wait([self = shared_as<Impl>(), open_number](const boost::system::error_code& ec) {
      if (ec || !self->attached() || !self->running() || self->pending_setup.empty()) return;
      if (self->counters().opens != open_number || !self->is_open()) return;
      self->fail(self->config.port + ": writing the C/S/O set-up timed out after " +
                 std::to_string(self->config.setup_write_timeout_ms) + " ms (the adapter takes no bytes)");
    });
  }

  std::string try_open() override {
    const std::string& path = config.port;
    // After the privilege drop: say who was refused and what lets it in.
    if (std::optional<std::string> denied = access_denied_reason(path)) return *denied;
    sp_return r = sp_get_port_by_name(path.c_str(), &port);
    if (r != SP_OK) {
      port = nullptr;
      // libserialport answers SP_ERR_ARG both for a missing device and for one it will not
      // drive (a pty, say); the file system tells the two apart.
      struct stat st {};
      if (::stat(path.c_str(), &st) != 0) {
        return path + ": no such serial port (" + std::generic_category().message(errno) + ")";
      }
      return path + ": not a serial port libserialport can open (" + serialport_error(r) + ')';
    }
    r = sp_open(port, SP_MODE_READ_WRITE);
    if (r != SP_OK) {
      std::string text = path + ": open failed: " + serialport_error(r);
      sp_free_port(port);
      port = nullptr;
      return text;
    }
    auto step = [&](sp_return result, const char* what) -> std::string {
      if (result == SP_OK) return {};
      std::string text = path + ": " + what + " failed: " + serialport_error(result);
      close_port();
      return text;
    };
    for (const auto& [result, what] :
         {std::pair{sp_set_baudrate(port, config.baud), "setting the baud rate"},
          std::pair{sp_set_bits(port, 8), "setting 8 data bits"},
          std::pair{sp_set_parity(port, SP_PARITY_NONE), "setting no parity"},
          std::pair{sp_set_stopbits(port, 1), "setting 1 stop bit"},
          std::pair{sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE), "disabling flow control"},
          std::pair{sp_flush(port, SP_BUF_BOTH), "flushing the buffers"}}) {
      if (std::string e = step(result, what); !e.empty()) return e;
    }
    // Never a blocking write on the loop (it waited up to setup_write_timeout_ms for an
    // adapter that takes no bytes, once per reopen): what the tty's output buffer does not take
    // now is written by the loop once the descriptor is in it (start_reading).
    const std::string setup = slcan_setup_sequence(config.bitrate);
    const int written = sp_nonblocking_write(port, setup.data(), setup.size());
    if (written < 0) return step(static_cast<sp_return>(written), "writing the C/S/O set-up");
    pending_setup = setup.substr(static_cast<std::size_t>(written));
    int handle = -1;
    if (std::string e = step(sp_get_port_handle(port, &handle), "getting the descriptor"); !e.empty()) {
      return e;
    }
    // libserialport leaves VMIN = 0, VTIME = 0: on a real tty a read with nothing pending then
    // returns 0, which Asio takes for end of file, and the source would reopen the port every
    // backoff period (seen on QEMU's 16550 in tests/system). VMIN = 1 makes "no data" EAGAIN.
    struct termios attributes {};
    if (::tcgetattr(handle, &attributes) != 0) {
      const int err = errno;
      close_port();
      return path + ": reading the terminal attributes failed: " + std::generic_category().message(err);
    }
    attributes.c_cc[VMIN] = 1;
    attributes.c_cc[VTIME] = 0;
    if (::tcsetattr(handle, TCSANOW, &attributes) != 0) {
      const int err = errno;
      close_port();
      return path + ": setting VMIN = 1 failed: " + std::generic_category().message(err);
    }
    // A dup, so that Asio and libserialport each close their own descriptor.
    const int fd = ::dup(handle);
    if (fd < 0) {
      const int err = errno;
      close_port();
      return path + ": dup of the descriptor failed: " + std::generic_category().message(err);
    }
    boost::system::error_code ec;
    stream.assign(fd, ec);
    if (ec) {
      ::close(fd);
      close_port();
      return path + ": adding the descriptor to the event loop failed: " + ec.message();
    }
    parser.reset();  // a fresh connection starts between lines
    return {};
  }

  void read_some() {
    stream.async_read_some(boost::asio::buffer(buffer),
                           [self = shared_as<Impl>()](const boost::system::error_code& ec, std::size_t n) {
                             if (!self->attached() || !self->running() || ec == boost::asio::error::operation_aborted) {
                               return;
                             }
                             if (ec) {
                               // EOF, EIO, ENXIO: the adapter was unplugged or the port closed under us.
                               self->fail(self->config.port + ": read failed: " + ec.message());
                               return;
                             }
                             self->on_bytes(n);
                           });
  }

  void on_bytes(std::size_t n) {
    const std::int64_t t = realtime_now_ns();
    SourceCounters& c = counters();
    c.bytes += n;
    const std::uint16_t index = source_index();
    parser.feed(std::span<const std::byte>(buffer.data(), n), [&](const SlcanFrame& f) {
      if (attached() && running()) deliver(ReceivedFrame{f.frame, t, index});
    });
    if (!attached() || !running()) return;
    counters().malformed = parser.counters().dropped_total();
    read_some();
  }
};

SerialSlcanSource::SerialSlcanSource(boost::asio::io_context& io, SerialSlcanConfig config, std::uint16_t index)
    : SerialSlcanSource(std::make_shared<Impl>(io, std::move(config)), index) {}

SerialSlcanSource::SerialSlcanSource(std::shared_ptr<Impl> impl, std::uint16_t index)
    : ReopeningSource(impl->config.port, index, impl), impl_(std::move(impl)) {}

const SlcanCounters& SerialSlcanSource::slcan_counters() const { return impl_->parser.counters(); }

}  // namespace rimu::drivers
