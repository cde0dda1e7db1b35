#include "drivers/transport/af_can_refusal.hpp"

#include <sys/stat.h>

#include <fstream>

namespace rimu::drivers {
namespace {

bool exists(const char* path) {
  struct stat st {};
  return ::stat(path, &st) == 0;
}

// proc(5): "Seccomp: 0" disabled, 1 strict, 2 filter.
bool under_seccomp_filter() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Seccomp:", 0) == 0) return line.find('2') != std::string::npos;
  }
  return false;
}

}  // namespace

AfCanRefusal probe_af_can_refusal() {
  return AfCanRefusal{exists("/proc/net/can") || exists("/sys/module/can"), under_seccomp_filter()};
}

std::string af_can_refusal_hint(const AfCanRefusal& r) {
  if (r.kernel_has_can) {
    return "the kernel has SocketCAN (/proc/net/can), so a seccomp filter refuses AF_CAN: under systemd, "
           "RestrictAddressFamilies= must list AF_CAN";
  }
  if (r.seccomp_filtered) {
    return "a seccomp filter is in force (Seccomp: 2 in /proc/self/status) and no CAN module is loaded: under "
           "systemd, RestrictAddressFamilies= must list AF_CAN (a filter also keeps can.ko from loading on demand); "
           "if it does, this kernel has no SocketCAN: load the can and can_raw modules";
  }
  return "this kernel has no SocketCAN: load the can and can_raw modules";
}

}  // namespace rimu::drivers
