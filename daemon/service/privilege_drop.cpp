#include "daemon/service/privilege_drop.hpp"

#include <grp.h>
#include <pwd.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>
#include <vector>

namespace rimu::daemon {
namespace {

[[noreturn]] void fail(int error, const std::string& user, const std::string& step) {
  throw std::system_error(error, std::generic_category(), "dropping privileges to user '" + user + "': " + step);
}

}  // namespace

PrivilegeDropResult drop_privileges_to(const std::string& user_name) {
  if (geteuid() != 0) {
    return {false, "not root (uid " + std::to_string(getuid()) + "); privileges unchanged"};
  }
  const long size_hint = sysconf(_SC_GETPW_R_SIZE_MAX);
  std::vector<char> buffer(size_hint > 0 ? static_cast<std::size_t>(size_hint) : std::size_t{16384});
  passwd entry{};
  passwd* found = nullptr;
  int rc;
  while ((rc = getpwnam_r(user_name.c_str(), &entry, buffer.data(), buffer.size(), &found)) == ERANGE) {
    buffer.resize(buffer.size() * 2);
  }
  if (rc != 0) fail(rc, user_name, "cannot look up the user");
  if (found == nullptr) fail(EINVAL, user_name, "no such user");
  const uid_t uid = entry.pw_uid;
  const gid_t gid = entry.pw_gid;
  if (uid == 0) fail(EINVAL, user_name, "the user is root; refusing to run the daemon as root");

  // Groups first: once the uid is dropped the process may no longer change them.
  if (initgroups(entry.pw_name, gid) != 0) fail(errno, user_name, "initgroups failed");
  if (setresgid(gid, gid, gid) != 0) fail(errno, user_name, "setresgid(" + std::to_string(gid) + ") failed");
  if (setresuid(uid, uid, uid) != 0) fail(errno, user_name, "setresuid(" + std::to_string(uid) + ") failed");
  // Saved set-user-ID included above; prove it: regaining root must now fail.
  if (setuid(0) == 0 || seteuid(0) == 0) fail(EPERM, user_name, "root could be regained after the drop");

  const int groups = getgroups(0, nullptr);
  return {true, "now uid " + std::to_string(uid) + " (" + user_name + ") gid " + std::to_string(gid) + ", " +
                    std::to_string(groups < 0 ? 0 : groups) + " supplementary groups"};
}

}  // namespace rimu::daemon
