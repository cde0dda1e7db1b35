// Who may ?RESET: uid 0, or a peer in one of the configured admin groups. Membership is read
// from the group database (getgrouplist) at the time of the request, so adding an operator to
// the group works without restarting rimud; the group names are resolved once, at start, so
// a misspelt group is a startup error rather than a silent "nobody may reset".
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "daemon/server/health_server.hpp"

namespace rimu::daemon {

struct AuthorisationDecision {
  bool allowed;
  std::string reason;  // why not (for the ERROR object), or which rule allowed it
};

class PeerAuthoriser {
 public:
  // Throws std::system_error (EINVAL) naming a group that does not exist.
  explicit PeerAuthoriser(const std::vector<std::string>& admin_group_names);

  AuthorisationDecision authorise(const PeerCredentials& peer) const;

 private:
  struct AdminGroup {
    std::string name;
    gid_t gid;
  };
  std::vector<AdminGroup> admin_groups_;

  bool is_admin_gid(gid_t gid) const;
  std::string group_list() const;
};

// The gid of a group by name; throws std::system_error (EINVAL) naming `what` if unknown.
gid_t resolve_group(const std::string& name, const std::string& what);

}  // namespace rimu::daemon
