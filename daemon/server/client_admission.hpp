// Who gets a health-socket slot, so that no local user can lock the operator out (issue 17,
// "No lockout"): at most max_clients sessions; of those, the last `admin_reserve` only for
// privileged peers (uid 0 or an admin group member); and each unprivileged user at most
// max_clients_per_user. TCP peers have no uid: they are counted together as one user, "tcp",
// and are never privileged. Pure bookkeeping: no sockets, no clock, no user database; the
// caller says whether a peer is privileged (asked only when the answer matters, since it
// reads the group database).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <unordered_map>

namespace rimu::daemon {

struct AdmissionLimits {
  std::size_t max_clients;           // every session, privileged or not
  std::size_t max_clients_per_user;  // sessions of one unprivileged uid (or of all TCP peers)
  std::size_t admin_reserve;         // of max_clients, kept for privileged peers
};

// The user a connection counts against: a Unix peer's uid, or nullopt for the "tcp" user
// (and for a Unix peer whose credentials could not be read).
using ClientUser = std::optional<uid_t>;

enum class AdmissionRefusal { none, server_full, admin_reserve, per_user_limit };

struct AdmissionDecision {
  AdmissionRefusal refusal;
  std::string message;  // for the ERROR object when refused: starts "too many clients"
  bool admitted() const { return refusal == AdmissionRefusal::none; }
};

class ClientAdmission {
 public:
  // Throws std::invalid_argument naming the limit when admin_reserve >= max_clients or a
  // limit is 0 (nobody could ever connect).
  explicit ClientAdmission(AdmissionLimits limits);

  // Decides for one new connection and, when admitted, counts it. is_privileged is called at
  // most once, and only when an unprivileged peer would be refused. O(1).
  AdmissionDecision admit(const ClientUser& user, const std::function<bool()>& is_privileged);
  // A counted session ended. O(1).
  void release(const ClientUser& user);

  std::size_t sessions() const { return sessions_; }
  std::size_t sessions_of(const ClientUser& user) const;
  const AdmissionLimits& limits() const { return limits_; }

 private:
  static std::string user_label(const ClientUser& user);
  // uid, or a key no uid has (uid_t is 32 bits) for the "tcp" user.
  static std::uint64_t key_of(const ClientUser& user);

  AdmissionLimits limits_;
  std::size_t sessions_ = 0;
  std::unordered_map<std::uint64_t, std::size_t> per_user_;
};

}  // namespace rimu::daemon
