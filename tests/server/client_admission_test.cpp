// The limit logic of "No lockout" (issue 17) alone: max_clients, the per-user limit and the
// admin reserve, decided for peers whose privilege the test states.
#include <gtest/gtest.h>

#include <stdexcept>

#include "daemon/server/client_admission.hpp"

namespace rimu::daemon {
namespace {

const ClientUser kAlice{1001};
const ClientUser kBob{1002};
const ClientUser kRoot{0};
const ClientUser kTcp{};

auto privileged(bool yes, int* asked = nullptr) {
  return [yes, asked] {
    if (asked != nullptr) ++*asked;
    return yes;
  };
}

TEST(ClientAdmission, OneUserStopsAtTheirLimitOthersStillGetIn) {
  ClientAdmission a({10, 3, 0});
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(a.admit(kAlice, privileged(false)).admitted());
  const auto refused = a.admit(kAlice, privileged(false));
  EXPECT_EQ(refused.refusal, AdmissionRefusal::per_user_limit);
  EXPECT_EQ(refused.message, "too many clients (uid 1001 has 3 connections, max_clients_per_user 3)");
  EXPECT_TRUE(a.admit(kBob, privileged(false)).admitted());
  EXPECT_EQ(a.sessions(), 4u);
  EXPECT_EQ(a.sessions_of(kAlice), 3u);
}

TEST(ClientAdmission, EveryTcpPeerCountsAsOneUser) {
  ClientAdmission a({10, 2, 0});
  EXPECT_TRUE(a.admit(kTcp, privileged(true)).admitted());
  EXPECT_TRUE(a.admit(kTcp, privileged(true)).admitted());
  int asked = 0;
  const auto refused = a.admit(kTcp, privileged(true, &asked));
  // A TCP peer has no uid to be root or an admin by, whatever the lookup would say.
  EXPECT_EQ(asked, 0);
  EXPECT_EQ(refused.refusal, AdmissionRefusal::per_user_limit);
  EXPECT_EQ(refused.message,
            "too many clients (the tcp user (every TCP client) has 2 connections, "
            "max_clients_per_user 2)");
}

TEST(ClientAdmission, TheReserveIsOnlyForPrivilegedPeers) {
  ClientAdmission a({5, 10, 2});
  EXPECT_TRUE(a.admit(kAlice, privileged(false)).admitted());
  EXPECT_TRUE(a.admit(kBob, privileged(false)).admitted());
  EXPECT_TRUE(a.admit(kAlice, privileged(false)).admitted());
  const auto refused = a.admit(kBob, privileged(false));
  EXPECT_EQ(refused.refusal, AdmissionRefusal::admin_reserve);
  EXPECT_EQ(refused.message,
            "too many clients (3 connected; the last 2 of max_clients 5 are kept for root and the admin groups)");
  EXPECT_EQ(a.admit(kTcp, privileged(true)).refusal, AdmissionRefusal::admin_reserve);
  EXPECT_TRUE(a.admit(kRoot, privileged(true)).admitted());
  EXPECT_TRUE(a.admit(kBob, privileged(true)).admitted());  // an admin group member
  const auto full = a.admit(kRoot, privileged(true));
  EXPECT_EQ(full.refusal, AdmissionRefusal::server_full);
  EXPECT_EQ(full.message, "too many clients (5 connected, max_clients 5)");
}

TEST(ClientAdmission, PrivilegedPeersPassThePerUserLimit) {
  ClientAdmission a({6, 1, 0});
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(a.admit(kRoot, privileged(true)).admitted()) << i;
  EXPECT_EQ(a.admit(kRoot, privileged(true)).refusal, AdmissionRefusal::server_full);
}

TEST(ClientAdmission, PrivilegeIsAskedOnlyWhenItDecides) {
  ClientAdmission a({4, 2, 1});
  int asked = 0;
  EXPECT_TRUE(a.admit(kAlice, privileged(false, &asked)).admitted());
  EXPECT_TRUE(a.admit(kAlice, privileged(false, &asked)).admitted());
  EXPECT_EQ(asked, 0);  // the group database is not read for a connection that fits anyway
  EXPECT_FALSE(a.admit(kAlice, privileged(false, &asked)).admitted());
  EXPECT_EQ(asked, 1);
}

TEST(ClientAdmission, AReleasedSlotIsFreeAgain) {
  ClientAdmission a({3, 2, 1});
  EXPECT_TRUE(a.admit(kAlice, privileged(false)).admitted());
  EXPECT_TRUE(a.admit(kAlice, privileged(false)).admitted());
  EXPECT_FALSE(a.admit(kBob, privileged(false)).admitted());
  a.release(kAlice);
  EXPECT_EQ(a.sessions(), 1u);
  EXPECT_EQ(a.sessions_of(kAlice), 1u);
  EXPECT_TRUE(a.admit(kBob, privileged(false)).admitted());
  a.release(kBob);
  a.release(kBob);  // not counted any more: ignored, the totals stay right
  a.release(kAlice);
  EXPECT_EQ(a.sessions(), 0u);
  EXPECT_EQ(a.sessions_of(kBob), 0u);
}

TEST(ClientAdmission, LimitsThatShutEveryoneOutAreRefused) {
  EXPECT_THROW(ClientAdmission({0, 1, 0}), std::invalid_argument);
  EXPECT_THROW(ClientAdmission({4, 0, 0}), std::invalid_argument);
  try {
    ClientAdmission({4, 4, 4});
    FAIL() << "a reserve of every slot was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "admin_reserve (4) must be below max_clients (4): no unprivileged client could connect");
  }
}

}  // namespace
}  // namespace rimu::daemon
