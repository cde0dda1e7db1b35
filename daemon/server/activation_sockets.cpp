#include "daemon/server/activation_sockets.hpp"

#include <sys/socket.h>
#include <systemd/sd-daemon.h>

#include <string>
#include <system_error>

namespace rimu::daemon {

std::vector<ActivationSocket> take_activation_sockets() {
  const int count = sd_listen_fds(1);
  if (count < 0) {
    throw std::system_error(-count, std::generic_category(), "socket activation: sd_listen_fds failed");
  }
  std::vector<ActivationSocket> sockets;
  for (int fd = SD_LISTEN_FDS_START; fd < SD_LISTEN_FDS_START + count; ++fd) {
    const std::string label = "socket activation: fd " + std::to_string(fd);
    int family = 0;
    if (sd_is_socket_unix(fd, SOCK_STREAM, 1, nullptr, 0) > 0) {
      family = AF_UNIX;
    } else if (sd_is_socket_inet(fd, AF_INET, SOCK_STREAM, 1, 0) > 0) {
      family = AF_INET;
    } else if (sd_is_socket_inet(fd, AF_INET6, SOCK_STREAM, 1, 0) > 0) {
      family = AF_INET6;
    } else {
      throw std::system_error(ENOTSOCK, std::generic_category(),
                              label + " is not a listening Unix or TCP stream socket");
    }
    sockets.push_back(ActivationSocket{fd, family});
  }
  return sockets;
}

}  // namespace rimu::daemon
