#pragma once
// A SocketCAN CAN_RAW protocol for Boost.Asio, after djarek/canary's include/canary/raw.hpp:
// Asio brings async waits, cancellation and error codes; this only names the protocol and
// its endpoint. Includes <linux/can.h>: for the SocketCAN source's .cpp (and white-box
// tests) only, never for headers the rest of the daemon includes.

#include <linux/can.h>
#include <sys/socket.h>

#include "drivers/transport/asio.hpp"
#include <cstddef>
#include <cstring>

namespace rimu::drivers::socketcan {

class CanRawProtocol;

// sockaddr_can bound to one interface index.
class CanEndpoint {
 public:
  using protocol_type = CanRawProtocol;
  using data_type = ::sockaddr;

  CanEndpoint() { addr_.can_family = AF_CAN; }
  explicit CanEndpoint(int interface_index) : CanEndpoint() { addr_.can_ifindex = interface_index; }

  protocol_type protocol() const;
  data_type* data() { return reinterpret_cast<data_type*>(&addr_); }
  const data_type* data() const { return reinterpret_cast<const data_type*>(&addr_); }
  std::size_t size() const { return sizeof(addr_); }
  void resize(std::size_t) {}
  std::size_t capacity() const { return sizeof(addr_); }
  int interface_index() const { return addr_.can_ifindex; }

  friend bool operator==(const CanEndpoint& a, const CanEndpoint& b) {
    return a.addr_.can_ifindex == b.addr_.can_ifindex;
  }

 private:
  ::sockaddr_can addr_{};
};

class CanRawProtocol {
 public:
  using endpoint = CanEndpoint;
  using socket = boost::asio::basic_raw_socket<CanRawProtocol>;

  int type() const { return SOCK_RAW; }
  int protocol() const { return CAN_RAW; }
  int family() const { return PF_CAN; }
};

inline CanRawProtocol CanEndpoint::protocol() const { return {}; }

}  // namespace rimu::drivers::socketcan
