#include "drivers/transport/socketcan_source.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "drivers/transport/af_can_refusal.hpp"
#include "drivers/transport/can_raw_protocol.hpp"
#include "drivers/transport/host_clock.hpp"
#include "drivers/transport/socketcan_receive.hpp"

namespace rimu::drivers {
namespace {

std::string errno_text(int err) { return std::generic_category().message(err); }

}  // namespace

struct SocketCanSource::Impl final : ReopeningSource::Device {
  Impl(boost::asio::io_context& io, SocketCanConfig cfg) : Device(io, cfg.retry), config(std::move(cfg)), socket(io) {}

  SocketCanConfig config;
  socketcan::CanRawProtocol::socket socket;
  socketcan::KernelDropCount drop_count;
  std::uint64_t without_kernel_time = 0;

  bool is_open() const override { return socket.is_open(); }
  void close() override {
    boost::system::error_code ignored;
    socket.close(ignored);
  }
  void start_reading() override { wait_readable(); }

  // Empty on success, otherwise what failed, naming the interface and the step.
  std::string try_open() override {
    const std::string& name = config.interface;
    boost::system::error_code ec;
    socket.open(socketcan::CanRawProtocol{}, ec);
    if (ec) {
      std::string text = name + ": socket(AF_CAN, SOCK_RAW, CAN_RAW) failed: " + ec.message();
      if (ec.value() == EAFNOSUPPORT) {
        text += " (" + af_can_refusal_hint(probe_af_can_refusal()) + ")";
      }
      return text;
    }
    if (name.size() >= IFNAMSIZ) return close_with(name + ": interface name is too long");
    const unsigned index = ::if_nametoindex(name.c_str());
    if (index == 0) return close_with(name + ": no such network interface (" + errno_text(errno) + ")");

    ::ifreq ifr{};
    std::memcpy(ifr.ifr_name, name.c_str(), name.size());
    if (::ioctl(socket.native_handle(), SIOCGIFFLAGS, &ifr) < 0) {
      return close_with(name + ": SIOCGIFFLAGS failed: " + errno_text(errno));
    }
    if ((ifr.ifr_flags & IFF_UP) == 0) return close_with(name + ": interface is down");

    const int fd = socket.native_handle();
    std::vector<::can_filter> filters;
    for (const std::uint32_t id : config.accept_ids) {
      // EFF in the mask keeps extended frames with the same low bits out; RTR is not in the
      // mask, so a remote request on a node's identifier still arrives and is counted.
      filters.push_back(::can_filter{id & CAN_SFF_MASK, CAN_SFF_MASK | CAN_EFF_FLAG});
    }
    if (!filters.empty() && ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                                         static_cast<::socklen_t>(filters.size() * sizeof(::can_filter))) < 0) {
      return close_with(name + ": CAN_RAW_FILTER failed: " + errno_text(errno));
    }
    const ::can_err_mask_t err_mask = config.error_frames ? CAN_ERR_MASK : 0;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
      return close_with(name + ": CAN_RAW_ERR_FILTER failed: " + errno_text(errno));
    }
    const int on = 1;
    // Without FD frames enabled an FD frame on the bus would be dropped unseen; with them it
    // arrives and is counted. Kernels without CAN FD refuse the option: not fatal.
    (void)::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on);
    if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0) {
      return close_with(name + ": SO_TIMESTAMPNS failed: " + errno_text(errno));
    }
    if (::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
      return close_with(name + ": SO_RXQ_OVFL failed: " + errno_text(errno));
    }
    socket.bind(socketcan::CanEndpoint(static_cast<int>(index)), ec);
    if (ec) return close_with(name + ": bind failed: " + ec.message());
    socket.non_blocking(true, ec);
    if (ec) return close_with(name + ": non-blocking mode failed: " + ec.message());
    drop_count.restart();
    return {};
  }

  std::string close_with(std::string text) {
    boost::system::error_code ignored;
    socket.close(ignored);
    return text;
  }

  void wait_readable() {
    socket.async_wait(boost::asio::socket_base::wait_read,
                      [self = shared_as<Impl>()](const boost::system::error_code& ec) {
                        if (!self->attached() || ec == boost::asio::error::operation_aborted) return;
                        if (ec) {
                          self->fail(self->config.interface + ": wait for frames failed: " + ec.message());
                          return;
                        }
                        self->drain();
                      });
  }

  void drain() {
    for (int i = 0; i < config.max_frames_per_wakeup; ++i) {
      const socketcan::KernelReceive r = socketcan::receive_kernel_frame(socket.native_handle());
      if (!attached()) return;
      SourceCounters& c = counters();
      c.bytes += r.bytes;
      if (r.truncated) ++c.truncated;
      if (r.drop_counter) c.kernel_drops += drop_count.observe(*r.drop_counter);
      switch (r.outcome) {
        case socketcan::ReceiveOutcome::frame: {
          std::int64_t t = r.kernel_time_ns;
          if (t == 0) {
            ++without_kernel_time;
            t = realtime_now_ns();
          }
          deliver(ReceivedFrame{r.frame, t, source_index()});
          if (!attached() || !running()) return;  // the callback stopped us
          break;
        }
        case socketcan::ReceiveOutcome::malformed: ++c.malformed; break;
        case socketcan::ReceiveOutcome::would_block:
          // The drops after the last frame read, which no frame's counter carries yet.
          if (const auto total = socketcan::socket_drop_total(socket.native_handle())) {
            c.kernel_drops += drop_count.observe(*total);
          }
          wait_readable();
          return;
        case socketcan::ReceiveOutcome::device_gone:
          fail(config.interface + ": interface went away: " + errno_text(r.error));
          return;
        case socketcan::ReceiveOutcome::failed:
          fail(config.interface + ": recvmsg failed: " + errno_text(r.error));
          return;
      }
    }
    // A full batch: let the other sources' handlers run before reading on.
    boost::asio::post(socket.get_executor(), [self = shared_as<Impl>()] {
      if (self->attached() && self->running()) self->drain();
    });
  }
};

SocketCanSource::SocketCanSource(boost::asio::io_context& io, SocketCanConfig config, std::uint16_t index)
    : SocketCanSource(std::make_shared<Impl>(io, std::move(config)), index) {}

SocketCanSource::SocketCanSource(std::shared_ptr<Impl> impl, std::uint16_t index)
    : ReopeningSource(impl->config.interface, index, impl), impl_(std::move(impl)) {}

std::uint64_t SocketCanSource::frames_without_kernel_time() const { return impl_->without_kernel_time; }

}  // namespace rimu::drivers
