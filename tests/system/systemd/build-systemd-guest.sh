#!/usr/bin/env bash
# Builds the systemd guest: the harness's Debian kernel and CAN modules (tests/system/
# build-guest.sh, its cache), a Debian 12 minbase root filesystem with systemd as PID 1
# (build-rootfs.sh, cached), and on top of it the Debian package of the build tree
# (scripts/package-deb.sh) installed with dpkg -i, the test's own units, steps and files. The result is one initramfs: the
# cached base as a cpio archive followed by a small cpio archive of this run's files (the
# kernel unpacks concatenated archives in order), booted with /init -> /sbin/init (systemd).
#
#   build-systemd-guest.sh --out-dir DIR --build-dir BUILD --steps DIR
#       [--guest-cache DIR] [--rootfs-cache DIR] [--file FILE]... [--dropin FILE] [--deb-dir DIR]
#
# --deb-dir: where scripts/package-deb.sh wrote BUILD's packages already (CTest's package.build
# fixture, whose packages package.deb checks too): its rimud_*.deb is installed, BUILD is not
# packaged a second time.
# --dropin installs FILE as a drop-in for rimud.service (/etc/systemd/system/rimud.service.d/),
# to try the checks against a changed unit (docs/system-test.md shows one).
# Writes DIR/kernel, DIR/initramfs.cpio and DIR/manifest.txt.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
out_dir=""; build_dir=""; steps_dir=""; guest_cache=""; rootfs_cache=""
files=()
dropin=""
prebuilt_dir=""

die() { echo "build-systemd-guest: error: $*" >&2; exit 1; }
usage="usage: build-systemd-guest.sh --out-dir DIR --build-dir BUILD --steps DIR [--guest-cache DIR] [--rootfs-cache DIR] [--file FILE]... [--dropin FILE] [--deb-dir DIR]"
log() { echo "build-systemd-guest: $*" >&2; }

while (($#)); do
  case "$1" in
    --out-dir) out_dir="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --steps) steps_dir="$2"; shift 2 ;;
    --guest-cache) guest_cache="$2"; shift 2 ;;
    --rootfs-cache) rootfs_cache="$2"; shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    --dropin) dropin="$2"; shift 2 ;;
    --deb-dir) prebuilt_dir="$2"; shift 2 ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
