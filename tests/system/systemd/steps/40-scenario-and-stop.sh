#!/bin/bash
# Check 4: canplayer plays a 12 s rimu-sim scenario into vcan0 while the hardened rimud.service
# reads it (AF_CAN under RestrictAddressFamilies=, no /dev, no capabilities); rimuctl health
# during the playback shows the truth's states (six nodes ok, node 5 faulty by parity).
# Check 5: systemctl stop right after the last frame (within the recorder's 1 s flush
# interval): SIGTERM, clean exit (Result=success, status 0), and the recorder's files hold
# every frame rimud received and the final HEALTH.
. "$SYSTEM_STEP_LIB"
log="$SYSTEM_FILES/scenario.log"
truth="$SYSTEM_FILES/scenario.truth.json"
frames_file=/var/lib/rimud/frames.log
journal_file=/var/lib/rimud/health.jsonl

# The recorder starts empty, so its files hold this playback only.
systemctl stop rimud.service
rm -f "$frames_file"* "$journal_file"*
systemctl start rimud.service
expect started active "$(systemctl is-active rimud.service)" "rimud.service before the playback"

receivers() { awk '$1 == "vcan0" { n++ } END { exit !(n + 0 >= 1) }' /proc/net/can/rcvlist_all; }
check receiver_bound "rimud's CAN_RAW socket bound to vcan0" -- wait_for 20 receivers

pid_before="$(rimud_pid)"; restarts_before="$(prop rimud.service NRestarts)"
started=$(now_s)
canplayer -I "$log" vcan0=can0 2>canplayer.err &
player=$!; track "$player"
# HEALTH as the frames come: the last answer before the log ends is the one checked (after
# it the nodes go stale, 3 sample periods later).
while kill -0 "$player" 2>/dev/null; do
  if rimuctl --timeout 2 health --json >poll.json 2>/dev/null && kill -0 "$player" 2>/dev/null; then
    mv poll.json during.json
  fi
  sleep 1
done
wait "$player"; player_rc=$?
played_s="$(elapsed_since "$started")"
rimuctl --timeout 5 stats --json >stats.json 2>stats.err
pid_after="$(rimud_pid)"; restarts_after="$(prop rimud.service NRestarts)"
stop_started=$(now_s)
systemctl stop rimud.service
stop_s="$(elapsed_since "$stop_started")"

log_frames="$(grep -c '^(' "$log")"
check canplayer_played "canplayer -I scenario.log vcan0=can0: $log_frames frames in ${played_s} s (rc $player_rc)" -- [ "$player_rc" = 0 ]
# The watchdog's control with frames flowing (20-watchdog has the SIGSTOP): the playback
# outlasts WatchdogSec.
expect busy_not_restarted "$pid_before $restarts_before" "$pid_after $restarts_after" \
  "MainPID and NRestarts before and after the ${played_s} s playback (WatchdogSec 10 s)"
want_states="$(jq -r '[.nodes[] | .expected.state] | join(" ")' "$truth")"
# What the daemon saw of the bus, to tell a stalled emulator from a wrong verdict when it fails:
# each sensor's reason, and STATS' clock steps, grid resyncs and skipped epochs.
seen="reasons $(jq -r '[.sensors[].reason] | join(",")' during.json 2>/dev/null);\
 clock_steps $(jq -r '[.nodes[].clock_steps] | join(",")' stats.json 2>/dev/null);\
 grid_resyncs $(jq -r .grid_resyncs stats.json 2>/dev/null), epochs_skipped $(jq -r .epochs_skipped stats.json 2>/dev/null)"
expect health_states "$want_states" "$(jq -r '[.sensors[].state] | join(" ")' during.json 2>/dev/null)" \
  "sensor states in the last HEALTH during the playback (epoch $(jq -r .epoch during.json 2>/dev/null); $seen)"
