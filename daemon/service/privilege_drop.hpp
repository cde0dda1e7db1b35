// Started as root outside systemd, rimud opens its CAN/serial sources and the health socket
// first and then becomes an unprivileged user, so a flaw in frame or request parsing never
// runs as root. Under systemd the unit's User= has already done this and the call is a no-op.
#pragma once

#include <string>

namespace rimu::daemon {

struct PrivilegeDropResult {
  bool dropped;        // false: the process was not root, nothing was changed
  std::string detail;  // e.g. "now uid 998 (rimud) gid 998, 2 supplementary groups"
};

// Sets the supplementary groups (initgroups), gid and uid of `user_name` — in that order,
// because after setuid the process may no longer change its groups — then checks that root
// cannot be regained. Throws std::system_error naming the user and the failing step.
PrivilegeDropResult drop_privileges_to(const std::string& user_name);

}  // namespace rimu::daemon
