// rimu-notify-listen: the service manager's end of sd_notify(3), for a guest without
// systemd. Binds the AF_UNIX datagram socket NOTIFY_SOCKET names, asks for the sender's
// credentials as systemd does (SO_PASSCRED), and appends every datagram to OUTPUT:
//
//   DATAGRAM pid=<sender pid> bytes=<n>
//   READY=1
//   STATUS=...
//
// (the datagram's own newline-separated assignments follow its header line). Each datagram
// is written with one write(2), so a reader polling OUTPUT never sees half of one. Runs
// until SIGTERM/SIGINT.
//
//   rimu-notify-listen SOCKET_PATH OUTPUT

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_stop(int) { g_stop = 1; }

int fail(const std::string& what) {
  std::fprintf(stderr, "rimu-notify-listen: %s: %s\n", what.c_str(), std::strerror(errno));
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: rimu-notify-listen SOCKET_PATH OUTPUT\n");
    return 2;
  }
  const std::string socket_path = argv[1];
  sockaddr_un address{};
  if (socket_path.empty() || socket_path.size() >= sizeof(address.sun_path)) {
    std::fprintf(stderr, "rimu-notify-listen: socket path '%s' is empty or longer than %zu bytes\n", argv[1],
                 sizeof(address.sun_path) - 1);
    return 2;
  }
  const int out = ::open(argv[2], O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (out < 0) return fail(std::string("cannot open ") + argv[2]);

  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail("socket(AF_UNIX, SOCK_DGRAM)");
  const int on = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_PASSCRED, &on, sizeof on) != 0) return fail("SO_PASSCRED");
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, socket_path.data(), socket_path.size());
  ::unlink(socket_path.c_str());
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    return fail("cannot bind " + socket_path);
  }

  struct sigaction stop {};
  stop.sa_handler = on_stop;  // no SA_RESTART: recvmsg returns EINTR and the loop ends
  ::sigaction(SIGTERM, &stop, nullptr);
  ::sigaction(SIGINT, &stop, nullptr);

  // sd_notify's datagrams are small; systemd itself reads at most NOTIFY_BUFFER_MAX (4 KiB
  // + PIPE_BUF). A longer one would be cut, and that is reported, not hidden.
  std::array<char, 8192> buffer{};
  alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(ucred))> control{};
  while (g_stop == 0) {
    iovec io{buffer.data(), buffer.size()};
    msghdr message{};
    message.msg_iov = &io;
    message.msg_iovlen = 1;
    message.msg_control = control.data();
    message.msg_controllen = control.size();
    const ssize_t n = ::recvmsg(fd, &message, MSG_CMSG_CLOEXEC);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("recvmsg");
    }
    long sender_pid = -1;
    for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_CREDENTIALS) {
        ucred credentials{};
        std::memcpy(&credentials, CMSG_DATA(c), sizeof credentials);
        sender_pid = credentials.pid;
      }
    }
    std::string record = "DATAGRAM pid=" + std::to_string(sender_pid) + " bytes=" + std::to_string(n) +
                         ((message.msg_flags & MSG_TRUNC) != 0 ? " truncated" : "") + "\n";
    record.append(buffer.data(), static_cast<std::size_t>(n));
    if (record.back() != '\n') record += '\n';
    if (::write(out, record.data(), record.size()) != static_cast<ssize_t>(record.size())) return fail("write");
  }
  ::close(fd);
  ::unlink(socket_path.c_str());
  return 0;
}
