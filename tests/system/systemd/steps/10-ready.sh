#!/bin/bash
# Check 1: the installation works under systemd. sysusers made the rimud user at boot from
# the installed sysusers.d file; rimud-vcan@vcan0.service made vcan0, which the enabled
# rimud.service requires; rimud.service (Type=notify) is active only once rimud said READY=1:
# at that moment its socket already answers, and systemctl status shows the STATUS= it sent.
. "$SYSTEM_STEP_LIB"

passwd_line="$(getent passwd rimud)"
expect sysusers_user "rimud:x:$(id -u rimud 2>/dev/null):$(id -g rimud 2>/dev/null):rimud IMU health daemon:/var/lib/rimud:/usr/sbin/nologin" \
  "$passwd_line" "getent passwd rimud"
check sysusers_system_uid "uid $(id -u rimud 2>/dev/null) is a system uid" -- [ "$(id -u rimud 2>/dev/null || echo 65535)" -lt 1000 ]
expect installed_exec_start "/usr/bin/rimud --config /etc/rimud/rimud.toml" \
  "$(prop rimud.service ExecStart | sed -n 's/.*argv\[\]=\([^;]*\) ;.*/\1/p' | sed 's/ *$//')" "ExecStart of the installed unit"
expect requires_vcan "rimud-vcan@vcan0.service" "$(prop rimud.service Requires | tr ' ' '\n' | grep -x 'rimud-vcan@vcan0.service')" \
  "rimud.service Requires= (from enabling rimud-vcan@vcan0)"
expect vcan_unit_active active "$(systemctl is-active rimud-vcan@vcan0.service)" "rimud-vcan@vcan0.service"
expect vcan0_is_vcan vcan "$(ip -d -o link show vcan0 2>&1 | grep -o 'vcan ' | head -n 1 | tr -d ' ')" "ip -d link show vcan0"
expect vcan0_up UP "$(ip -o link show vcan0 2>&1 | grep -o '<[^>]*>' | tr '<,>' '   ' | tr ' ' '\n' | grep -x UP)" "vcan0 flags"
expect type_notify notify "$(prop rimud.service Type)" "rimud.service Type="
expect started_at_boot active "$(systemctl is-active rimud.service)" "rimud.service after boot"

# A fresh start, watched: the states systemctl reports until it is active, and whether the
# health socket answers the instant it is.
systemctl stop rimud.service
expect stopped inactive "$(systemctl is-active rimud.service)" "after systemctl stop"
started=$(now_s)
systemctl start --no-block rimud.service
states=""; state=""; answered="no"
for _ in $(seq 1 600); do
  state="$(systemctl is-active rimud.service)"
  [ "${states##* }" = "$state" ] || states="$states $state"
  if [ "$state" = active ]; then
    rimuctl --timeout 5 health --json >first-answer.json 2>first-answer.err && answered="yes"
    break
  fi
  case "$state" in failed|inactive) [ "$states" != " inactive" ] && break ;; esac
  sleep 0.05
done
expect active_after_start active "$state" "is-active $(elapsed_since "$started") s after start (states seen:$states)"
expect socket_answers_when_active yes "$answered" \
  "rimuctl health the moment rimud.service became active ($(head -c 120 first-answer.err 2>/dev/null))"
expect answer_is_health HEALTH "$(jq -r .class first-answer.json 2>/dev/null)" "class of the first answer"
pid="$(rimud_pid)"
expect runs_as_rimud rimud "$(stat -c %U "/proc/$pid" 2>&1)" "owner of rimud's process $pid"
expect status_text "reading 1 source(s), 7 nodes at 100 Hz" "$(prop rimud.service StatusText)" "StatusText (READY=1 came with it)"
systemctl status --no-pager rimud.service >status.txt 2>&1
expect status_line_shown 'Status: "reading 1 source(s), 7 nodes at 100 Hz"' \
  "$(grep -o 'Status: ".*"' status.txt)" "systemctl status rimud"
# Type=notify: the unit became active when READY=1 arrived, after the process had started.
main_start="$(prop rimud.service ExecMainStartTimestampMonotonic)"
active_enter="$(prop rimud.service ActiveEnterTimestampMonotonic)"
check ready_after_exec "active $((active_enter - main_start)) us after the main process started (READY=1 is sent once the source and socket are open)" \
  -- [ "$active_enter" -gt "$main_start" ]
sed 's/^/status| /' status.txt | head -n 12
