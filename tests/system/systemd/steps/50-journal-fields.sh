#!/bin/bash
# Check 6: each sensor health transition is one structured journal entry (daemon/service/
# health_journal.hpp). rimud.service reads the scenario of step 40 again (node 5 isolated by
# parity at 4 s); then `journalctl RIMU_SENSOR=5 -o json` holds the isolation with its fields
# and priority, and `journalctl RIMU_SENSOR=3 -o json` a healthy sensor's story: ok when data
# came, stale when the playback ended, one entry per transition and none per epoch: the same
# sequence of states as the HEALTH changes the recorder wrote (a loaded host stalls the guest
# and canplayer, and the sensors then really go stale and back). The catalog explains the ids.
# rimud is left running with node 5 latched faulty, for the reload step after this one.
. "$SYSTEM_STEP_LIB"
log="$SYSTEM_FILES/scenario.log"
journal_file=/var/lib/rimud/health.jsonl

systemctl stop rimud.service
rm -f "$journal_file"*
systemctl start rimud.service
expect started active "$(systemctl is-active rimud.service)" "rimud.service before the playback"
receivers() { awk '$1 == "vcan0" { n++ } END { exit !(n + 0 >= 1) }' /proc/net/can/rcvlist_all; }
check receiver_bound "rimud's CAN_RAW socket bound to vcan0" -- wait_for 20 receivers
pid="$(rimud_pid)"
canplayer -I "$log" vcan0=can0
# After the last frame the nodes go stale 3 sample periods later: wait for that entry.
sensor3_stale() { journalctl --no-pager _PID="$pid" RIMU_SENSOR=3 RIMU_STATE=stale -o cat 2>/dev/null | grep -q .; }
check stale_entry_written "sensor 3's stale entry once the playback ended" -- wait_for 10 sensor3_stale
journalctl --no-pager _PID="$pid" RIMU_SENSOR=5 -o json >sensor5.json 2>&1
journalctl --no-pager _PID="$pid" RIMU_SENSOR=3 -o json >sensor3.json 2>&1

faulty="$(jq -c 'select(.RIMU_STATE == "faulty")' sensor5.json 2>/dev/null)"
expect sensor5_one_isolation 1 "$(grep -c . <<<"$faulty")" "entries of sensor 5 going faulty"
field() { jq -r ".$1" <<<"$faulty" 2>/dev/null | head -n 1; }
expect sensor5_fields "5 0x105 vcan0 faulty parity_single" \
  "$(field RIMU_SENSOR) $(field RIMU_NODE) $(field RIMU_SOURCE) $(field RIMU_STATE) $(field RIMU_REASON)" \
  "RIMU_SENSOR RIMU_NODE RIMU_SOURCE RIMU_STATE RIMU_REASON"
# Whether the bias shows as suspect for an epoch before the isolation depends on where the live
# epochs fall on the frames (a stalled guest moves them): ok or suspect, and always the state of
# sensor 5's entry before.
previous="$(field RIMU_PREVIOUS_STATE)"
expect sensor5_previous_state yes "$(case $previous in ok | suspect) echo yes ;; *) echo no ;; esac)" \
  "RIMU_PREVIOUS_STATE of the isolation: '$previous' (ok or suspect)"
before="$(jq -r '.RIMU_STATE' sensor5.json 2>/dev/null | awk '$0 == "faulty" { print last; exit } { last = $0 }')"
expect sensor5_previous_is_entry_before "$before" "$previous" \
  "the isolation's RIMU_PREVIOUS_STATE against the state of sensor 5's entry before it"
expect sensor5_priority_id "3 ada6f6e9335143f58cf4fc0c5f6b32c6 rimud.service" \
  "$(field PRIORITY) $(field MESSAGE_ID) $(field _SYSTEMD_UNIT)" "PRIORITY (err), MESSAGE_ID, _SYSTEMD_UNIT"
