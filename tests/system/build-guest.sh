#!/usr/bin/env bash
# Builds the system-test guest: a Debian kernel and a gzip cpio initramfs holding busybox,
# can-utils, iproute2's ip, the CAN kernel modules, our binaries with their shared
# libraries, the step scripts and their files. Everything comes from Debian packages
# (apt-get download, unpacked with dpkg-deb); the .debs and the unpacked kernel are cached
# in --cache-dir, so a second run needs no network.
#
#   build-guest.sh --out-dir DIR --steps DIR [--cache-dir DIR] [--bin FILE]... [--file FILE]...
#                  [--module NAME]...
#
# --steps is required (an empty directory for a guest without steps).
#
# Writes DIR/kernel (the uncompressed PVH vmlinux when the image has one, else the bzImage),
# DIR/initramfs.cpio.gz and DIR/manifest.txt (what went in).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out_dir=""
cache_dir=""
steps_dir=""
bins=()
files=()
# The kernel's own CAN stack and the virtual CAN driver; their dependencies are added.
modules=(can can-raw vcan)
user_packages=(busybox-static can-utils iproute2)

die() { echo "build-guest: error: $*" >&2; exit 1; }
usage="usage: build-guest.sh --out-dir DIR --steps DIR [--cache-dir DIR] [--bin FILE]... [--file FILE]... [--module NAME]..."
log() { echo "build-guest: $*" >&2; }

while (($#)); do
  case "$1" in
    --out-dir) out_dir="$2"; shift 2 ;;
    --cache-dir) cache_dir="$2"; shift 2 ;;
    --steps) steps_dir="$2"; shift 2 ;;
    --bin) bins+=("$2"); shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    --module) modules+=("$2"); shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
