# Two rimuds at once on one vcan0 (issue 17 item 2), sourced after daemon-lib.sh. One paced
# sender feeds both, so they receive the same frames and share every stall of the guest's one
# emulated CPU; only their recorders' disks differ. Run one after another, two tmpfs runs' p99
# differed by a factor 1.7 to 5.2 (docs/performance.md); side by side the emulator's noise
# falls on both, and the ratio of their p99 measures the disk.
#
# `pair_round TAG DIR_A DIR_B`: rimud A records into DIR_A, rimud B into DIR_B while
# rimu-paced-can-send plays healthy_static_572hz.log (4,004 frames/s) onto vcan0. Leaves
# TAG.a.stats.json, TAG.b.stats.json (both STATS, back to back, once both rimuds are done),
# TAG.sent, TAG.idle, and PAIR_SENT, PAIR_RATE, PAIR_IDLE set; non-zero (after a failed check)
# when a rimud did not start or the sender failed.

PAIR_LOG="$SYSTEM_FILES/healthy_static_572hz.log"
# One sync a second of each recorder, the recorder's default.
PAIR_FLUSH_MS=1000

# `pair_config TAG SIDE DIR`: rimud-vcan.toml at 572 Hz samples, 100 Hz epochs (at 572 Hz
# epochs the emulated CPU saturates and late epochs feed more work, docs/performance.md), its
# own socket, the recorder into DIR flushing every PAIR_FLUSH_MS.
pair_config() {
  RIMUD_SOCKET="$PWD/$1.$2.sock"
  write_rimud_config rimud-vcan.toml "$1.$2.toml"
  sed -i 's/^sample_rate_hz = 100.0$/sample_rate_hz = 572.0/' "$1.$2.toml"
  grep -q '^sample_rate_hz = 572.0$' "$1.$2.toml" || { fail "$1:config" "no sample_rate_hz = 100.0 in rimud-vcan.toml to raise"; return 1; }
  printf '\n[alignment]\nepoch_rate_hz = 100.0\n' >>"$1.$2.toml"
  printf '\n[recorder]\nenabled = true\nframes_path = "%s"\njournal_path = "%s"\nflush_interval_ms = %s\n' \
    "$3/frames.log" "$3/health.jsonl" "$PAIR_FLUSH_MS" >>"$1.$2.toml"
}

# `pair_start TAG SIDE DIR`: that rimud (the binary PAIR_BIN_<SIDE>, default rimud), with its
# own notify socket; sets PAIR_PID_<SIDE> and PAIR_NOTIFY_<SIDE>.
pair_start() {
  pair_config "$1" "$2" "$3" || return 1
  rm -f "$3/frames.log" "$3/health.jsonl"
  NOTIFY_PATH="$PWD/$1.$2.notify.sock"
  eval "RIMUD_BIN=\${PAIR_BIN_$2:-rimud}"
  if ! start_rimud "$1.$2.toml" "$1.$2"; then
    rimud_failed_to_start "$1.$2"
    return 1
  fi
  eval "PAIR_PID_$2=\$RIMUD_PID PAIR_NOTIFY_$2=\$NOTIFY_PID"
}

# `pair_accounted`: what rimud's STATS account for right now: frames received plus those the
# kernel dropped for it; empty when it did not answer.
pair_accounted() {
  rimuctl --socket "$RIMUD_SOCKET" --timeout 2 stats --json >.stats-now.json 2>/dev/null &&
    awk -v r="$(json_value .stats-now.json /sources/0/received)" -v d="$(json_value .stats-now.json /drops/kernel)" \
      'BEGIN { if (r ~ /^[0-9]+$/ && d ~ /^[0-9]+$/) print r + d }'
}

