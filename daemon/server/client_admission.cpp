#include "daemon/server/client_admission.hpp"

#include <cstdint>
#include <stdexcept>

namespace rimu::daemon {
namespace {
constexpr std::uint64_t kTcpUserKey = std::uint64_t{1} << 32;
}  // namespace

ClientAdmission::ClientAdmission(AdmissionLimits limits) : limits_(limits) {
  if (limits_.max_clients == 0) throw std::invalid_argument("max_clients is 0: no client could connect");
  if (limits_.max_clients_per_user == 0) {
    throw std::invalid_argument("max_clients_per_user is 0: no unprivileged client could connect");
  }
  if (limits_.admin_reserve >= limits_.max_clients) {
    throw std::invalid_argument("admin_reserve (" + std::to_string(limits_.admin_reserve) +
                                ") must be below max_clients (" + std::to_string(limits_.max_clients) +
                                "): no unprivileged client could connect");
  }
}

std::uint64_t ClientAdmission::key_of(const ClientUser& user) { return user ? std::uint64_t{*user} : kTcpUserKey; }

std::string ClientAdmission::user_label(const ClientUser& user) {
  return user ? "uid " + std::to_string(*user) : std::string("the tcp user (every TCP client)");
}

std::size_t ClientAdmission::sessions_of(const ClientUser& user) const {
  const auto it = per_user_.find(key_of(user));
  return it == per_user_.end() ? 0 : it->second;
}

AdmissionDecision ClientAdmission::admit(const ClientUser& user, const std::function<bool()>& is_privileged) {
  if (sessions_ >= limits_.max_clients) {
    return {AdmissionRefusal::server_full, "too many clients (" + std::to_string(sessions_) +
                                               " connected, max_clients " + std::to_string(limits_.max_clients) + ")"};
  }
  const std::size_t mine = sessions_of(user);
  const bool open_slot = sessions_ < limits_.max_clients - limits_.admin_reserve;
  const bool within_own_limit = mine < limits_.max_clients_per_user;
  if (!open_slot || !within_own_limit) {
    // Root and the admin groups pass both limits but the total one.
    const bool privileged = user.has_value() && is_privileged();
    if (!privileged) {
      if (!within_own_limit) {
        return {AdmissionRefusal::per_user_limit, "too many clients (" + user_label(user) + " has " +
                                                      std::to_string(mine) + " connections, max_clients_per_user " +
                                                      std::to_string(limits_.max_clients_per_user) + ")"};
      }
      return {AdmissionRefusal::admin_reserve, "too many clients (" + std::to_string(sessions_) +
                                                   " connected; the last " + std::to_string(limits_.admin_reserve) +
                                                   " of max_clients " + std::to_string(limits_.max_clients) +
                                                   " are kept for root and the admin groups)"};
    }
  }
  ++sessions_;
  ++per_user_[key_of(user)];
  return {AdmissionRefusal::none, {}};
}

void ClientAdmission::release(const ClientUser& user) {
  const auto it = per_user_.find(key_of(user));
  if (it == per_user_.end()) return;
  if (sessions_ > 0) --sessions_;
  if (--it->second == 0) per_user_.erase(it);
}

}  // namespace rimu::daemon