missing=()
[[ -n $out_dir ]] || missing+=(--out-dir)
[[ -n $steps_dir ]] || missing+=(--steps)
((${#missing[@]} == 0)) || die "missing ${missing[*]}"$'\n'"$usage"
[[ -n $cache_dir ]] || cache_dir="$out_dir/../guest-cache"
for tool in apt-get apt-cache dpkg-deb cpio gzip xz ldd modinfo readelf flock; do
  command -v "$tool" >/dev/null || die "'$tool' is not installed (run scripts/install-deps.sh)"
done
for f in "${bins[@]}" "${files[@]}"; do [[ -f $f ]] || die "no such file: $f"; done
[[ -d $steps_dir ]] || die "no such steps directory: $steps_dir"

mkdir -p "$out_dir" "$cache_dir/debs"
out_dir="$(cd "$out_dir" && pwd)"
cache_dir="$(cd "$cache_dir" && pwd)"
debs="$cache_dir/debs"
# Build trees may share one cache (RIMUD_GUEST_CACHE): one builder at a time fills it.
exec 9>"$cache_dir/.lock"
flock 9

# linux-image-amd64 is a metapackage; the kernel is the versioned image it depends on. The
# answer is remembered so that a machine without apt lists (or network) reuses the cache.
resolve_kernel_package() {
  local name
  name="$(apt-cache depends linux-image-amd64 2>/dev/null |
          awk '$1 == "Depends:" && $2 ~ /^linux-image-[0-9]/ { print $2; exit }')"
  if [[ -n $name ]]; then
    echo "$name" >"$cache_dir/kernel-package"
  elif [[ -f $cache_dir/kernel-package ]]; then
    name="$(cat "$cache_dir/kernel-package")"
    log "apt-cache cannot resolve linux-image-amd64; using the cached $name"
  else
    die "cannot resolve linux-image-amd64 to a kernel package (apt-cache depends linux-image-amd64 found none; run apt-get update)"
  fi
  echo "$name"
}

# Prints the path of the cached .deb of package $1, downloading it first if needed.
fetch_deb() {
  local package="$1" found
  found="$(find "$debs" -maxdepth 1 -name "${package}_*.deb" | sort | tail -n 1)"
  if [[ -z $found ]]; then
    log "downloading $package"
    # -o APT::Sandbox::User=root: the cache belongs to whoever runs the build, not to _apt.
    (cd "$debs" && apt-get -q -o APT::Sandbox::User=root download "$package" >&2) ||
      die "apt-get download $package failed (is apt-get update done, and Debian's mirror reachable?)"
    found="$(find "$debs" -maxdepth 1 -name "${package}_*.deb" | sort | tail -n 1)"
    [[ -n $found ]] || die "apt-get download $package left no ${package}_*.deb in $debs"
  fi
  echo "$found"
}

# The uncompressed kernel inside a bzImage, when it is an ELF with a PVH entry note (Xen
# note type 18, XEN_ELFNOTE_PHYS32_ENTRY): QEMU then starts it directly, without the
# bzImage's own decompressor, which takes 4 s on an idle host under TCG and 15 s or more on
# a loaded one (xz, emulated instruction by instruction).
extract_pvh_vmlinux() {
  local image="$1" out="$2" offset
  offset="$(LC_ALL=C grep -abo $'\xfd7zXZ' "$image" | head -n 1 | cut -d: -f1)"
  [[ -n $offset ]] || return 1
  # Not a pipe: xz stops at the end of its stream, and under pipefail tail's SIGPIPE would
  # count as a failure.
  xz -dc --single-stream <(tail -c +"$((offset + 1))" "$image") >"$out" 2>/dev/null || return 1
  [[ $(head -c 4 "$out") == $'\x7fELF' ]] || return 1
  readelf -n "$out" 2>/dev/null | grep -q 'Xen.*0x00000012' || return 1
}

# Unpacks the kernel package's vmlinuz and the .ko files of the wanted modules and all they
# depend on (modinfo depends), decompressed (busybox insmod may not read .ko.xz/.ko.zst).
# Writes load-order: file names, dependencies first.
prepare_kernel() {
  local package="$1" deb="$2" dir="$cache_dir/kernel/$1"
  mkdir -p "$dir/extract" "$dir/modules"
  if [[ ! -f $dir/vmlinuz || ! -f $dir/listing.txt ]]; then
    dpkg-deb --fsys-tarfile "$deb" | tar -t >"$dir/listing.txt.new" || die "cannot list $deb"
    mv "$dir/listing.txt.new" "$dir/listing.txt"
    local image
    image="$(grep -m1 -E '^\./boot/vmlinuz-' "$dir/listing.txt")" || die "$deb has no boot/vmlinuz-*"
    dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$dir/extract" "$image" || die "cannot unpack $image from $deb"
    cp "$dir/extract/$image" "$dir/vmlinuz"
  fi
  if [[ ! -f $dir/kernel ]]; then
    if extract_pvh_vmlinux "$dir/vmlinuz" "$dir/vmlinux.new"; then
      mv "$dir/vmlinux.new" "$dir/kernel"
      echo "pvh-elf" >"$dir/kernel-format"
    else
      log "no PVH vmlinux in the bzImage of $package; booting the bzImage (slower: it decompresses itself under TCG)"
      rm -f "$dir/vmlinux.new"
      cp "$dir/vmlinuz" "$dir/kernel"
      echo "bzImage" >"$dir/kernel-format"
    fi
  fi
  kernel_release="$(grep -m1 -oE '^\./lib/modules/[^/]+/' "$dir/listing.txt" | cut -d/ -f4)"

  # "module_name path" for every module in the package, names with _ for -, as modprobe
  # compares them.
  if [[ ! -f $dir/module-index ]]; then
    awk '/^\.\/lib\/modules\/.*\.ko(\.xz|\.zst|\.gz)?$/ {
           n = $0; sub(/.*\//, "", n); sub(/\.ko.*/, "", n); gsub(/-/, "_", n); print n, $0 }' \
      "$dir/listing.txt" >"$dir/module-index"
  fi
  local -A path_of=() wanted=() seen=()
  local name path
  while read -r name path; do path_of[$name]="$path"; done <"$dir/module-index"

  local order=() pending=() m
  for m in "${modules[@]}"; do pending+=("${m//-/_}"); done
  # Resolve the dependency closure, unpacking what is missing one tar pass per level.
  while ((${#pending[@]})); do
    local to_extract=()
    for m in "${pending[@]}"; do
      [[ -n ${path_of[$m]:-} ]] || die "module $m is not in $package"
      [[ -f $dir/modules/$m.ko ]] || to_extract+=("${path_of[$m]}")
    done
    if ((${#to_extract[@]})); then
      dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$dir/extract" "${to_extract[@]}" ||
        die "cannot unpack modules from $deb"
      for m in "${pending[@]}"; do
        local src="$dir/extract/${path_of[$m]}"
        [[ -f $dir/modules/$m.ko ]] && continue
        case "$src" in
          *.ko.xz) xz -dc "$src" >"$dir/modules/$m.ko" ;;
          *.ko.zst) zstd -qdc "$src" >"$dir/modules/$m.ko" ;;
          *.ko.gz) gzip -dc "$src" >"$dir/modules/$m.ko" ;;
          *) cp "$src" "$dir/modules/$m.ko" ;;
        esac
      done
    fi
    local next=()
    for m in "${pending[@]}"; do
      wanted[$m]=1
      local dep
      for dep in $(modinfo -F depends "$dir/modules/$m.ko" | tr ',' ' '); do
        dep="${dep//-/_}"
        [[ -n ${wanted[$dep]:-} ]] || next+=("$dep")
      done
    done
    pending=()
    for m in "${next[@]}"; do
      [[ -n ${wanted[$m]:-} || " ${pending[*]} " == *" $m "* ]] || pending+=("$m")
    done
  done

  # Depth-first order: a module after everything it depends on.
  visit() {
    local mod="$1" dep
    [[ -n ${seen[$mod]:-} ]] && return
    seen[$mod]=1
    for dep in $(modinfo -F depends "$dir/modules/$mod.ko" | tr ',' ' '); do visit "${dep//-/_}"; done
    order+=("$mod.ko")
  }
  for m in $(printf '%s\n' "${!wanted[@]}" | LC_ALL=C sort); do visit "$m"; done
  printf '%s\n' "${order[@]}" >"$dir/load-order"
  kernel_dir="$dir"
}

# Copies executables ("source:destination" pairs) into $root, with every shared library ldd
# lists for them (and the dynamic loader) at the same path. One ldd for all of them: forks
# are what costs on a loaded machine.
copied_libs=()
copy_with_libs() {
  local pair sources=() lib
  for pair in "$@"; do
    install -D -m 0755 "${pair%%:*}" "$root/${pair#*:}"
    sources+=("${pair%%:*}")
  done
  local listing
  listing="$(LC_ALL=C ldd "${sources[@]}" 2>&1)" || true
  if grep -q 'not found' <<<"$listing"; then
    die "executables need libraries this machine lacks: $(grep -e 'not found' -e '^/.*:$' <<<"$listing" | tr -s ' \t\n' ' ')"
  fi
  if grep -q -e 'No such file' -e 'not regular file' <<<"$listing"; then
    die "ldd failed: $listing"
  fi
  while read -r lib; do
    [[ -e $root$lib ]] && continue
    install -D -m 0755 "$(readlink -f "$lib")" "$root$lib"
    copied_libs+=("$lib")
  done < <(awk '/=> \// { print $3 } /^[ \t]+\/[^ ]+ \(/ { print $1 }' <<<"$listing" | sort -u)
}

kernel_package="$(resolve_kernel_package)"
kernel_deb="$(fetch_deb "$kernel_package")"
declare -A user_debs=()
for p in "${user_packages[@]}"; do user_debs[$p]="$(fetch_deb "$p")"; done
prepare_kernel "$kernel_package" "$kernel_deb"

# The image is a function of its inputs: when none changed, the last one is reused.
stamp="$( {
  echo "$kernel_package ${modules[*]}"
  for p in "${user_packages[@]}"; do echo "${user_debs[$p]##*/}"; done
  sha256sum "$0" "$here/guest/init" "$here/guest/step-lib.sh" "${bins[@]}" "${files[@]}" \
    $( [[ -n $steps_dir ]] && ls "$steps_dir"/*.sh 2>/dev/null ) | cut -d' ' -f1
  for f in "${bins[@]}" "${files[@]}"; do echo "${f##*/}"; done
  [[ -n $steps_dir ]] && ls "$steps_dir"
} | sha256sum | cut -d' ' -f1 )"
if [[ -f $out_dir/initramfs.cpio.gz && -f $out_dir/kernel && -f $out_dir/inputs.sha256 &&
      $(cat "$out_dir/inputs.sha256") == "$stamp" ]]; then
  log "guest unchanged, reusing $out_dir/initramfs.cpio.gz"
  exit 0
fi
rm -f "$out_dir/inputs.sha256"

work="$out_dir/work"
root="$work/root"
rm -rf "$work"
mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,dev,proc,sys,tmp,etc,system/bin,system/files,system/steps}
unpacked="$work/unpacked"
for p in "${user_packages[@]}"; do
  mkdir -p "$unpacked/$p"
  dpkg-deb -x "${user_debs[$p]}" "$unpacked/$p" || die "cannot unpack ${user_debs[$p]}"
done

# busybox is static; init links its applets (busybox --install -s skips names that exist, so
# iproute2's ip stays: busybox's ip cannot be relied on for CAN).
install -m 0755 "$unpacked/busybox-static/bin/busybox" "$root/bin/busybox"
executables=("$unpacked/iproute2/bin/ip:/bin/ip")
for tool in "$unpacked/can-utils/usr/bin/"*; do executables+=("$tool:/usr/bin/${tool##*/}"); done
for f in "${bins[@]}"; do executables+=("$f:/system/bin/${f##*/}"); done
copy_with_libs "${executables[@]}"

mkdir -p "$root/lib/modules"
while read -r ko; do
  install -m 0644 "$kernel_dir/modules/$ko" "$root/lib/modules/$ko"
done <"$kernel_dir/load-order"
cp "$kernel_dir/load-order" "$root/lib/modules/load-order"

for f in "${files[@]}"; do install -m 0644 "$f" "$root/system/files/${f##*/}"; done
if [[ -n $steps_dir ]]; then
  for s in "$steps_dir"/*.sh; do
    [[ -e $s ]] || continue
    install -m 0755 "$s" "$root/system/steps/${s##*/}"
  done
fi
install -m 0755 "$here/guest/init" "$root/init"
install -m 0644 "$here/guest/step-lib.sh" "$root/system/step-lib.sh"
# The kernel opens /dev/console for init before devtmpfs is mounted; without the node init
# starts with no stdio (the init script recovers, but early messages would be lost).
mknod -m 600 "$root/dev/console" c 5 1 2>/dev/null || log "cannot mknod /dev/console (not root); init reopens it"

(cd "$root" && find . | LC_ALL=C sort | cpio -o -H newc -R 0:0 --quiet) | gzip -1 >"$out_dir/initramfs.cpio.gz.new"
mv "$out_dir/initramfs.cpio.gz.new" "$out_dir/initramfs.cpio.gz"
ln -f "$kernel_dir/kernel" "$out_dir/kernel" 2>/dev/null || cp "$kernel_dir/kernel" "$out_dir/kernel"

{
  echo "kernel_package=$kernel_package"
  echo "kernel_release=$kernel_release"
  echo "kernel_format=$(cat "$kernel_dir/kernel-format")"
  for p in "${user_packages[@]}"; do echo "package=${user_debs[$p]##*/}"; done
  echo "modules=$(tr '\n' ' ' <"$kernel_dir/load-order")"
  for f in "${bins[@]}"; do echo "bin=$f"; done
  for f in "${files[@]}"; do echo "file=$f"; done
  echo "steps=$(cd "$root/system/steps" && ls | tr '\n' ' ')"
  echo "libraries=${copied_libs[*]}"
  echo "initramfs_bytes=$(stat -c %s "$out_dir/initramfs.cpio.gz")"
} >"$out_dir/manifest.txt"
rm -rf "$work"
echo "$stamp" >"$out_dir/inputs.sha256"
log "guest ready: $out_dir/kernel ($(cat "$kernel_dir/kernel-format")) $out_dir/initramfs.cpio.gz ($(stat -c %s "$out_dir/initramfs.cpio.gz") bytes)"
