// A serial port the service user may not open (the adapter plugged after the privilege drop,
// rimud not in its group): the source's error names the user, the device's group and the fix.
// As root the test refuses itself as "nobody" in a child process; as any other user it
// refuses itself a file it owns (mode 0000). Both are real permission checks of the kernel.
#include <gtest/gtest.h>
#include <grp.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "drivers/transport/device_access.hpp"
#include "drivers/transport/serial_slcan_source.hpp"

namespace rimu::drivers {
namespace {

constexpr uid_t kNobody = 65534;
constexpr gid_t kDialout = 20;  // Debian's base-passwd

bool mentions(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(DeviceAccess, TheTextNamesTheUserTheDevicesGroupAndTheFix) {
  EXPECT_EQ(access_denied_text({"/dev/ttyUSB0", "rimud", 998, "root", "dialout", 0660}),
            "/dev/ttyUSB0: permission denied: rimud runs as rimud (uid 998), and the device is root:dialout mode "
            "0660; give rimud the group dialout: SupplementaryGroups=dialout in rimud.service (or a drop-in), or "
            "`m rimud dialout` in /usr/lib/sysusers.d/rimud.conf, then restart rimud");
  // A device even its group may not write: no group helps.
  EXPECT_EQ(access_denied_text({"/dev/ttyACM0", "uid 4242", 4242, "root", "root", 0600}),
            "/dev/ttyACM0: permission denied: rimud runs as uid 4242, and the device is root:root mode 0600; the "
            "group may not read and write it: a udev rule (GROUP=, MODE=\"0660\") must allow it");
}

TEST(DeviceAccess, NoReasonWhenAccessIsGrantedOrThePathIsMissing) {
  const std::filesystem::path file = std::filesystem::path(::testing::TempDir()) / "rimu-device-access-granted";
  std::ofstream(file) << "x";
  std::filesystem::permissions(file, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  EXPECT_EQ(access_denied_reason(file.string()), std::nullopt);
  EXPECT_EQ(access_denied_reason("/dev/ttyRIMU_NOPE"), std::nullopt);
  std::filesystem::remove(file);
}

// The first status error of a SerialSlcanSource started on path.
std::string first_error(const std::string& path) {
  boost::asio::io_context io;
  SerialSlcanSource source(io, SerialSlcanConfig{path, 115200, SlcanBitrate::k1Mbit, RetryPolicy{5, 5}, 100}, 0);
  source.start();
  std::string error = source.status().error;
  source.stop();
  return error;
}

TEST(SerialSlcanSource, APortTheUserMayNotOpenSaysWhoWasRefusedAndTheFix) {
  char dir_template[] = "/tmp/rimu-device-access-XXXXXX";
  ASSERT_NE(::mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  const std::string port = dir + "/ttyUSB0";
  std::ofstream(port) << "";
  ASSERT_EQ(::chmod(dir.c_str(), 0755), 0);

  std::string error;
  std::string expected_user;
  if (::geteuid() == 0) {
    ASSERT_EQ(::chown(port.c_str(), 0, kDialout), 0);
    ASSERT_EQ(::chmod(port.c_str(), 0660), 0);
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(fds[0]);
      if (::setgroups(0, nullptr) != 0 || ::setgid(kNobody) != 0 || ::setuid(kNobody) != 0) ::_exit(3);
      const std::string e = first_error(port);
      const bool written = ::write(fds[1], e.data(), e.size()) == static_cast<ssize_t>(e.size());
      ::_exit(written ? 0 : 4);
    }
    ::close(fds[1]);
    std::array<char, 1024> buffer{};
    ssize_t n = 0;
    while ((n = ::read(fds[0], buffer.data(), buffer.size())) > 0)
      error.append(buffer.data(), static_cast<std::size_t>(n));
    ::close(fds[0]);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
    group* dialout = ::getgrgid(kDialout);
    const std::string group_name = dialout != nullptr ? dialout->gr_name : "gid 20";
    EXPECT_TRUE(mentions(error, "rimud runs as nobody (uid 65534)")) << error;
    EXPECT_TRUE(mentions(error, "the device is root:" + group_name + " mode 0660")) << error;
    EXPECT_TRUE(mentions(error, "SupplementaryGroups=" + group_name)) << error;
    EXPECT_TRUE(mentions(error, "`m nobody " + group_name + "`")) << error;
  } else {
    ASSERT_EQ(::chmod(port.c_str(), 0000), 0);
    error = first_error(port);
    EXPECT_TRUE(mentions(error, "mode 0000; the group may not read and write it")) << error;
    EXPECT_TRUE(mentions(error, "(uid " + std::to_string(::geteuid()) + ")")) << error;
  }
  EXPECT_EQ(error.rfind(port + ": permission denied: rimud runs as ", 0), 0U) << error;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rimu::drivers