expect node5_reason parity_single "$(jq -r '.sensors[4].reason' during.json 2>/dev/null)" "node 5's reason"
expect source_up "vcan0 up" "$(jq -r '.sources[0] | "\(.name) \(.state)"' stats.json 2>/dev/null)" "STATS sources[0]"
# The emulated CPU, shared with canplayer and rimuctl on a loaded host, may fall behind a
# burst: the kernel then drops frames at rimud's socket and counts them (SO_RXQ_OVFL). The
# guest's 4 MiB default receive buffer (guest/50-rimud-system-test.conf) absorbs what was
# seen; every frame is accounted for either way, and a few per cent may be dropped.
samples="$(jq -r '.frames.total.samples' stats.json 2>/dev/null)"
kernel_drops="$(jq -r '.drops.kernel' stats.json 2>/dev/null)"
expect samples_accounted "$log_frames" "$((samples + kernel_drops))" \
  "STATS frames.total.samples $samples + drops.kernel $kernel_drops, against the log's frames"
expect_at_most kernel_drops_few "$kernel_drops" "$((log_frames / 20))" "frames the kernel dropped at rimud's socket (at most 5 %)"

expect stop_result success "$(prop rimud.service Result)" "rimud.service Result= after systemctl stop (took ${stop_s} s)"
expect stop_exit_status "0 inactive" "$(prop rimud.service ExecMainStatus) $(systemctl is-active rimud.service)" "exit status, state"
journalctl --no-pager -u rimud.service -o cat --since "-1min" >journal.txt 2>&1
check sigterm_logged "rimud logged its SIGTERM shutdown: $(grep -m1 'SIGTERM' journal.txt)" -- grep -q "rimud: SIGTERM: shutting down" journal.txt

# Flushed at SIGTERM: the recording holds every frame rimud received (the log's frames less
# those the kernel dropped at rimud's socket), in the log's order.
frames_of "$log" >played.frames
frames_of "$frames_file" >recorded.frames 2>/dev/null
expect recorded_every_received "$((log_frames - kernel_drops))" "$(wc -l <recorded.frames)" \
  "frames in $frames_file, against those rimud received ($log_frames played - $kernel_drops dropped)"
# In order: each recorded frame found in the played list after the previous one.
in_order="$(awk 'NR == FNR { want[NR] = $0; n = NR; next }
                 { while (i < n && want[++i] != $0) continue; if (want[i] != $0) bad++ }
                 END { printf "%s", (bad ? "no" : "yes") }' played.frames recorded.frames)"
expect recorded_in_order yes "$in_order" "the recording is the played frames, in order, less the dropped ones"
if [ "$kernel_drops" = 0 ]; then
  expect recorded_same_frames "$(md5sum <played.frames | cut -c1-12)" "$(md5sum <recorded.frames | cut -c1-12)" \
    "digest of the recorded frames against the played ones (no drops)"
fi
during_epoch="$(jq -r .epoch during.json 2>/dev/null)"
expect journal_has_isolation "$want_states" \
  "$(jq -r 'select(.class == "HEALTH") | [.sensors[].state] | join(" ")' "$journal_file" 2>/dev/null | grep -m1 -x -- "$want_states")" \
  "a HEALTH change in $journal_file with the truth's states"
last="$(tail -n 1 "$journal_file" 2>/dev/null)"
last_class="$(jq -r .class <<<"$last" 2>/dev/null)"; last_epoch="$(jq -r .epoch <<<"$last" 2>/dev/null)"
final_is_later=no
[ "$last_class" = HEALTH ] && [ "${last_epoch:-0}" -gt "${during_epoch:-0}" ] 2>/dev/null && final_is_later=yes
expect journal_final_health yes "$final_is_later" \
  "the last line of $journal_file is a HEALTH ($last_class) later than the last polled one (epoch $last_epoch > $during_epoch): the one written at shutdown; states $(jq -r '[.sensors[].state] | join(" ")' <<<"$last" 2>/dev/null)"
