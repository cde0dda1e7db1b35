#pragma once
// Why socket(AF_CAN, ...) failed with EAFNOSUPPORT: the kernel has no SocketCAN, or a seccomp
// filter refuses the family (systemd's RestrictAddressFamilies= without AF_CAN, which answers
// EAFNOSUPPORT too). The two need opposite fixes, so the hint names the one this process is
// in. A kernel with SocketCAN loaded has /proc/net/can (per network namespace) and
// /sys/module/can; a filter shows as "Seccomp: 2" in /proc/self/status. A filter also keeps
// the kernel from loading can.ko on demand, so "no module loaded" under a filter decides
// nothing: that case names both causes.

#include <string>

namespace rimu::drivers {

struct AfCanRefusal {
  bool kernel_has_can = false;    // /proc/net/can or /sys/module/can exists
  bool seccomp_filtered = false;  // this process runs under a seccomp filter
};

// Reads the two facts from /proc and /sys (no error: an unreadable file is "no").
AfCanRefusal probe_af_can_refusal();

// The parenthesised hint after the errno text, without the parentheses. Pure.
std::string af_can_refusal_hint(const AfCanRefusal& refusal);

}  // namespace rimu::drivers
