#!/usr/bin/env bash
# The system_systemd CTest entry: builds the systemd guest (kernel and modules from the
# harness's cache, the cached Debian rootfs, this build tree installed into it) and boots it
# with tests/system/run-guest.py, which tallies the RESULT lines. Exits non-zero when the
# guest cannot be built or booted or any check fails.
#
#   systemd-test.sh --name NAME --work-dir DIR --build-dir BUILD --steps DIR
#       [--guest-cache DIR] [--rootfs-cache DIR] [--file FILE]... [--timeout S] [--step-timeout S]
#       [--deb-dir DIR]
#
# --deb-dir: where the tree's packages were made already (build-systemd-guest.sh packages the
# tree itself otherwise).
#
# $RIMUD_GUEST_CACHE, when set, holds both caches (the rootfs in its systemd-rootfs/), so
# several build trees share one download. $RIMUD_SYSTEMD_TEST_DROPIN names a drop-in for
# rimud.service to put in the guest (to see which checks a unit change breaks).
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
name=""; work_dir=""; build_dir=""; steps=""; guest_cache=""; rootfs_cache=""
timeout_s=300; step_timeout_s=120; deb_dir=""
files=()
while (($#)); do
  case "$1" in
    --name) name="$2"; shift 2 ;;
    --work-dir) work_dir="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --guest-cache) guest_cache="$2"; shift 2 ;;
    --rootfs-cache) rootfs_cache="$2"; shift 2 ;;
    --file) files+=(--file "$2"); shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --step-timeout) step_timeout_s="$2"; shift 2 ;;
    --deb-dir) deb_dir="$2"; shift 2 ;;
    *) echo "systemd-test: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
if [[ -z $name || -z $work_dir || -z $build_dir || -z $steps ]]; then
  echo "systemd-test: --name, --work-dir, --build-dir and --steps are required" >&2
  exit 2
fi
if [[ -n ${RIMUD_GUEST_CACHE:-} ]]; then
  guest_cache="$RIMUD_GUEST_CACHE"
  rootfs_cache="$RIMUD_GUEST_CACHE/systemd-rootfs"
fi
[[ -n $guest_cache ]] || guest_cache="$work_dir/../guest-cache"
[[ -n $rootfs_cache ]] || rootfs_cache="$work_dir/../rootfs-cache"
mkdir -p "$work_dir"

started=$(date +%s.%N)
if ! bash "$here/build-systemd-guest.sh" --out-dir "$work_dir/guest" --build-dir "$build_dir" --steps "$steps" \
      --guest-cache "$guest_cache" --rootfs-cache "$rootfs_cache" "${files[@]}" \
      ${RIMUD_SYSTEMD_TEST_DROPIN:+--dropin "$RIMUD_SYSTEMD_TEST_DROPIN"} ${deb_dir:+--deb-dir "$deb_dir"} >"$work_dir/build-guest.log" 2>&1; then
  tail -n 20 "$work_dir/build-guest.log"
  echo "RESULT host:build-guest FAIL see $work_dir/build-guest.log"
  echo "$name: 0 passed, 1 failed"
  exit 1
fi
built=$(date +%s.%N)
echo "system-test: guest built in $(awk -v a="$started" -v b="$built" 'BEGIN { printf "%.1f", b - a }') s" \
     "($(tr '\n' ' ' <"$work_dir/guest/timing.txt"); $work_dir/guest/manifest.txt)"
grep -h "base root filesystem" "$work_dir/build-guest.log" | sed 's/^/system-test: /'

# The rootfs unpacks to about 150 MB of tmpfs, next to the 150 MB archive itself.
/usr/bin/python3 "$here/../run-guest.py" --name "$name" \
  --kernel "$work_dir/guest/kernel" --initrd "$work_dir/guest/initramfs.cpio" \
  --work-dir "$work_dir/run" --steps "$steps" --timeout "$timeout_s" \
  --step-timeout "$step_timeout_s" --memory 1G "${files[@]}"
status=$?
echo "system-test: $name took $(awk -v a="$started" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s in all"
exit $status
