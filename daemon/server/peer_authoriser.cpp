#include "daemon/server/peer_authoriser.hpp"

#include <grp.h>
#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <system_error>

namespace rimu::daemon {
namespace {

std::size_t lookup_buffer_size() {
  const long n = sysconf(_SC_GETGR_R_SIZE_MAX);
  return n > 0 ? static_cast<std::size_t>(n) : std::size_t{16384};
}

struct UserEntry {
  std::string name;
  gid_t primary_gid;
};

bool find_user(uid_t uid, UserEntry& out) {
  std::vector<char> buffer(lookup_buffer_size());
  passwd entry{};
  passwd* result = nullptr;
  int rc;
  // ERANGE: a user with a very long gecos field or many fields needs a larger buffer.
  while ((rc = getpwuid_r(uid, &entry, buffer.data(), buffer.size(), &result)) == ERANGE) {
    buffer.resize(buffer.size() * 2);
  }
  if (rc != 0 || result == nullptr) return false;
  out = UserEntry{entry.pw_name, entry.pw_gid};
  return true;
}

std::vector<gid_t> groups_of(const UserEntry& user) {
  int count = 32;
  std::vector<gid_t> groups(static_cast<std::size_t>(count));
  // getgrouplist reports the needed size in `count` when the array is too small.
  while (getgrouplist(user.name.c_str(), user.primary_gid, groups.data(), &count) == -1) {
    groups.resize(static_cast<std::size_t>(count) + 1);
    count = static_cast<int>(groups.size());
  }
  groups.resize(static_cast<std::size_t>(count));
  return groups;
}

}  // namespace

gid_t resolve_group(const std::string& name, const std::string& what) {
  std::vector<char> buffer(lookup_buffer_size());
  group entry{};
  group* result = nullptr;
  int rc;
  while ((rc = getgrnam_r(name.c_str(), &entry, buffer.data(), buffer.size(), &result)) == ERANGE) {
    buffer.resize(buffer.size() * 2);
  }
  if (rc != 0) throw std::system_error(rc, std::generic_category(), what + ": cannot look up group '" + name + "'");
  if (result == nullptr) {
    throw std::system_error(EINVAL, std::generic_category(), what + ": group '" + name + "' does not exist");
  }
  return entry.gr_gid;
}

PeerAuthoriser::PeerAuthoriser(const std::vector<std::string>& admin_group_names) {
  for (const auto& name : admin_group_names) {
    admin_groups_.push_back(AdminGroup{name, resolve_group(name, "admin group")});
  }
}

bool PeerAuthoriser::is_admin_gid(gid_t gid) const {
  return std::any_of(admin_groups_.begin(), admin_groups_.end(), [gid](const AdminGroup& g) { return g.gid == gid; });
}

std::string PeerAuthoriser::group_list() const {
  if (admin_groups_.empty()) return "none configured";
  std::string list;
  for (const auto& g : admin_groups_) {
    if (!list.empty()) list += ", ";
    list += g.name;
  }
  return list;
}

AuthorisationDecision PeerAuthoriser::authorise(const PeerCredentials& peer) const {
  if (!peer.known) {
    return {false, "peer credentials unknown (TCP clients may not reset)"};
  }
  if (peer.uid == 0) return {true, "uid 0"};
  if (is_admin_gid(peer.gid)) return {true, "peer gid " + std::to_string(peer.gid) + " is an admin group"};
  UserEntry user;
  if (find_user(peer.uid, user)) {
    for (gid_t gid : groups_of(user)) {
      if (is_admin_gid(gid)) {
        return {true, "user " + user.name + " is in admin group gid " + std::to_string(gid)};
      }
    }
  }
  return {false,
          "uid " + std::to_string(peer.uid) + " is not root and not a member of an admin group (" + group_list() + ")"};
}

}  // namespace rimu::daemon