# `pair_wait SIDE`: waits until that rimud has accounted for every frame sent, or for 5 s has
# accounted for no more (frames lost before they reached either rimud never come: at host
# load 16 both rimuds missed the same 290 of 40,039), at most 60 s of the guest's clock. One
# query a second: wait_for's ten a second would each start a rimuctl, which on a saturated
# emulated CPU is what delays rimud.
pair_wait() {
  RIMUD_SOCKET="$PWD/$1.$2.sock"
  _until=$(awk '{ printf "%d", $1 + 60 }' /proc/uptime)
  _last=-1 _same=0
  while [ "$(awk '{ printf "%d", $1 }' /proc/uptime)" -lt "$_until" ]; do
    _now=$(pair_accounted)
    [ "$_now" = "$PAIR_SENT" ] && break
    if [ "$_now" = "$_last" ]; then _same=$((_same + 1)); else _same=0; fi
    [ "$_same" -ge 5 ] && break
    _last=$_now
    sleep 1
  done
}

# `pair_stats TAG SIDE`: that rimud's STATS now. The latency histogram counts every epoch
# since rimud started, the silent ones after the log too (their latency is the deadline
# timer's lateness, small), so the two STATS are taken back to back once both rimuds are
# done: taken a minute apart, the later one's p99 was diluted by 6,000 more quiet epochs (B/A
# 0.24 and 0.55 in two null rounds).
pair_stats() {
  RIMUD_SOCKET="$PWD/$1.$2.sock"
  rimuctl --socket "$RIMUD_SOCKET" --timeout 5 stats --json >"$1.$2.stats.json" 2>"$1.$2.stats.err"
  keep_artifact "$1.$2.stats.json"
  echo "p99-pair: $(cut -d" " -f1 /proc/uptime) s: $1: rimud $2 received $(json_value "$1.$2.stats.json" /sources/0/received), kernel drops $(json_value "$1.$2.stats.json" /drops/kernel)"
}

pair_stop() {
  eval "RIMUD_PID=\$PAIR_PID_$1 NOTIFY_PID=\$PAIR_NOTIFY_$1"
  stop_rimud
}

# `pair_ticks PID`: that process's user + system clock ticks so far.
pair_ticks() { awk '{ sub(/^.*\) /, ""); print $12 + $13 }' "/proc/$1/stat" 2>/dev/null || echo 0; }

pair_round() {
  echo "p99-pair: $(cut -d" " -f1 /proc/uptime) s: $1: starting rimud a ($2) and b ($3)"
  pair_start "$1" a "$2" || return 1
  pair_start "$1" b "$3" || { pair_stop a; return 1; }
  wait_for 10 receivers_at_least "$VCAN" 2 || fail "$1:listeners" "not both rimuds on $VCAN"
  echo "p99-pair: $(cut -d" " -f1 /proc/uptime) s: $1: both ready, sending"
  _cpu_before=$(head -n 1 /proc/stat)
  _ticks_before="$(pair_ticks "$PAIR_PID_a") $(pair_ticks "$PAIR_PID_b")"
  rimu-paced-can-send "$VCAN" "$PAIR_LOG" >"$1.sent" 2>"$1.sent.err" &
  _sender=$!; track "$_sender"
  if ! background_wait "$_sender" 30; then
    fail "$1:sender" "rimu-paced-can-send: $(cat "$1.sent" "$1.sent.err" | tr '\n' ' ')"
    pair_stop a; pair_stop b
    return 1
  fi
  # The emulated CPU's idle share (idle + iowait) while sending.
  printf '%s\n%s\n' "$_cpu_before" "$(head -n 1 /proc/stat)" |
    awk 'NR == 1 { for (i = 2; i <= NF; i++) a[i] = $i } NR == 2 { for (i = 2; i <= NF; i++) t += $i - a[i]; printf "%.0f\n", 100 * ($5 + $6 - a[5] - a[6]) / t }' >"$1.idle"
  # Where the emulated CPU went while sending: /proc/stat's shares, each rimud's own ticks.
  PAIR_CPU="$(printf '%s\n%s\n' "$_cpu_before" "$(head -n 1 /proc/stat)" |
    awk 'NR == 1 { for (i = 2; i <= NF; i++) a[i] = $i } NR == 2 { for (i = 2; i <= NF; i++) t += $i - a[i]
      printf "user %.0f %% system %.0f %% irq %.0f %% softirq %.0f %% idle %.0f %%", 100 * ($2 + $3 - a[2] - a[3]) / t,
        100 * ($4 - a[4]) / t, 100 * ($7 - a[7]) / t, 100 * ($8 - a[8]) / t, 100 * ($5 + $6 - a[5] - a[6]) / t }'), rimud a/b ticks $(echo "$_ticks_before $(pair_ticks "$PAIR_PID_a") $(pair_ticks "$PAIR_PID_b")" | awk '{ printf "%d/%d", $3 - $1, $4 - $2 }')"
  PAIR_SENT=$(awk '$1 == "sent" { print $2 }' "$1.sent")
  PAIR_RATE=$(awk '$1 == "sent" { print $12 }' "$1.sent")
  PAIR_IDLE=$(cat "$1.idle")
  echo "p99-pair: $(cut -d" " -f1 /proc/uptime) s: $1: sent $(cat "$1.sent"), guest idle $PAIR_IDLE %, $PAIR_CPU"
  pair_wait "$1" a
  pair_wait "$1" b
  pair_stats "$1" a
  pair_stats "$1" b
  pair_stop a
  pair_stop b
  echo "p99-pair: $(cut -d" " -f1 /proc/uptime) s: $1: both stopped"
  keep_artifact "$1.sent"
  keep_artifact "rimud-$1.a.err"
  keep_artifact "rimud-$1.b.err"
  return 0
}

