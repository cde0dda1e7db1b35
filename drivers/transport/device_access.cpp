#include "drivers/transport/device_access.hpp"

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>

namespace rimu::drivers {
namespace {

std::string user_name(uid_t uid) {
  std::array<char, 4096> buffer{};
  passwd entry{};
  passwd* found = nullptr;
  if (::getpwuid_r(uid, &entry, buffer.data(), buffer.size(), &found) == 0 && found != nullptr) return found->pw_name;
  return "uid " + std::to_string(uid);
}

std::string group_name(gid_t gid) {
  std::array<char, 4096> buffer{};
  group entry{};
  group* found = nullptr;
  if (::getgrgid_r(gid, &entry, buffer.data(), buffer.size(), &found) == 0 && found != nullptr) return found->gr_name;
  return "gid " + std::to_string(gid);
}

std::string octal(mode_t mode) {
  std::array<char, 8> text{};
  std::snprintf(text.data(), text.size(), "%04o", static_cast<unsigned>(mode & 07777U));
  return text.data();
}

}  // namespace

std::string access_denied_text(const DeviceAccessFacts& f) {
  std::string text = f.path + ": permission denied: rimud runs as " + f.user;
  if (f.user.rfind("uid ", 0) != 0) text += " (uid " + std::to_string(f.uid) + ")";
  text += ", and the device is " + f.owner + ":" + f.group + " mode " + octal(f.mode);
  if ((f.mode & 0060U) == 0060U) {
    // The usual case: a tty of group dialout, rw for the group.
    text += "; give " + f.user + " the group " + f.group + ": SupplementaryGroups=" + f.group +
            " in rimud.service (or a drop-in), or `m " + f.user + " " + f.group +
            "` in /usr/lib/sysusers.d/rimud.conf, then restart rimud";
  } else {
    text += "; the group may not read and write it: a udev rule (GROUP=, MODE=\"0660\") must allow it";
  }
  return text;
}

std::optional<std::string> access_denied_reason(const std::string& path) {
  if (::faccessat(AT_FDCWD, path.c_str(), R_OK | W_OK, AT_EACCESS) == 0 || errno != EACCES) return std::nullopt;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  const uid_t uid = ::geteuid();
  return access_denied_text(
      DeviceAccessFacts{path, user_name(uid), uid, user_name(st.st_uid), group_name(st.st_gid), st.st_mode});
}

}  // namespace rimu::drivers
