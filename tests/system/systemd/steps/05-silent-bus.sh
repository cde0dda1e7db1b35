#!/bin/bash
# The watchdog's control on a silent bus (check 2 has the rest): rimud.service was started at
# boot and vcan0 has carried no frame since. Nodes that are not powered yet are no stall, so
# rimud must outlive WatchdogSec (10 s) + 4 s without systemd restarting it.
. "$SYSTEM_STEP_LIB"
watchdog_s=10

expect active_at_boot active "$(systemctl is-active rimud.service)" "rimud.service started at boot"
pid="$(rimud_pid)"
since_us="$(prop rimud.service ExecMainStartTimestampMonotonic)"
up_us() { awk '{ printf "%d", $1 * 1000000 }' /proc/uptime; }
old_enough() { [ $(( $(up_us) - since_us )) -ge $(( (watchdog_s + 4) * 1000000 )) ]; }
wait_for 60 old_enough
age_s=$(( ($(up_us) - since_us) / 1000000 ))
expect idle_not_restarted "$pid 0 active" "$(rimud_pid) $(prop rimud.service NRestarts) $(systemctl is-active rimud.service)" \
  "MainPID, NRestarts and state after ${age_s} s without a frame on vcan0"
expect idle_no_frames 0 "$(awk '$1 == "vcan0:" { print $3 }' /proc/net/dev)" "packets received on vcan0 meanwhile"