# `pair_p99 TAG SIDE`: that rimud's epoch latency p99 (receipt_to_push, us).
pair_p99() { json_value "$1.$2.stats.json" /latency/receipt_to_push/p99_us; }

# `pair_ratio TAG`: p99 of B over p99 of A, or "?" when either is missing or zero.
pair_ratio() {
  awk -v a="$(pair_p99 "$1" a)" -v b="$(pair_p99 "$1" b)" 'BEGIN {
    if (a !~ /^[0-9.]+$/ || b !~ /^[0-9.]+$/ || a + 0 == 0 || b + 0 == 0) { print "?"; exit }
    printf "%.3f\n", b / a }'
}

# `pair_checks TAG`: every frame sent received by both, no kernel drops, nothing dropped by
# either recorder; sent at 4 kHz.
pair_checks() {
  check "$1:sent_at_4khz" "sent $PAIR_SENT of the log's $(count_lines "$PAIR_LOG") frames at $PAIR_RATE frames/s (at least 3,900)" -- \
    awk -v n="$PAIR_SENT" -v all="$(count_lines "$PAIR_LOG")" -v r="$PAIR_RATE" 'BEGIN { exit !(n == all && r >= 3900) }'
  for _side in a b; do
    _s="$1.$_side.stats.json"
    _received=$(json_value "$_s" /sources/0/received)
    _drops=$(json_value "$_s" /drops/kernel)
    _recorded=$(json_value "$_s" /recorder/frames)
    _lost=$(json_value "$_s" /recorder/frames_dropped)
    check "$1:$_side:received_all" "rimud $_side received $_received of $PAIR_SENT frames sent" -- [ "$_received" = "$PAIR_SENT" ]
    check "$1:$_side:no_kernel_drops" "rimud $_side: STATS drops.kernel $_drops" -- [ "$_drops" = 0 ]
    check "$1:$_side:nothing_dropped_by_the_recorder" "rimud $_side: recorder wrote $_recorded of $PAIR_SENT frames, dropped $_lost" -- \
      [ "$_recorded" = "$PAIR_SENT" -a "$_lost" = 0 ]
  done
}

# `pair_figures TAG`: one line of what the round measured.
pair_figures() {
  _f=""
  for _side in a b; do
    _s="$1.$_side.stats.json"
    _f="$_f $_side: p50 $(json_value "$_s" /latency/receipt_to_push/p50_us) us p99 $(pair_p99 "$1" "$_side") us, $(json_value "$_s" /epochs) epochs ($(json_value "$_s" /latency/receipt_to_push/count) in the histogram), slowest sync $(json_value "$_s" /recorder/queue/sync_max_ms) ms, queue high water $(json_value "$_s" /recorder/queue/queued_high_water);"
  done
  pass "$1:figures" "sent $PAIR_SENT at $PAIR_RATE/s, guest CPU idle $PAIR_IDLE % ($PAIR_CPU);$_f p99 b/a $(pair_ratio "$1")"
}

