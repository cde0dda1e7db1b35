#!/usr/bin/env bash
# The Debian packages built as Debian builds them, from source: `dpkg-buildpackage -b -uc -us`
# on a copy of the committed tree (configure, build and install by debhelper; debian/rules),
# then lintian on the result. Run before a release (README, "Before a release"); CI packages
# its own release tree instead (scripts/package-deb.sh), without compiling rimud again.
#
#   release-deb.sh [OUT_DIR] [--allow-dirty]
#
# OUT_DIR (default build-release-deb/) receives the .deb files, the .changes, the build log
# and lintian's report. Exits non-zero on a failed build or any lintian error; prints the
# warnings. --allow-dirty packages the working tree's files as they are (tracked and
# untracked, not ignored) instead of refusing uncommitted changes.
set -euo pipefail

die() { echo "release-deb: error: $*" >&2; exit 1; }
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out_dir="$repo/build-release-deb"
allow_dirty=0
for arg in "$@"; do
  case $arg in
    --allow-dirty) allow_dirty=1 ;;
    -*) die "unknown option '$arg' (usage: release-deb.sh [OUT_DIR] [--allow-dirty])" ;;
    *) out_dir="$arg" ;;
  esac
done
for tool in git dpkg-buildpackage dpkg-checkbuilddeps lintian; do
  command -v "$tool" >/dev/null || die "'$tool' is not installed (run scripts/install-deps.sh)"
done
cd "$repo"
if ((!allow_dirty)) && [[ -n $(git status --porcelain) ]]; then
  die "the tree has uncommitted changes (git status); commit them, or --allow-dirty"
fi
# Checked here, before the copy and the build, with the list of what is missing.
dpkg-checkbuilddeps debian/control || die "install the missing build dependencies (scripts/install-deps.sh)"
version="$(dpkg-parsechangelog -S Version)"
mkdir -p "$out_dir"
out_dir="$(cd "$out_dir" && pwd)"
source_dir="$out_dir/rimud-$version"
rm -rf "$source_dir" "$out_dir"/*.deb "$out_dir"/*.buildinfo "$out_dir"/*.changes
mkdir -p "$source_dir"
if ((allow_dirty)); then
  git ls-files -z --cached --others --exclude-standard | tar --null -T - -cf - | tar -xf - -C "$source_dir"
else
  git archive HEAD | tar -xf - -C "$source_dir"
fi

started=$SECONDS
echo "release-deb: dpkg-buildpackage -b -uc -us in $source_dir (log: $out_dir/dpkg-buildpackage.log)"
# The system's directories first in PATH: Debian's python3 and tools, not a user's.
if ! (cd "$source_dir" && PATH="/usr/sbin:/usr/bin:/sbin:/bin:$PATH" dpkg-buildpackage -b -uc -us) \
      >"$out_dir/dpkg-buildpackage.log" 2>&1; then
  tail -n 40 "$out_dir/dpkg-buildpackage.log" >&2
  die "dpkg-buildpackage failed after $((SECONDS - started)) s (log: $out_dir/dpkg-buildpackage.log)"
fi
build_seconds=$((SECONDS - started))
changes="$(ls "$out_dir"/rimud_"${version}"_*.changes)"
lintian --tag-display-limit 0 "$changes" >"$out_dir/lintian.txt" 2>&1 || true
errors=$(grep -c '^E: ' "$out_dir/lintian.txt" || true)
warnings=$(grep -c '^W: ' "$out_dir/lintian.txt" || true)
grep -E '^[EW]: ' "$out_dir/lintian.txt" || true
echo "release-deb: $(cd "$out_dir" && ls ./*.deb | tr '\n' ' ')built in $build_seconds s;" \
  "lintian: $errors errors, $warnings warnings ($out_dir/lintian.txt); $((SECONDS - started)) s in all"
((errors == 0)) || die "lintian found $errors errors"
