// Started as root, rimud becomes its configured user; the drop is checked in a child process
// (it cannot be undone in the test process itself).
#include "daemon/service/privilege_drop.hpp"

#include <grp.h>
#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <system_error>

#include "tests/server/server_test_support.hpp"

#include <gtest/gtest.h>

namespace rimu::daemon {
namespace {

using testing::ensure_test_group;
using testing::ensure_test_user;
using testing::ensure_user_in_group;
using testing::wait_exit_status;

template <typename Body>
int in_child(Body body) {
  const pid_t child = fork();
  if (child == 0) {
    int code = 0;
    try {
      code = body();
    } catch (...) {
      code = 100;
    }
    _exit(code);
  }
  return wait_exit_status(child);
}

TEST(PrivilegeDrop, RootBecomesTheUserWithItsGroupsAndCannotReturn) {
  if (geteuid() != 0)
    GTEST_SKIP() << "needs root to create a user and become it"
                    " (a user namespace without newuidmap maps this one uid only): run as root";
  const uid_t uid = ensure_test_user("rimud-test-daemon");
  const gid_t extra = ensure_test_group("rimud-test-dialout");
  ensure_user_in_group("rimud-test-daemon", "rimud-test-dialout");
  const gid_t primary = getpwnam("rimud-test-daemon")->pw_gid;
  const int code = in_child([&] {
    const auto result = drop_privileges_to("rimud-test-daemon");
    if (!result.dropped) return 1;
    uid_t r, e, s;
    getresuid(&r, &e, &s);
    if (r != uid || e != uid || s != uid) return 2;
    gid_t gr, ge, gs;
    getresgid(&gr, &ge, &gs);
    if (gr != primary || ge != primary || gs != primary) return 3;
    std::vector<gid_t> groups(static_cast<std::size_t>(getgroups(0, nullptr)));
    getgroups(static_cast<int>(groups.size()), groups.data());
    if (std::find(groups.begin(), groups.end(), extra) == groups.end()) return 4;  // e.g. dialout for a serial adapter
    if (std::find(groups.begin(), groups.end(), gid_t{0}) != groups.end()) return 5;  // root's group is gone
    if (setuid(0) == 0 || setgid(0) == 0) return 6;
    if (result.detail.find("now uid " + std::to_string(uid) + " (rimud-test-daemon)") != 0) return 7;
    return 0;
  });
  EXPECT_EQ(code, 0);
}

TEST(PrivilegeDrop, NotRootIsANoOp) {
  if (geteuid() == 0) {
    const uid_t uid = ensure_test_user("rimud-test-daemon");
    const int code = in_child([&] {
      if (setresuid(uid, uid, uid) != 0) return 9;
      const auto result = drop_privileges_to("nobody");
      return (!result.dropped && getuid() == uid && result.detail.find("not root") == 0) ? 0 : 1;
    });
    EXPECT_EQ(code, 0);
  } else {
    const uid_t before = getuid();
    const auto result = drop_privileges_to("nobody");
    EXPECT_FALSE(result.dropped);
    EXPECT_EQ(getuid(), before);
  }
}

// Not root, the call is a no-op before any lookup: the check then runs as root in a user
// namespace, where the lookups and the refusal happen as for real root.
TEST(PrivilegeDrop, UnknownUserAndRootAreErrorsNamingTheUser) {
  const auto body = [] {
    try {
      drop_privileges_to("rimud-no-such-user");
      return 1;
    } catch (const std::system_error& e) {
      if (std::string(e.what()).find("dropping privileges to user 'rimud-no-such-user': no such user") != 0) return 2;
    }
    try {
      drop_privileges_to("root");
      return 3;
    } catch (const std::system_error& e) {
      if (std::string(e.what()).find("refusing to run the daemon as root") == std::string::npos) return 4;
    }
    return geteuid() == 0 ? 0 : 5;  // nothing changed on the failures
  };
  const int code = geteuid() == 0 ? in_child(body) : wait_exit_status(testing::fork_as_namespace_root(body));
  if (code == testing::kNoUserNamespace) {
    GTEST_SKIP() << "not root, and no user namespace to be root in (unshare(CLONE_NEWUSER) refused): run as root";
  }
  EXPECT_EQ(code, 0);
}

}  // namespace
}  // namespace rimu::daemon