# `pair_kind_round N KIND`: round N of KIND, tagged rN-KIND, its figures printed: `null` (both
# rimuds onto tmpfs), `slow-a`/`slow-b` (that one onto the throttled disk at /mnt/slow, the
# other onto tmpfs), `waits-a`/`waits-b` (as slow-, that one rimud-recorder-waits, whose io
# thread waits for every flush's writes and fdatasync: the negative control). Needs /mnt/fast
# (tmpfs) and /mnt/slow mounted; sets PAIR_TAG; non-zero when the round did not run.
pair_kind_round() {
  PAIR_TAG="r$1-$2"
  PAIR_BIN_a=rimud PAIR_BIN_b=rimud
  mkdir -p "/mnt/fast/$PAIR_TAG.a" "/mnt/fast/$PAIR_TAG.b" "/mnt/slow/$PAIR_TAG"
  case "$2" in
    null) _a="/mnt/fast/$PAIR_TAG.a" _b="/mnt/fast/$PAIR_TAG.b" ;;
    slow-a | waits-a) _a="/mnt/slow/$PAIR_TAG" _b="/mnt/fast/$PAIR_TAG.b" ;;
    slow-b | waits-b) _a="/mnt/fast/$PAIR_TAG.a" _b="/mnt/slow/$PAIR_TAG" ;;
    *) fail "$PAIR_TAG" "unknown round kind $2 (null, slow-a, slow-b, waits-a, waits-b)"; return 1 ;;
  esac
  case "$2" in waits-a) PAIR_BIN_a=rimud-recorder-waits ;; waits-b) PAIR_BIN_b=rimud-recorder-waits ;; esac
  _rc=0
  pair_round "$PAIR_TAG" "$_a" "$_b" && pair_figures "$PAIR_TAG" || _rc=1
  rm -rf "/mnt/fast/$PAIR_TAG.a" "/mnt/fast/$PAIR_TAG.b" "/mnt/slow/$PAIR_TAG"
  return "$_rc"
}

# `pair_slow_over_fast TAG KIND`: the slow disk's rimud's p99 over the tmpfs one's (B over A
# for a null round), or "?".
pair_slow_over_fast() {
  case "$2" in
    *-a) awk -v r="$(pair_ratio "$1")" 'BEGIN { if (r == "?") print "?"; else printf "%.3f\n", 1 / r }' ;;
    *) pair_ratio "$1" ;;
  esac
}

# `pair_judge TAG KIND BOUND_A BOUND_B`: the p99 check of one round against the null
# distribution's bounds (BOUND_B on B/A when B is on the slow disk, BOUND_A on A/B when A
# is). A slow round passes within its bound, a null round within both (B/A <= BOUND_B and
# A/B <= BOUND_A), a waits round (the negative control) only when it is over its bound.
pair_judge() {
  _r=$(pair_slow_over_fast "$1" "$2")
  case "$2" in *-a) _bound=$3 ;; *) _bound=$4 ;; esac
  _p="p99 a $(pair_p99 "$1" a) us, b $(pair_p99 "$1" b) us"
  case "$2" in
    null)
      check "$1:p99_null_within_bound" "$_p: B/A $_r, within 1/$3 .. $4 (both on tmpfs)" -- \
        awk -v r="$_r" -v ba="$3" -v bb="$4" 'BEGIN { exit !(r ~ /^[0-9.]+$/ && r + 0 <= bb + 0 && 1 / r <= ba + 0) }' ;;
    slow-*)
      check "$1:p99_unchanged" "$_p: slow disk over tmpfs $_r, at most $_bound" -- \
        awk -v r="$_r" -v b="$_bound" 'BEGIN { exit !(r ~ /^[0-9.]+$/ && r + 0 <= b + 0) }' ;;
    waits-*)
      check "$1:negative_control_over_bound" "$_p: rimud-recorder-waits on the slow disk over rimud on tmpfs $_r, over $_bound (a loop that waits on the disk must fail p99_unchanged)" -- \
        awk -v r="$_r" -v b="$_bound" 'BEGIN { exit !(r ~ /^[0-9.]+$/ && r + 0 > b + 0) }' ;;
  esac
}
