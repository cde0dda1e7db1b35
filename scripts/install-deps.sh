#!/usr/bin/env bash
# Installs the Debian 12 packages rimud needs:
#   install-deps.sh          everything that building rimud and running all of its tests needs;
#   install-deps.sh --build  only what building rimud and its tools needs (scripts/main.sh).
# Idempotent: a second run on a machine that has them all does no network work.
set -euo pipefail

build_packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libboost-dev libboost-math-dev
  libserialport-dev libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libsystemd-dev
)
packages=(
  "${build_packages[@]}"
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev clang-format clang-tidy
  can-utils python3-can gnuplot-nox
  qemu-system-x86 busybox-static cpio kmod xz-utils e2fsprogs
  systemd iproute2
  mmdebstrap
  time
)

case "${1:-}" in
  "") ;;
  --build) packages=("${build_packages[@]}") ;;
  *) echo "install-deps: unknown argument '$1' (none, or --build)" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if ((${#missing[@]})); then
  if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; else SUDO=; fi
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all ${#packages[@]} packages present"
fi
