#pragma once
// Why the user rimud runs as may not open a device, said so an operator can fix it. After the
// privilege drop a device that appears later (a USB serial adapter plugged after boot) is
// opened as the service user, and a bare "Permission denied" names neither who was refused
// nor what would let it in.

#include <optional>
#include <string>
#include <sys/types.h>

namespace rimu::drivers {

// What the refusal is made of: the device's owner, group and mode, and who asked.
struct DeviceAccessFacts {
  std::string path;
  std::string user;  // the effective user (its name, or "uid N" without one)
  uid_t uid = 0;
  std::string owner;  // the device's owner and group, named (or numbered)
  std::string group;
  mode_t mode = 0;  // permission bits
};

// The message for a refusal: the path, the user, the device's owner, group and mode, and the
// fix (the group as a supplementary group of the service: SupplementaryGroups= in the unit,
// `m USER GROUP` in sysusers.d). Pure.
std::string access_denied_text(const DeviceAccessFacts& facts);

// When path exists and the effective user may not both read and write it, access_denied_text
// of the facts the system gives; otherwise nullopt (including when the path is missing: that
// is the caller's own error). One faccessat(2) when access is granted.
std::optional<std::string> access_denied_reason(const std::string& path);

}  // namespace rimu::drivers