# The scenario's bias is 0.08 m/s^2: the estimate must be of that size.
estimate="$(field RIMU_FAULT_ESTIMATE)"
in_range="$(awk -v e="$estimate" 'BEGIN { print (e + 0 > 0.04 && e + 0 < 0.16) ? "yes" : "no" }')"
expect sensor5_estimate yes "$in_range" "RIMU_FAULT_ESTIMATE $estimate within (0.04, 0.16) m/s^2 for the 0.08 bias"
message="$(field MESSAGE)"
check sensor5_message "MESSAGE: $message" -- grep -q "^sensor 5 (node 0x105 on vcan0): faulty (parity_single), was " <<<"$message"
expect sensor5_ends_faulty faulty "$(jq -r .RIMU_STATE sensor5.json 2>/dev/null | tail -n 1)" \
  "sensor 5's last entry (latched: it does not go stale)"

# The first entry leaves settling (for ok, or for stale when the guest stalled right then) and
# the last is the stale at the end; each entry's priority is its state's (info for ok and
# settling, warning for stale, daemon/service/health_journal.cpp).
expect sensor3_story "settling stale/4/no_data" \
  "$(jq -r '.RIMU_PREVIOUS_STATE' sensor3.json 2>/dev/null | head -n 1) $(jq -r '"\(.RIMU_STATE)/\(.PRIORITY)/\(.RIMU_REASON)"' sensor3.json 2>/dev/null | tail -n 1)" \
  "journalctl RIMU_SENSOR=3 -o json: the first entry's previous state, the last entry (state/priority/reason), $(grep -c . sensor3.json) in all"
wrong_priority="$(jq -r '"\(.RIMU_STATE) \(.PRIORITY)"' sensor3.json 2>/dev/null |
  awk '{ want = ($1 == "ok" || $1 == "settling") ? 6 : ($1 == "stale" || $1 == "invalid") ? 4 : ($1 == "suspect") ? 5 : 3 }
       $2 != want { printf "%s/%s ", $1, $2 }')"
expect sensor3_priorities "" "$wrong_priority" "sensor 3's entries whose PRIORITY is not their state's (state/priority)"
# The recorder's HEALTH changes, flushed within its 1 s interval: sensor 3's states in them,
# repeats collapsed, less the before-data settling the journal starts from.
recorded_stale() { [ "$(jq -r 'select(.class == "HEALTH") | .sensors[2].state' "$journal_file" 2>/dev/null | tail -n 1)" = stale ]; }
check recorder_flushed "$journal_file has sensor 3 stale at the end" -- wait_for 10 recorded_stale
want="$(jq -r 'select(.class == "HEALTH") | "\(.sensors[2].state)/\(.sensors[2].reason)"' "$journal_file" 2>/dev/null |
  uniq | awk 'NR == 1 && $0 == "settling/not_judged" { next } { printf "%s ", $0 }')"
got="$(jq -r '"\(.RIMU_STATE)/\(.RIMU_REASON)"' sensor3.json 2>/dev/null | awk '{ printf "%s ", $0 }')"
expect sensor3_one_per_transition "$want" "$got" \
  "sensor 3's journal entries ($(grep -c . sensor3.json)) against its transitions in the HEALTH changes of $journal_file"
chained="$(jq -r '"\(.RIMU_PREVIOUS_STATE) \(.RIMU_STATE)"' sensor3.json 2>/dev/null |
  awk 'NR > 1 && $1 != last { bad++ } { last = $2 } END { print (bad ? "no" : "yes") }')"
expect sensor3_chained yes "$chained" "each entry's RIMU_PREVIOUS_STATE is the state of the entry before"

journalctl --update-catalog 2>catalog.err
check catalog_installed "journalctl --list-catalog knows the isolation's MESSAGE_ID" -- \
  sh -c 'journalctl --list-catalog 2>/dev/null | grep -q "^ada6f6e9335143f58cf4fc0c5f6b32c6 rimud: IMU sensor"'
