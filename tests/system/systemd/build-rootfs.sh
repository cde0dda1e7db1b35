#!/usr/bin/env bash
# Builds (or finds in the cache) the base root filesystem of the systemd guest: Debian 12
# minbase with systemd as init, made by mmdebstrap from the mirror apt is configured with.
# Prints the directory of the cached root filesystem on stdout.
#
#   build-rootfs.sh --cache-dir DIR [--package NAME]... [--for-binary FILE]...
#
# --for-binary adds the Debian packages that hold the shared libraries FILE needs (ldd, then
# dpkg -S), so that rimud and rimuctl built on this machine run unchanged in the guest.
#
# The cache entry DIR/rootfs-<key>/ is keyed on this script, the suite, the apt sources and
# the package names; a warm run with the same key only prints the path. Older entries are
# removed when a new one is made (each is about 120 MB). Delete DIR to pick up new package
# versions from the mirror.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
suite=bookworm
cache_dir=""
# What the checks use: systemd as PID 1, iproute2 (vcan0), can-utils (canplayer, candump),
# kmod (the kernel's module autoload calls modprobe), jq (reading HEALTH in the steps),
# passwd (an operator account for the socket permission check).
packages=(systemd systemd-sysv iproute2 can-utils kmod jq passwd)
binaries=()

die() { echo "build-rootfs: error: $*" >&2; exit 1; }
log() { echo "build-rootfs: $*" >&2; }

while (($#)); do
  case "$1" in
    --cache-dir) cache_dir="$2"; shift 2 ;;
    --package) packages+=("$2"); shift 2 ;;
    --for-binary) binaries+=("$2"); shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
[[ -n $cache_dir ]] || die "--cache-dir is required"
for tool in mmdebstrap dpkg-query ldd flock sha256sum; do
  command -v "$tool" >/dev/null || die "'$tool' is not installed (run scripts/install-deps.sh)"
done
[[ $(id -u) -eq 0 ]] || die "mmdebstrap needs root here (its root mode: chroot and mounts for maintainer scripts)"

# The packages that own the binaries' libraries on this machine (the same Debian release, so
# the same packages exist on the mirror). dpkg knows each file by the path its package ships,
# which on a merged-/usr system may be the /lib or the /usr/lib spelling, of the link or of
# its target: all spellings go to one dpkg -S (each call reads dpkg's whole file database).
libs=()
for bin in "${binaries[@]}"; do
  [[ -x $bin ]] || die "no such executable: $bin"
  listing="$(LC_ALL=C ldd "$bin")" || die "ldd $bin failed"
  grep -q 'not found' <<<"$listing" && die "$bin needs libraries this machine lacks: $(grep 'not found' <<<"$listing" | tr -s ' \t\n' ' ')"
  mapfile -t -O "${#libs[@]}" libs < <(awk '/=> \// { print $3 } /^[ \t]+\/[^ ]+ \(/ { print $1 }' <<<"$listing")
done
if ((${#libs[@]})); then
  declare -A spellings=()
  candidates=()
  for lib in $(printf '%s\n' "${libs[@]}" | sort -u); do
    real="$(readlink -f "$lib")"
    spellings[$lib]="$lib $real ${lib#/usr} ${real#/usr} /usr${lib#/usr} /usr${real#/usr}"
    candidates+=(${spellings[$lib]})
  done
  declare -A owner_of=()
  while IFS= read -r line; do
    # "package:arch: /path" (or "package: /path"); diversions and multiple owners aside.
    path="${line##*: }"; pkg="${line%%: *}"; pkg="${pkg%%:*}"
    [[ $line == *": /"* && $pkg != *,* ]] && owner_of[$path]="$pkg"
  done < <(dpkg -S $(printf '%s\n' "${candidates[@]}" | sort -u) 2>/dev/null)
  for lib in "${!spellings[@]}"; do
    owner=""
    for candidate in ${spellings[$lib]}; do
      [[ -n ${owner_of[$candidate]:-} ]] && { owner="${owner_of[$candidate]}"; break; }
    done
    [[ -n $owner ]] || die "no Debian package owns $lib (needed by ${binaries[*]})"
    packages+=("$owner")
  done
fi
mapfile -t packages < <(printf '%s\n' "${packages[@]}" | LC_ALL=C sort -u)

sources="$(/usr/bin/python3 "$here/apt-sources.py" "$suite")" || die "cannot read the apt sources for $suite"
key="$( {
  sha256sum "$0" | cut -d' ' -f1
  echo "$suite"
  echo "$sources"
  echo "${packages[*]}"
  mmdebstrap --version 2>&1
} | sha256sum | cut -c1-16 )"

mkdir -p "$cache_dir"
cache_dir="$(cd "$cache_dir" && pwd)"
entry="$cache_dir/rootfs-$key"
# Build trees may share one cache: one builder at a time.
exec 9>"$cache_dir/.rootfs.lock"
flock 9
if [[ -f $entry/complete ]]; then
  log "base root filesystem cached: $entry"
  echo "$entry"
  exit 0
fi

log "bootstrapping Debian $suite ($(wc -l <<<"$sources") apt sources: $(awk '{ print $(NF-1) }' <<<"$sources" | tr '\n' ' ')) with ${packages[*]}"
rm -rf "$entry.new"
mkdir -p "$entry.new"
printf '%s\n' "$sources" >"$entry.new/sources.list"
started=$(date +%s)
# Documentation, manual pages and translations are never read in the guest: not unpacked.
# hwdb.bin: udev's hardware database, 10 MB the guest never looks up. The merged-usr hook
# makes the /usr merge itself (and installs usr-is-merged), instead of the usrmerge package,
# which would pull in perl: 50 MB more to unpack at every boot. The eatmydata hook turns
# dpkg's fsync calls into no-ops while the tree is made (it is thrown away on failure anyway).
if ! mmdebstrap --variant=minbase --include="$(IFS=,; echo "${packages[*]}")" \
      --hook-dir=/usr/share/mmdebstrap/hooks/merged-usr --hook-dir=/usr/share/mmdebstrap/hooks/eatmydata \
      --dpkgopt='path-exclude=/usr/share/doc/*' --dpkgopt='path-exclude=/usr/share/man/*' \
      --dpkgopt='path-exclude=/usr/share/info/*' --dpkgopt='path-exclude=/usr/share/locale/*' \
      --aptopt='Acquire::Retries "3"' \
      --customize-hook='rm -f "$1/usr/lib/udev/hwdb.bin" "$1/etc/udev/hwdb.bin"' \
      "$suite" "$entry.new/root" "$entry.new/sources.list" >"$entry.new/mmdebstrap.log" 2>&1; then
  tail -n 30 "$entry.new/mmdebstrap.log" >&2
  die "mmdebstrap failed (log: $entry.new/mmdebstrap.log)"
fi
dpkg-query --admindir="$entry.new/root/var/lib/dpkg" -W -f '${Package} ${Version}\n' >"$entry.new/packages.txt"
echo "$(($(date +%s) - started))" >"$entry.new/bootstrap-seconds"
for old in "$cache_dir"/rootfs-*; do
  [[ $old == "$entry.new" || ! -d $old ]] || rm -rf "$old"
done
mv "$entry.new" "$entry"
touch "$entry/complete"
log "base root filesystem made in $(cat "$entry/bootstrap-seconds") s: $entry ($(wc -l <"$entry/packages.txt") packages, $(du -sm "$entry/root" | cut -f1) MB)"
echo "$entry"
