// Listening sockets handed over by systemd socket activation (systemd/rimud.socket).
#pragma once

#include <vector>

namespace rimu::daemon {

struct ActivationSocket {
  int fd;
  int family;  // AF_UNIX, AF_INET or AF_INET6
};

// Takes the fds passed with LISTEN_FDS/LISTEN_PID (sd_listen_fds, unsetting the variables so
// they are taken once). Empty when not socket-activated. Throws std::system_error naming the
// fd if one is not a listening stream socket: serving on it would fail in confusing ways.
std::vector<ActivationSocket> take_activation_sockets();

}  // namespace rimu::daemon
