#!/usr/bin/env bash
# Checks the units in systemd/ with systemd's own tools (systemd 252, offline: no running
# systemd is needed).
#   check_units.sh verify   UNIT_DIR RIMUD_BINARY   systemd-analyze verify on every unit
#   check_units.sh exposure UNIT_DIR MAX            systemd-analyze security exposure <= MAX
#   check_units.sh sysusers UNIT_DIR                systemd-sysusers creates user and group rimud
set -euo pipefail
mode=$1 units=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v systemd-analyze >/dev/null || { echo "systemd-analyze not installed"; exit 1; }

case $mode in
verify)
  rimud=$3
  [[ -x $rimud ]] || { echo "rimud binary $rimud is not built"; exit 1; }
  # A copy of each unit with ExecStart= pointing at the built binary: verify insists that
  # the command exists and is executable.
  for f in "$units"/rimud.service "$units"/rimud.socket "$units"/rimud-can@.service; do
    sed "s|/usr/bin/rimud|$rimud|g" "$f" >"$work/$(basename "$f")"
  done
  # The unit path makes Requires=rimud-can@can0.service resolve to the copy above.
  output=$(cd "$work" && SYSTEMD_UNIT_PATH="$work:" systemd-analyze verify \
             rimud.service rimud.socket rimud-can@can0.service 2>&1) || status=$?
  echo "$output"
  if [[ ${status:-0} -ne 0 ]]; then echo "systemd-analyze verify failed (status $status)"; exit 1; fi
  # verify also exits 0 on some warnings; none are acceptable for our units.
  if grep -E "rimud(\.service|\.socket|-can@)" <<<"$output"; then echo "warnings about our units"; exit 1; fi
  echo "verify: all units clean"
  ;;
exposure)
  max=$3
  output=$(systemd-analyze security --offline=yes "$units/rimud.service" 2>&1)
  level=$(sed -n 's/.*Overall exposure level for rimud.service: \([0-9.]*\).*/\1/p' <<<"$output")
  [[ -n $level ]] || { echo "$output"; echo "no exposure level in the output"; exit 1; }
  echo "$output" | grep -E "^✗" || true
  echo "exposure of rimud.service: $level (limit $max)"
  awk -v l="$level" -v m="$max" 'BEGIN { exit !(l <= m) }' || { echo "exposure $level is above $max"; exit 1; }
  # systemd's own threshold agrees (it counts tenths).
  threshold=$(awk -v m="$max" 'BEGIN { printf "%d", m * 10 }')
  systemd-analyze security --offline=yes --threshold="$threshold" "$units/rimud.service" >/dev/null
  ;;
sysusers)
  mkdir -p "$work/etc"
  systemd-sysusers --root="$work" "$units/rimud.sysusers"
  grep -E '^rimud:x:[0-9]+:[0-9]+:rimud IMU health daemon:/var/lib/rimud:/usr/sbin/nologin$' "$work/etc/passwd"
  uid=$(awk -F: '$1=="rimud"{print $3}' "$work/etc/passwd")
  gid=$(awk -F: '$1=="rimud"{print $4}' "$work/etc/passwd")
  grep -E "^rimud:x:$gid:" "$work/etc/group"
  (( uid < 1000 )) || { echo "uid $uid is not a system uid"; exit 1; }
  echo "sysusers: user rimud uid $uid, group rimud gid $gid"
  ;;
*)
  echo "unknown mode $mode"; exit 2 ;;
esac
