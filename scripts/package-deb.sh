#!/usr/bin/env bash
# Builds the Debian packages rimud and python3-rimu from a release tree that is built
# already (CI's build/), without compiling anything again: debian/rules with
# RIMUD_PREBUILT_TREE installs the tree with `cmake --install` instead of configuring and
# building it (debian/rules). Everything else is Debian's own machinery (dpkg-buildpackage,
# debhelper: shlibs, maintainer scripts for the units and the sysusers entry, conffiles).
#
#   package-deb.sh [--arch-only] BUILD_DIR OUT_DIR
#
# Writes OUT_DIR/rimud_VERSION_ARCH.deb and OUT_DIR/python3-rimu_VERSION_all.deb (and the
# .buildinfo and .changes); the packaging runs in OUT_DIR/source, a copy of debian/ and
# python/. --arch-only: rimud alone (dpkg-buildpackage -B; python/ is not needed), what the
# systemd guest installs. scripts/release-deb.sh is the full build from source.
set -euo pipefail

die() { echo "package-deb: error: $*" >&2; exit 1; }
usage="usage: package-deb.sh [--arch-only] BUILD_DIR OUT_DIR"
which=-b
[[ ${1:-} == --arch-only ]] && { which=-B; shift; }
(($# == 2)) || die "$usage"
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
[[ -f $1/CMakeCache.txt && -f $1/cmake_install.cmake ]] || die "$1 is not a configured build tree"
build_dir="$(cd "$1" && pwd)"
mkdir -p "$2"
out_dir="$(cd "$2" && pwd)"
for tool in dpkg-buildpackage dh cmake; do
  command -v "$tool" >/dev/null || die "'$tool' is not installed (run scripts/install-deps.sh)"
done
[[ $which == -B || -f $repo/python/pyproject.toml ]] ||
  die "$repo/python/pyproject.toml is missing: python3-rimu is built from python/ (the rimu client; --arch-only for rimud alone)"
grep -q '^RIMUD_SANITIZE:BOOL=ON' "$build_dir/CMakeCache.txt" && die "$build_dir is a sanitizer build; package a release tree"

# The package's version is the project's: a release that bumps one bumps the other.
project_version="$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build_dir/CMakeCache.txt")"
package_version="$(dpkg-parsechangelog -l "$repo/debian/changelog" -S Version)"
[[ $package_version == "$project_version" ]] ||
  die "debian/changelog says $package_version, CMakeLists.txt's project() says $project_version"

# Everything the tree installs must be built: cmake --install installs what exists.
for target in daemon/rimud tools/rimuctl/rimuctl tools/sim/rimu-sim tools/mc/rimu-mc tools/align/rimu-align tools/cal/rimu-cal; do
  [[ -x $build_dir/$target ]] || die "$build_dir/$target is not built"
done

source_dir="$out_dir/source"
rm -rf "$source_dir"
mkdir -p "$source_dir"
cp -a "$repo/debian" "$source_dir/"
[[ $which == -B ]] || cp -a "$repo/python" "$source_dir/"
rm -f "$out_dir"/*.deb "$out_dir"/*.ddeb "$out_dir"/*.buildinfo "$out_dir"/*.changes
started=$SECONDS
# -b: binary packages only (-B: the architecture-dependent one); -uc -us: unsigned; --no-pre-clean: a fresh copy has nothing to
# clean. The system's directories first in PATH: the package is built with Debian's python3
# (pybuild runs `python3.11 -m build`), not with one a user installed (pyenv, a venv).
# No -dbgsym package: the release tree has no debug information to keep (-O3, no -g).
if ! (cd "$source_dir" && PATH="/usr/sbin:/usr/bin:/sbin:/bin:$PATH" RIMUD_PREBUILT_TREE="$build_dir" \
        DEB_BUILD_OPTIONS="noautodbgsym nocheck ${DEB_BUILD_OPTIONS:-}" \
        dpkg-buildpackage "$which" -uc -us --no-pre-clean) \
      >"$out_dir/dpkg-buildpackage.log" 2>&1; then
  tail -n 30 "$out_dir/dpkg-buildpackage.log" >&2
  die "dpkg-buildpackage failed (log: $out_dir/dpkg-buildpackage.log)"
fi
arch="$(dpkg-architecture -qDEB_HOST_ARCH)"
debs=("rimud_${package_version}_${arch}.deb")
[[ $which == -B ]] || debs+=("python3-rimu_${package_version}_all.deb")
for deb in "${debs[@]}"; do
  [[ -f $out_dir/$deb ]] || die "dpkg-buildpackage did not write $out_dir/$deb"
done
echo "package-deb: $(cd "$out_dir" && ls ./*.deb | tr '\n' ' ')in $((SECONDS - started)) s (log: $out_dir/dpkg-buildpackage.log)"
