#include "daemon/server/unix_socket_file.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>
#include <system_error>

namespace rimu::daemon {
namespace {

[[noreturn]] void fail(int error, const std::string& what) {
  throw std::system_error(error, std::generic_category(), what);
}

std::string octal(mode_t mode) {
  std::ostringstream s;
  s << '0' << std::oct << mode;
  return s.str();
}

sockaddr_un address_of(const std::string& path, const std::string& for_path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.size() >= sizeof(address.sun_path)) {
    fail(ENAMETOOLONG, "health socket " + for_path + ": path (with the temporary name " + path +
                           ") is longer than the " + std::to_string(sizeof(address.sun_path) - 1) +
                           " bytes a Unix socket address holds");
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

// A stale file left by a crashed rimud is fine to replace; a live server is not.
void check_existing(const std::string& path) {
  struct stat st {};
  if (lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    fail(errno, "health socket " + path + ": cannot inspect existing file");
  }
  if (!S_ISSOCK(st.st_mode)) fail(EEXIST, "health socket " + path + ": exists and is not a socket");
  const int probe = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (probe < 0) fail(errno, "health socket " + path + ": cannot create probe socket");
  const sockaddr_un address = address_of(path, path);
  const int rc = connect(probe, reinterpret_cast<const sockaddr*>(&address), sizeof(address));
  const int connect_errno = errno;
  close(probe);
  // EAGAIN: a listener with a full backlog is still a live listener.
  if (rc == 0 || connect_errno == EAGAIN) {
    fail(EADDRINUSE, "health socket " + path + ": another server is listening there");
  }
}

std::string parent_directory(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

}  // namespace

ListeningUnixSocket listen_on_unix_path(const std::string& path, mode_t mode, gid_t group) {
  if (path.empty()) fail(EINVAL, "health socket: empty path");
  if ((mode & ~mode_t{0777}) != 0) {
    fail(EINVAL, "health socket " + path + ": mode " + octal(mode) + " has bits outside 0777");
  }
  (void)address_of(path, path);  // the final path must fit too
  check_existing(path);

  std::string private_dir = parent_directory(path) + "/.rimud-XXXXXX";
  if (mkdtemp(private_dir.data()) == nullptr) {
    fail(errno, "health socket " + path + ": cannot create a private directory in " + parent_directory(path));
  }
  const std::string staging_path = private_dir + "/s";
  int fd = -1;
  auto cleanup = [&] {
    if (fd >= 0) close(fd);
    unlink(staging_path.c_str());
    rmdir(private_dir.c_str());
  };
  try {
    const sockaddr_un staging = address_of(staging_path, path);
    fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) fail(errno, "health socket " + path + ": cannot create socket");
    if (bind(fd, reinterpret_cast<const sockaddr*>(&staging), sizeof(staging)) != 0) {
      fail(errno, "health socket " + path + ": cannot bind");
    }
    struct stat st {};
    if (lstat(staging_path.c_str(), &st) != 0) fail(errno, "health socket " + path + ": cannot stat");
    // chown only when needed: rimud.service's system call filter (~@privileged) refuses
    // chown, and under systemd the file already has the unit's Group=. Before chmod, since
    // chown may clear set-id bits and the mode is what must be final.
    if (st.st_gid != group && chown(staging_path.c_str(), static_cast<uid_t>(-1), group) != 0) {
      fail(errno, "health socket " + path + ": cannot set group to gid " + std::to_string(group));
    }
    if (chmod(staging_path.c_str(), mode) != 0) {
      fail(errno, "health socket " + path + ": cannot set mode " + octal(mode));
    }
    if (rename(staging_path.c_str(), path.c_str()) != 0) {
      fail(errno, "health socket " + path + ": cannot move into place");
    }
    rmdir(private_dir.c_str());
    if (listen(fd, SOMAXCONN) != 0) {
      const int e = errno;
      unlink(path.c_str());
      fail(e, "health socket " + path + ": cannot listen");
    }
    ListeningUnixSocket result{fd, SocketFileIdentity{st.st_dev, st.st_ino}};
    fd = -1;
    return result;
  } catch (...) {
    cleanup();
    throw;
  }
}

void remove_socket_file_if_ours(const std::string& path, SocketFileIdentity ours) {
  struct stat st {};
  if (lstat(path.c_str(), &st) != 0) return;
  if (S_ISSOCK(st.st_mode) && st.st_dev == ours.device && st.st_ino == ours.inode) {
    unlink(path.c_str());
  }
}

}  // namespace rimu::daemon
