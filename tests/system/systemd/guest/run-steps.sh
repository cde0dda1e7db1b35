#!/bin/bash
# Runs the systemd guest's steps (steps/*.sh next to this file) in name order, each with a
# timeout in a fresh working directory, and speaks the console protocol of the busybox
# guest's init (tests/system/guest/init), so that tests/system/run-guest.py tallies both:
#   RESULT <name> PASS|FAIL <detail>, STEP-BEGIN <step>, STEP-END <step> rc=<n>, GUEST-DONE
# Started by rimud-system-test.service once the system is up; the unit powers off after.
# Kernel command line switches: rimud.step_timeout=<s>, rimud.corrupt_expected=1.
here=/usr/lib/rimud-system-test
step_timeout_s=120
export RIMUD_CORRUPT_EXPECTED=0
for arg in $(cat /proc/cmdline); do
  case "$arg" in
    rimud.step_timeout=*) step_timeout_s="${arg#*=}" ;;
    rimud.corrupt_expected=*) RIMUD_CORRUPT_EXPECTED="${arg#*=}" ;;
  esac
done
export SYSTEM_FILES=$here/files SYSTEM_STEP_LIB=$here/step-lib.sh VCAN=vcan0
# Files one step leaves for a later one.
export SHARED_DIR=/run/rimud-system-test
mkdir -p "$SHARED_DIR"

read -r uptime_s _ </proc/uptime
echo "GUEST-BEGIN kernel=$(uname -r) init=$(cat /proc/1/comm) $(systemctl --version | head -n 1) uptime_s=$uptime_s step_timeout_s=$step_timeout_s corrupt_expected=$RIMUD_CORRUPT_EXPECTED"
if [ "$(cat /proc/1/comm)" = systemd ]; then
  echo "RESULT setup:systemd_is_pid1 PASS $(systemctl --version | head -n 1), up ${uptime_s} s when the steps began"
else
  echo "RESULT setup:systemd_is_pid1 FAIL PID 1 is $(cat /proc/1/comm)"
fi
failed_units="$(systemctl list-units --failed --plain --no-legend --no-pager | awk '{ print $1 }' | tr '\n' ' ')"
if [ -z "$failed_units" ]; then
  echo "RESULT setup:no_failed_units PASS systemctl --failed lists none"
else
  echo "RESULT setup:no_failed_units FAIL failed units: $failed_units"
  for u in $failed_units; do systemctl status --no-pager -n 10 "$u" 2>&1 | sed 's/^/status| /'; done
fi

for step in "$here"/steps/*.sh; do
  [ -e "$step" ] || continue
  name="$(basename "$step" .sh)"
  export STEP_NAME="$name" STEP_DIR="/run/rimud-system-test/steps/$name"
  mkdir -p "$STEP_DIR"
  echo "STEP-BEGIN $name"
  since="$(date '+%Y-%m-%d %H:%M:%S')"
  (cd "$STEP_DIR" && exec timeout -s KILL "$step_timeout_s" bash "$step")
  rc=$?
  [ "$rc" = 137 ] && echo "step $name killed after ${step_timeout_s} s"
  if [ "$rc" != 0 ]; then
    # What systemd and rimud said during the step: the first place to look.
    journalctl --no-pager -o short-monotonic --since "$since" \
      -u rimud.service -u rimud.socket -u rimud-vcan@vcan0.service 2>&1 | tail -n 40 | sed 's/^/journal| /'
  fi
  echo "STEP-END $name rc=$rc"
done
echo "GUEST-DONE"
