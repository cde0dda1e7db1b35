// Creating the health socket's file so that it is never reachable with the wrong
// permissions: bind in a fresh 0700 directory beside the final path, set mode and group
// there, rename(2) into place, and only then listen(2). (A process-wide umask would race
// with other threads; fchmod on a socket fd does not touch the file on Linux.)
#pragma once

#include <sys/types.h>

#include <string>

namespace rimu::daemon {

struct SocketFileIdentity {
  dev_t device = 0;
  ino_t inode = 0;
};

struct ListeningUnixSocket {
  int fd = -1;              // listening, close-on-exec; the caller owns it
  SocketFileIdentity file;  // to remove only our own file at shutdown
};

// Throws std::system_error naming `path` and the step that failed. An existing socket file
// nobody listens on is replaced; a live one (another server) or a non-socket is an error.
ListeningUnixSocket listen_on_unix_path(const std::string& path, mode_t mode, gid_t group);

// Removes `path` if it is still the file we created (a newer instance may have replaced it).
void remove_socket_file_if_ours(const std::string& path, SocketFileIdentity ours);

}  // namespace rimu::daemon
