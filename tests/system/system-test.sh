#!/usr/bin/env bash
# One system test: builds the guest (reusing the cached kernel and packages) with the given
# steps, binaries and files, boots it and tallies the results. This is what a CTest entry
# runs; it exits non-zero when the guest cannot be built or booted or any check fails.
#
#   system-test.sh --name NAME --work-dir DIR --steps DIR [--cache-dir DIR] [--bin FILE]...
#                  [--file FILE]... [--module NAME]... [--artifacts DIR] [--usb-serial]
#                  [--persistent-disk MIB] [--slow-disk MIB] [--timeout S] [--step-timeout S]
#
# --module adds a kernel module (and what it needs) to the guest; --artifacts gives the
# guest a disk for the files its steps leave in $SYSTEM_ARTIFACTS, unpacked into DIR;
# --usb-serial a hot-pluggable USB serial adapter; --persistent-disk an ext4 disk that
# outlives a HOST power-cut, after which the guest boots again on it; --slow-disk a
# throttled ext4 disk (run-guest.py).
#
# The cache defaults to $RIMUD_GUEST_CACHE, else DIR/../guest-cache.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
name=""; work_dir=""; steps=""; cache_dir="${RIMUD_GUEST_CACHE:-}"
timeout_s=240; step_timeout_s=120
bins=(); files=(); modules=(); artifacts=(); usb_serial=(); persistent_disk=(); cpu=()
while (($#)); do
  case "$1" in
    --name) name="$2"; shift 2 ;;
    --work-dir) work_dir="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --cache-dir) [[ -n ${RIMUD_GUEST_CACHE:-} ]] || cache_dir="$2"; shift 2 ;;
    --bin) bins+=(--bin "$2"); shift 2 ;;
    --file) files+=(--file "$2"); shift 2 ;;
    --module) modules+=(--module "$2"); shift 2 ;;
    --artifacts) artifacts=(--artifacts "$2"); shift 2 ;;
    --usb-serial) usb_serial=(--usb-serial); shift ;;
    --persistent-disk) persistent_disk+=(--persistent-disk "$2"); shift 2 ;;
    --slow-disk) persistent_disk+=(--slow-disk "$2"); shift 2 ;;
    --smp) cpu+=(--smp "$2"); shift 2 ;;
    --icount) cpu+=(--icount "$2"); shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --step-timeout) step_timeout_s="$2"; shift 2 ;;
    *) echo "system-test: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
if [[ -z $name || -z $work_dir || -z $steps ]]; then
  echo "system-test: --name, --work-dir and --steps are required" >&2
  exit 2
fi
[[ -n $cache_dir ]] || cache_dir="$work_dir/../guest-cache"
mkdir -p "$work_dir"

started=$(date +%s.%N)
if ! bash "$here/build-guest.sh" --out-dir "$work_dir/guest" --cache-dir "$cache_dir" \
      --steps "$steps" "${bins[@]}" "${files[@]}" "${modules[@]}" >"$work_dir/build-guest.log" 2>&1; then
  tail -n 20 "$work_dir/build-guest.log"
  echo "RESULT host:build-guest FAIL see $work_dir/build-guest.log"
  echo "$name: 0 passed, 1 failed"
  exit 1
fi
built=$(date +%s.%N)
echo "system-test: guest built in $(awk -v a="$started" -v b="$built" 'BEGIN { printf "%.1f", b - a }') s ($work_dir/guest/manifest.txt)"

exec /usr/bin/python3 "$here/run-guest.py" --name "$name" \
  --kernel "$work_dir/guest/kernel" --initrd "$work_dir/guest/initramfs.cpio.gz" \
  --work-dir "$work_dir/run" --steps "$steps" --timeout "$timeout_s" \
  --step-timeout "$step_timeout_s" "${files[@]}" "${artifacts[@]}" "${usb_serial[@]}" "${persistent_disk[@]}" "${cpu[@]}"
