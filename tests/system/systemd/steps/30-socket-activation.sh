#!/bin/bash
# Check 3: socket activation. With rimud.service stopped and rimud.socket enabled, systemd
# holds /run/rimud/rimud.sock; a client connecting to it (rimuctl health) starts rimud, which
# adopts that socket (sd_listen_fds) and answers. An operator in group rimud may connect; a
# user outside it may not.
. "$SYSTEM_STEP_LIB"

systemctl stop rimud.service
expect service_stopped inactive "$(systemctl is-active rimud.service)" "rimud.service before"
systemctl enable --now rimud.socket >enable.txt 2>&1
expect socket_enabled enabled "$(systemctl is-enabled rimud.socket)" "systemctl is-enabled rimud.socket"
expect socket_listening "active listening" "$(prop rimud.socket ActiveState) $(prop rimud.socket SubState)" "rimud.socket"
expect socket_file "root:rimud 660 socket" "$(stat -c '%U:%G %a %F' /run/rimud/rimud.sock 2>&1)" "/run/rimud/rimud.sock"
sleep 1
expect not_started_by_listening inactive "$(systemctl is-active rimud.service)" "rimud.service while nobody connected"
inode_before="$(stat -c %i /run/rimud/rimud.sock)"

asked=$(now_s)
rimuctl --timeout 30 health --json >health.json 2>health.err
rc=$?
took="$(elapsed_since "$asked")"
expect client_answered "0 HEALTH" "$rc $(jq -r .class health.json 2>/dev/null)" \
  "rimuctl health exit status and answer class, ${took} s after connecting to the idle socket ($(head -c 160 health.err))"
expect service_activated active "$(systemctl is-active rimud.service)" "rimud.service after the connection"
expect triggered_by rimud.socket "$(prop rimud.service TriggeredBy)" "rimud.service TriggeredBy="
expect socket_handed_over "active running" "$(prop rimud.socket ActiveState) $(prop rimud.socket SubState)" \
  "rimud.socket once the service holds it"
expect same_socket_inode "$inode_before" "$(stat -c %i /run/rimud/rimud.sock 2>&1)" \
  "the socket's inode (rimud adopted systemd's socket instead of binding its own)"
expect runtime_dir "rimud:rimud 750" "$(stat -c '%U:%G %a' /run/rimud)" "/run/rimud after the service started"

# Who may connect: the socket is root:rimud 0660 in a directory rimud:rimud 0750.
useradd --no-create-home --shell /usr/sbin/nologin --groups rimud rimud-operator 2>/dev/null || true
useradd --no-create-home --shell /usr/sbin/nologin rimud-stranger 2>/dev/null || true
runuser -u rimud-operator -- rimuctl --timeout 10 health --json >operator.json 2>operator.err
expect operator_in_group_answered "0 HEALTH" "$? $(jq -r .class operator.json 2>/dev/null)" \
  "rimuctl as a member of group rimud ($(head -c 120 operator.err))"
runuser -u rimud-stranger -- rimuctl --timeout 10 health --json >stranger.json 2>stranger.err
stranger_rc=$?
expect stranger_refused 2 "$stranger_rc" "rimuctl exit status as a user outside group rimud ($(head -c 120 stranger.err))"
