#!/bin/bash
# Check 7: systemctl reload rimud (ExecReload= sends SIGHUP; RELOADING=1 ... READY=1). rimud
# is running from step 50 with node 5 latched faulty. A valid change of FDI settings is
# applied without a restart (rimuctl config and health show it) and the latched fault stays;
# an invalid file keeps the running configuration, the journal says why, the service stays
# active; a change only a restart applies is named and not applied. systemctl reload returns
# success each time: the reload ran, whatever rimud made of the file (systemd's semantics,
# docs/daemon.md "Reload"). The configuration is restored at the end.
. "$SYSTEM_STEP_LIB"
conf=/etc/rimud/rimud.toml
cp "$conf" rimud.toml.orig
restore() { cp rimud.toml.orig "$conf"; }

expect running active "$(systemctl is-active rimud.service)" "rimud.service from the step before"
rimuctl --timeout 5 health --json >before.json 2>&1
expect node5_faulty_before faulty "$(jq -r '.sensors[4].state' before.json 2>/dev/null)" "node 5 before the reload"
pid="$(rimud_pid)"; restarts="$(prop rimud.service NRestarts)"

persistence_k() { rimuctl --timeout 5 config --json 2>/dev/null | jq -r .fdi.persistence_k; }
persistence_k_is() { [ "$(persistence_k)" = "$1" ]; }
journal_has() { journalctl --no-pager _PID="$pid" -o cat 2>/dev/null | grep -qF -- "$1"; }

# 1. A valid change of the detector and its persistence.
sed -i -e 's/^# detector = "sequential"/detector = "modified-epsa"/' -e 's/^# persistence_k = 3/persistence_k = 4/' "$conf"
systemctl reload rimud.service; rc=$?
expect valid_reload_rc 0 "$rc" "systemctl reload with a changed valid configuration"
check valid_applied "rimuctl config: fdi.persistence_k 4" -- wait_for 10 persistence_k_is 4
rimuctl --timeout 5 health --json >after.json 2>&1
expect detector_applied modified-epsa "$(jq -r .detector after.json 2>/dev/null)" "HEALTH detector after the reload"
expect fault_carried "faulty parity_single 1" \
  "$(jq -r '.sensors[4] | "\(.state) \(.reason) \(.isolations)"' after.json 2>/dev/null)" "node 5 after the reload (latched fault carried over)"
check valid_logged "journal: rimud: reload: $conf: applied fdi.detector, fdi.persistence_k" -- \
  wait_for 5 journal_has "rimud: reload: $conf: applied fdi.detector, fdi.persistence_k"
check status_applied "StatusText: $(prop rimud.service StatusText)" -- sh -c "systemctl show -p StatusText --value rimud.service | grep -q 'reload: $conf: applied'"
journalctl --no-pager -u rimud.service -o cat >unit.txt 2>&1
check systemd_saw_reload "systemd logged the reload: $(grep -m1 -E 'Reload(ed|ing)' unit.txt)" -- grep -q "Reloaded rimud" unit.txt

# 2. An invalid file: persistence_k above persistence_n.
sed -i -e 's/^persistence_k = 4/persistence_k = 9/' "$conf"
systemctl reload rimud.service; rc=$?
expect invalid_reload_rc 0 "$rc" "systemctl reload with an invalid configuration"
check invalid_logged "journal says why: $(journalctl --no-pager _PID="$pid" -o cat | grep -m1 'is not valid')" -- \
  wait_for 5 journal_has "rimud: reload: $conf is not valid, running configuration kept: "
check invalid_names_key "the message names fdi.persistence_k" -- sh -c "journalctl --no-pager _PID=$pid -o cat | grep 'is not valid' | grep -q persistence_k"
expect invalid_kept "active 4" "$(systemctl is-active rimud.service) $(persistence_k)" "service state, running fdi.persistence_k"
check status_refused "StatusText: $(prop rimud.service StatusText)" -- sh -c "systemctl show -p StatusText --value rimud.service | grep -q 'reload refused: $conf is not valid'"

# 3. A change only a restart applies (the socket's client limit; 64 leaves the per-user limit and
# the admin reserve it derives at their defaults, so it is the only key that changes).
sed -i -e 's/^persistence_k = 9/persistence_k = 4/' -e 's/^# max_clients = 256/max_clients = 64/' "$conf"
systemctl reload rimud.service; rc=$?
expect restart_only_rc 0 "$rc" "systemctl reload with a restart-only change"
check restart_only_logged "journal names socket.max_clients" -- \
  wait_for 5 journal_has "is valid but changes socket.max_clients, which only a restart applies"
expect restart_only_kept 256 "$(rimuctl --timeout 5 config --json 2>/dev/null | jq -r .socket.max_clients)" "running socket.max_clients"

expect no_restart "$pid $restarts" "$(rimud_pid) $(prop rimud.service NRestarts)" "MainPID and NRestarts across the three reloads"
restore
systemctl stop rimud.service