missing=()
[[ -n $out_dir ]] || missing+=(--out-dir)
[[ -n $build_dir ]] || missing+=(--build-dir)
[[ -n $steps_dir ]] || missing+=(--steps)
((${#missing[@]} == 0)) || die "missing ${missing[*]}"$'\n'"$usage"
[[ -f $build_dir/cmake_install.cmake ]] || die "$build_dir is not a configured build tree (no cmake_install.cmake)"
[[ -d $steps_dir ]] || die "no such steps directory: $steps_dir"
for f in "${files[@]}" ${dropin:+"$dropin"}; do [[ -f $f ]] || die "no such file: $f"; done
for tool in cmake cpio depmod systemctl gzip dpkg-deb chroot; do
  command -v "$tool" >/dev/null || die "'$tool' is not installed (run scripts/install-deps.sh)"
done
mkdir -p "$out_dir"
out_dir="$(cd "$out_dir" && pwd)"
[[ -n $guest_cache ]] || guest_cache="$out_dir/../guest-cache"
[[ -n $rootfs_cache ]] || rootfs_cache="$out_dir/../rootfs-cache"
timing="$out_dir/timing.txt"
: >"$timing"
stage_started=$(date +%s.%N)
stage_done() {
  local now; now=$(date +%s.%N)
  awk -v a="$stage_started" -v b="$now" -v s="$1" 'BEGIN { printf "%s %.1f\n", s, b - a }' >>"$timing"
  stage_started=$now
}

# 1. Kernel and modules: the busybox harness's builder, which downloads and caches them. Its
# initramfs is not booted here; the modules are taken out of it.
kernel_guest="$out_dir/kernel-guest"
# An empty steps directory: build-guest.sh requires --steps.
mkdir -p "$out_dir/kernel-guest-steps"
bash "$here/../build-guest.sh" --out-dir "$kernel_guest" --cache-dir "$guest_cache" --steps "$out_dir/kernel-guest-steps" \
  >"$out_dir/build-guest.log" 2>&1 ||
  { tail -n 20 "$out_dir/build-guest.log" >&2; die "tests/system/build-guest.sh failed (log: $out_dir/build-guest.log)"; }
kernel_release="$(sed -n 's/^kernel_release=//p' "$kernel_guest/manifest.txt")"
[[ -n $kernel_release ]] || die "no kernel_release in $kernel_guest/manifest.txt"
stage_done kernel

# 2. The Debian package of this build tree, as scripts/package-deb.sh makes it from a built
# tree (nothing is compiled again): rimud's alone, the guest has no Python. Made once per
# CI run when given (--deb-dir).
if [[ -n $prebuilt_dir ]]; then
  debs=("$prebuilt_dir"/rimud_*.deb)
  ((${#debs[@]} == 1)) && [[ -f ${debs[0]} ]] || die "no single rimud_*.deb in $prebuilt_dir (--deb-dir)"
  deb="${debs[0]}"
  # A package older than a binary of the tree would test what was built before.
  for binary in "$build_dir"/daemon/rimud "$build_dir"/tools/rimuctl/rimuctl; do
    [[ ! $binary -nt $deb ]] || die "$deb is older than $binary: package the tree again (ctest -R '^package\\.' or scripts/package-deb.sh)"
  done
else
  deb_dir="$out_dir/deb"
  bash "$here/../../../scripts/package-deb.sh" --arch-only "$build_dir" "$deb_dir" >"$out_dir/package-deb.log" 2>&1 ||
    { tail -n 20 "$out_dir/package-deb.log" >&2; die "scripts/package-deb.sh $build_dir failed (log: $out_dir/package-deb.log)"; }
  debs=("$deb_dir"/rimud_*.deb)
  ((${#debs[@]} == 1)) && [[ -f ${debs[0]} ]] || die "scripts/package-deb.sh wrote no single rimud_*.deb in $deb_dir"
  deb="${debs[0]}"
fi
unpacked="$out_dir/deb-contents"
rm -rf "$unpacked"
dpkg-deb -x "$deb" "$unpacked"
stage_done package

# 3. The base root filesystem, with the packages holding the libraries of the binaries just
# packaged.
rootfs="$(bash "$here/build-rootfs.sh" --cache-dir "$rootfs_cache" --for-binary "$unpacked/usr/bin/rimud" \
  --for-binary "$unpacked/usr/bin/rimuctl")" || die "build-rootfs.sh failed"
# The base as an archive, made once per cache entry.
if [[ ! -f $rootfs/base.cpio ]]; then
  (cd "$rootfs/root" && find . -mindepth 1 | LC_ALL=C sort | cpio -o -H newc --quiet) >"$rootfs/base.cpio.$$"
  mv "$rootfs/base.cpio.$$" "$rootfs/base.cpio"
fi
stage_done rootfs

# The package installed as on any Debian machine: dpkg -i in a copy of the base, its
# maintainer scripts making the user rimud (systemd-sysusers) and enabling rimud.service
# (deb-systemd-helper; nothing is started in a chroot). The copy is hard links to the cached
# base, which dpkg never writes through: it replaces files by rename. Its logs, which it
# appends to, are real copies.
installed_root="$out_dir/installed-root"
rm -rf "$installed_root"
cp -al "$rootfs/root" "$installed_root"
rm -rf "$installed_root/var/log"
cp -a "$rootfs/root/var/log" "$installed_root/var/log"
base_status="$(sha256sum <"$rootfs/root/var/lib/dpkg/status")"
cp "$deb" "$installed_root/tmp/"
chroot "$installed_root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin dpkg -i "/tmp/${deb##*/}" \
  >"$out_dir/dpkg-install.log" 2>&1 ||
  { tail -n 20 "$out_dir/dpkg-install.log" >&2; die "dpkg -i ${deb##*/} in the guest's root failed (log: $out_dir/dpkg-install.log)"; }
rm "$installed_root/tmp/${deb##*/}"
[[ $(sha256sum <"$rootfs/root/var/lib/dpkg/status") == "$base_status" ]] ||
  die "dpkg wrote through to the cached base $rootfs (delete it)"
# This run's files, in a staging tree laid over the base: what dpkg and the maintainer scripts
# made or replaced (an entry that is no hard link of the base's has one link), the
# directories the base lacks, and the directories above them with their own modes. Only
# below usr/, etc/ and var/ (the base's /bin, /lib and /sbin are merged-/usr symbolic links,
# and an archive entry that made them directories would replace the links; dpkg wrote
# through them).
stage="$out_dir/stage"
rm -rf "$stage"
mkdir -p "$stage"
(
  cd "$installed_root"
  {
    find . -mindepth 1 ! -type d -links 1 -printf '%P\n'
    find . -mindepth 1 -type d -printf '%P\n' | while IFS= read -r d; do [[ -d $rootfs/root/$d ]] || echo "$d"; done
  } | awk -F/ '{ p = $1; print p; for (i = 2; i <= NF; i++) { p = p "/" $i; print p } }' | LC_ALL=C sort -u |
    cpio -pdm --quiet "$stage"
)
rm -rf "$installed_root"
for path in usr/bin/rimud usr/bin/rimuctl usr/lib/systemd/system/rimud.service usr/lib/systemd/system/rimud.socket \
            usr/lib/systemd/system/rimud-can@.service usr/lib/sysusers.d/rimud.conf etc/rimud/rimud.toml \
            etc/systemd/system/multi-user.target.wants/rimud.service; do
  [[ -e $stage/$path || -L $stage/$path ]] || die "installing ${deb##*/} did not give /$path"
done
grep -q '^rimud:' "$stage/etc/passwd" || die "installing ${deb##*/} did not make the user rimud"
# The installed unit must start the installed binary with the installed configuration.
exec_start="$(sed -n 's/^ExecStart=//p' "$stage/usr/lib/systemd/system/rimud.service")"
read -r exec_binary _ exec_config _ <<<"$exec_start"
[[ -x $stage$exec_binary ]] || die "rimud.service ExecStart=$exec_start: $exec_binary is not installed"
[[ -f $stage$exec_config ]] || die "rimud.service ExecStart=$exec_start: $exec_config is not installed"
stage_done install

# 4. The rest of this run's files.

# The site's configuration, as an administrator would edit the installed example: the nodes
# are on vcan0 and the recorder is on.
sed -i -e 's/^interface = "can0"/interface = "vcan0"/' \
       -e '/^\[recorder\]/,/^\[/ s/^# enabled = false/enabled = true/' "$stage$exec_config"
grep -q '^interface = "vcan0"' "$stage$exec_config" || die "$exec_config has no 'interface = \"can0\"' line to point at vcan0"
awk '/^\[recorder\]/ { r = 1; next } /^\[/ { r = 0 } r && /^enabled = true/ { found = 1 } END { exit !found }' \
  "$stage$exec_config" || die "$exec_config has no '# enabled = false' line under [recorder] to turn on"

# The test's units: the CAN interface as a vcan, and the steps' runner.
install -D -m 0644 "$here/guest/rimud-vcan@.service" "$stage/etc/systemd/system/rimud-vcan@.service"
install -D -m 0644 "$here/guest/rimud-system-test.service" "$stage/etc/systemd/system/rimud-system-test.service"
install -D -m 0644 "$here/guest/50-rimud-system-test.conf" "$stage/etc/sysctl.d/50-rimud-system-test.conf"
install -D -m 0755 "$here/guest/run-steps.sh" "$stage/usr/lib/rimud-system-test/run-steps.sh"
install -D -m 0644 "$here/guest/step-lib.sh" "$stage/usr/lib/rimud-system-test/step-lib.sh"
for s in "$steps_dir"/*.sh; do
  [[ -e $s ]] || continue
  install -D -m 0755 "$s" "$stage/usr/lib/rimud-system-test/steps/${s##*/}"
done
for f in "${files[@]}"; do install -D -m 0644 "$f" "$stage/usr/lib/rimud-system-test/files/${f##*/}"; done
[[ -z $dropin ]] || install -D -m 0644 "$dropin" "$stage/etc/systemd/system/rimud.service.d/${dropin##*/}"
# Quieter, faster boot: no login prompts on the console the results come back on, no timers.
# (Masks are links to /dev/null in /etc, exactly what `systemctl mask` makes.)
mkdir -p "$stage/etc/systemd/system"
for unit in getty.target apt-daily.timer apt-daily-upgrade.timer dpkg-db-backup.timer e2scrub_all.timer \
            fstrim.timer systemd-tmpfiles-clean.timer; do
  ln -sf /dev/null "$stage/etc/systemd/system/$unit"
done
# Enabled as an installation would: the interface unit is RequiredBy=rimud.service.
systemctl --root="$stage" --quiet enable rimud.service rimud-vcan@vcan0.service rimud-system-test.service \
  >"$out_dir/enable.log" 2>&1 || { cat "$out_dir/enable.log" >&2; die "systemctl --root enable failed"; }
[[ -L $stage/etc/systemd/system/rimud.service.requires/rimud-vcan@vcan0.service ]] ||
  die "enabling rimud-vcan@vcan0.service did not make rimud.service require it"

# Kernel modules at their usual place, with modules.dep and the aliases the kernel's autoload
# asks modprobe for (net-pf-29 for AF_CAN, can-proto-1 for CAN_RAW, rtnl-link-vcan).
moddir="$stage/usr/lib/modules/$kernel_release/extra"
mkdir -p "$moddir"
(cd "$moddir" && gzip -dc "$kernel_guest/initramfs.cpio.gz" | cpio -id --quiet --no-absolute-filenames 'lib/modules/*.ko')
mv "$moddir"/lib/modules/*.ko "$moddir"/
rm -rf "$moddir/lib"
ls "$moddir"/*.ko >/dev/null 2>&1 || die "no kernel modules in $kernel_guest/initramfs.cpio.gz"
depmod -b "$stage/usr" "$kernel_release" 2>"$out_dir/depmod.log" || { cat "$out_dir/depmod.log" >&2; die "depmod failed"; }
# systemd as init: the harness's runner boots with rdinit=/init.
ln -s /sbin/init "$stage/init"

for top in bin sbin lib lib32 lib64 libx32; do
  [[ ! -e $stage/$top || -L $stage/$top ]] || die "the staging tree has a /$top directory; it would replace the base's /$top link"
done
(cd "$stage" && find . -mindepth 1 | LC_ALL=C sort | cpio -o -H newc -R 0:0 --quiet) >"$out_dir/payload.cpio"
cat "$rootfs/base.cpio" "$out_dir/payload.cpio" >"$out_dir/initramfs.cpio.new"
mv "$out_dir/initramfs.cpio.new" "$out_dir/initramfs.cpio"
ln -f "$kernel_guest/kernel" "$out_dir/kernel" 2>/dev/null || cp "$kernel_guest/kernel" "$out_dir/kernel"
stage_done image

{
  echo "kernel_release=$kernel_release"
  echo "rootfs=$rootfs"
  echo "rootfs_packages=$(wc -l <"$rootfs/packages.txt")"
  echo "rootfs_bootstrap_seconds=$(cat "$rootfs/bootstrap-seconds")"
  echo "installed=$(cd "$stage" && find usr/bin usr/lib/systemd usr/lib/sysusers.d etc/rimud -type f | LC_ALL=C sort | tr '\n' ' ')"
  echo "exec_start=$exec_start"
  echo "modules=$(cd "$moddir" && ls | tr '\n' ' ')"
  echo "steps=$(cd "$steps_dir" && ls | tr '\n' ' ')"
  for f in "${files[@]}"; do echo "file=$f"; done
  [[ -z $dropin ]] || echo "dropin=$dropin"
  echo "initramfs_bytes=$(stat -c %s "$out_dir/initramfs.cpio") (base $(stat -c %s "$rootfs/base.cpio"), this run $(stat -c %s "$out_dir/payload.cpio"))"
  sed 's/^/seconds_/; s/ /=/' "$timing"
} >"$out_dir/manifest.txt"
log "guest ready: $out_dir/kernel $out_dir/initramfs.cpio ($(stat -c %s "$out_dir/initramfs.cpio") bytes)"
