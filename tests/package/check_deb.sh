#!/usr/bin/env bash
# scripts/package-deb.sh on this build tree, then the packages it wrote, read with dpkg-deb
# and lintian as an archive would: every program, unit, man page and completion in place,
# the configuration a conffile, the units and the sysusers entry wired by debhelper's
# maintainer scripts, no lintian error; debian/control's Build-Depends cover
# scripts/install-deps.sh's build list.
#
#   check_deb.sh REPO BUILD_DIR OUT_DIR [--prebuilt]
#
# --prebuilt: OUT_DIR holds the packages already (CTest's package.build fixture, which makes
# them once for this entry and the systemd guest); without it they are made here first.
set -euo pipefail
repo=$1 build_dir=$2 out_dir=$3 prebuilt=${4:-}
fail=0
problem() { echo "check_deb: $*" >&2; fail=1; }

[[ $prebuilt == --prebuilt ]] || bash "$repo/scripts/package-deb.sh" "$build_dir" "$out_dir"
version="$(dpkg-parsechangelog -l "$repo/debian/changelog" -S Version)"
arch="$(dpkg-architecture -qDEB_HOST_ARCH)"
rimud="$out_dir/rimud_${version}_${arch}.deb"
python="$out_dir/python3-rimu_${version}_all.deb"

contents="$(dpkg-deb -c "$rimud" | awk '{ print $6 }' | sed 's|^\./|/|')"
for path in /usr/bin/rimud /usr/bin/rimuctl /usr/bin/rimu-sim /usr/bin/rimu-mc /usr/bin/rimu-align /usr/bin/rimu-cal \
            /lib/systemd/system/rimud.service /lib/systemd/system/rimud.socket /lib/systemd/system/rimud-can@.service \
            /usr/lib/sysusers.d/rimud.conf /etc/rimud/rimud.toml \
            /usr/share/man/man8/rimud.8.gz /usr/share/man/man5/rimud.toml.5.gz \
            /usr/share/man/man1/rimuctl.1.gz /usr/share/man/man1/rimu-sim.1.gz /usr/share/man/man1/rimu-mc.1.gz \
            /usr/share/man/man1/rimu-align.1.gz /usr/share/man/man1/rimu-cal.1.gz \
            /usr/share/bash-completion/completions/rimud /usr/share/bash-completion/completions/rimuctl \
            /usr/share/bash-completion/completions/rimu-sim /usr/share/bash-completion/completions/rimu-mc \
            /usr/share/bash-completion/completions/rimu-align /usr/share/bash-completion/completions/rimu-cal \
            /usr/share/doc/rimud/copyright /usr/share/doc/rimud/protocol.md.gz; do
  grep -qxF "$path" <<<"$contents" || problem "$rimud has no $path"
done
# The units start what the package installs.
grep -q '^ExecStart=/usr/bin/rimud --config /etc/rimud/rimud.toml$' \
  <(dpkg-deb --fsys-tarfile "$rimud" | tar -xOf - ./lib/systemd/system/rimud.service) ||
  problem "rimud.service in $rimud does not start /usr/bin/rimud --config /etc/rimud/rimud.toml"

control="$(mktemp -d)"
trap 'rm -rf "$control"' EXIT
dpkg-deb -e "$rimud" "$control"
grep -qxF /etc/rimud/rimud.toml "$control/conffiles" || problem "/etc/rimud/rimud.toml is not a conffile"
grep -q 'systemd-sysusers .*rimud.conf' "$control/postinst" || problem "postinst does not run systemd-sysusers rimud.conf"
grep -q "deb-systemd-helper .*enable 'rimud.service'" "$control/postinst" || problem "postinst does not enable rimud.service"
# --no-enable's form: the socket is enabled again on upgrades only if the admin enabled it.
grep -q "deb-systemd-helper debian-installed 'rimud.socket'" "$control/postinst" ||
  problem "postinst enables rimud.socket on installation (it is optional: not enabled)"
! grep -q "deb-systemd-invoke .*start 'rimud.service'" "$control/postinst" || problem "postinst starts rimud.service (the configuration is to be edited first)"
depends="$(dpkg-deb -f "$rimud" Depends)"
for lib in libc6 libstdc++6 libsystemd0 libserialport0; do
  grep -q "\b$lib\b" <<<"$depends" || problem "rimud's Depends has no $lib: $depends"
done

python_contents="$(dpkg-deb -c "$python" | awk '{ print $6 }')"
grep -q '^\./usr/lib/python3/dist-packages/rimu/__init__\.py$' <<<"$python_contents" ||
  problem "$python has no /usr/lib/python3/dist-packages/rimu/__init__.py"
grep -q 'python3' <<<"$(dpkg-deb -f "$python" Depends)" || problem "python3-rimu does not depend on python3"

# What install-deps.sh installs to build rimud is what the package says it needs to build.
build_depends="$(sed -n '/^Build-Depends:/,/^[A-Z]/p' "$repo/debian/control" | sed 's/([^)]*)//g' | tr ',\n' '  ')"
# shellcheck disable=SC2016
for pkg in $(sed -n '/^build_packages=(/,/^)/p' "$repo/scripts/install-deps.sh" | sed '1d;$d'); do
  case $pkg in build-essential | git) continue ;; esac  # implied by Debian builds / not used by one
  grep -qw -- "$pkg" <<<"$build_depends" || problem "install-deps.sh builds with $pkg; debian/control's Build-Depends lacks it"
done

lintian_log="$out_dir/lintian.txt"
lintian --tag-display-limit 0 "$rimud" "$python" >"$lintian_log" 2>&1 || true
if grep -q '^E: ' "$lintian_log"; then
  problem "lintian errors:"$'\n'"$(grep '^E: ' "$lintian_log")"
fi
echo "check_deb: lintian: $(grep -c '^E: ' "$lintian_log") errors, $(grep -c '^W: ' "$lintian_log") warnings ($lintian_log)"
grep '^W: ' "$lintian_log" || true
exit $fail
