# Helpers for the system_daemon steps (busybox sh), sourced after $SYSTEM_STEP_LIB:
#   . "$SYSTEM_STEP_LIB"; . "$SYSTEM_FILES/daemon-lib.sh"
# rimud runs in the step's directory: its socket is ./rimud.sock, the service manager's end
# of sd_notify is ./notify.sock (rimu-notify-listen), its recordings ./<tag>.frames.log.

RIMUD_SOCKET="$PWD/rimud.sock"

# Under TCG on a loaded host the whole guest stalls now and then; canplayer then sends the
# backlog at once, and rimud (0.5 ms of emulated CPU a frame on a quiet host, 1.3 ms at load
# 10; far more than candump) fell more than the default 208 KiB socket buffer (~200 CAN
# frames) behind: the kernel dropped frames for it (24 and 325 in two runs at load 6; with
# 1 MiB, 18 and 119 at load 10). rimud does not ask for a receive buffer itself (SO_RCVBUF);
# the guest's default is raised as an installation would, to about 4,000 frames (5.7 s).
echo 4194304 >/proc/sys/net/core/rmem_default
NOTIFY_PATH="$PWD/notify.sock"

# `write_rimud_config BASE OUT [TAG [FLUSH_MS]]`: the --file BASE (rimud-vcan.toml,
# rimud-mixed.toml) plus this step's socket, and with a TAG the recorder into TAG.frames.log
# and TAG.journal.jsonl, written out every FLUSH_MS (default 500).
write_rimud_config() {
  cat "$SYSTEM_FILES/$1" >"$2"
  printf '\n[socket]\npath = "%s"\n' "$RIMUD_SOCKET" >>"$2"
  if [ -n "${3:-}" ]; then
    printf '\n[recorder]\nenabled = true\nframes_path = "%s"\njournal_path = "%s"\nflush_interval_ms = %s\n' \
      "$PWD/$3.frames.log" "$PWD/$3.journal.jsonl" "${4:-500}" >>"$2"
  fi
}

# `start_rimud CONFIG TAG`: a notify listener on ./notify.sock, then rimud with
# NOTIFY_SOCKET pointing at it, as systemd starts a Type=notify service. Returns once
# READY=1 came (RIMUD_PID, NOTIFY_PID set; notify-TAG.log, rimud-TAG.err), non-zero after
# 60 s without it. Both are killed when the step ends. RIMUD_BIN names another build of it
# (30-slow-disk's negative control, rimud-recorder-waits).
start_rimud() {
  rm -f "$NOTIFY_PATH" "notify-$2.log"
  : >"notify-$2.log"
  rimu-notify-listen "$NOTIFY_PATH" "notify-$2.log" &
  NOTIFY_PID=$!; track "$NOTIFY_PID"
  wait_for 10 test -S "$NOTIFY_PATH" || return 1
  NOTIFY_SOCKET="$NOTIFY_PATH" "${RIMUD_BIN:-rimud}" --config "$1" >"rimud-$2.out" 2>"rimud-$2.err" &
  RIMUD_PID=$!; track "$RIMUD_PID"
  wait_for 60 grep -q '^READY=1$' "notify-$2.log"
}

# `stop_rimud`: SIGTERM, as systemctl stop does; returns rimud's exit status.
stop_rimud() {
  kill -TERM "$RIMUD_PID" 2>/dev/null
  background_wait "$RIMUD_PID" 30; _rc=$?
  kill -TERM "$NOTIFY_PID" 2>/dev/null
  wait "$NOTIFY_PID" 2>/dev/null
  return "$_rc"
}

# `rimud_failed_to_start TAG`: one failed check saying why (rimud's stderr, what the
# listener got).
rimud_failed_to_start() {
  fail "$1:ready" "no READY=1 within 60 s; rimud stderr: $(tail -n 5 "rimud-$1.err" 2>/dev/null | tr '\n' ' ') notify: $(tr '\n' ' ' <"notify-$1.log" 2>/dev/null)"
}

# `start_watch FILE`: rimuctl following health into FILE, as JSON Lines; returns once the
# first HEALTH object arrived. WATCH_PID set. Changes only: every state change is pushed, so
# the last object before the log's trailing silence holds the final states, and the guest's
# one emulated CPU is not spent on JSON nobody needs.
start_watch() {
  rimuctl --socket "$RIMUD_SOCKET" watch --json >"$1" 2>"$1.err" &
  WATCH_PID=$!; track "$WATCH_PID"
  wait_for 20 matches_at_least "$1" '"class":"HEALTH"' 1
}

stop_watch() {
  kill -TERM "$WATCH_PID" 2>/dev/null
  wait "$WATCH_PID" 2>/dev/null
  return 0
}

# `verdict NAME MODE EXPECTED ACTUAL`: one check by rimu-health-verdict (truth | same). With
# rimud.corrupt_expected=1 the expected side is changed, so the check must fail.
verdict() {
  _name="$1"; _mode="$2"; shift 2
  _corrupt=""
  [ "${RIMUD_CORRUPT_EXPECTED:-0}" = 1 ] && _corrupt="--corrupt-expected"
  if _out="$(rimu-health-verdict "$_mode" "$1" "$2" $_corrupt 2>&1)"; then
    pass "$_name" "$_out"
  else
    fail "$_name" "$(basename "$2") against $(basename "$1"): $(echo "$_out" | tr '\n' ';')"
  fi
}

# `json_value FILE POINTER`: one value of a JSON object (rimu-health-verdict get).
json_value() { rimu-health-verdict get "$1" "$2" 2>/dev/null; }

# Predicates for wait_for, on what rimud says over its socket right now.
# `health_is POINTER VALUE`, `stats_is POINTER VALUE`.
health_is() {
  rimuctl --socket "$RIMUD_SOCKET" --timeout 2 health --json >.health-now.json 2>/dev/null &&
    [ "$(json_value .health-now.json "$1")" = "$2" ]
}
stats_is() {
  rimuctl --socket "$RIMUD_SOCKET" --timeout 2 stats --json >.stats-now.json 2>/dev/null &&
    [ "$(json_value .stats-now.json "$1")" = "$2" ]
}
# `stats_at_least POINTER N`: a STATS counter has reached N.
stats_at_least() {
  rimuctl --socket "$RIMUD_SOCKET" --timeout 2 stats --json >.stats-now.json 2>/dev/null &&
    [ "$(json_value .stats-now.json "$1")" -ge "$2" ] 2>/dev/null
}
# `all_silent`: every sensor stale or faulty (latched faults stay faulty without data); settling
# is not silence (its frames arrive, or nothing has been judged yet).
all_silent() {
  rimuctl --socket "$RIMUD_SOCKET" --timeout 2 health --json >.health-now.json 2>/dev/null &&
    ! rimu-health-verdict summary .health-now.json | grep -q -E 'states=([a-z]+,)*(ok|suspect|invalid|settling)(,|[ ])'
}

# `keep_artifact FILE [NAME]`: the file goes back to the host (run-guest.py --artifacts).
keep_artifact() { cp "$1" "$SYSTEM_ARTIFACTS/${2:-$(basename "$1")}"; }

# `rimud_cpu_s`: CPU seconds rimud has used so far (utime + stime, USER_HZ = 100).
rimud_cpu_s() { awk '{ printf "%.2f", ($14 + $15) / 100 }' "/proc/$RIMUD_PID/stat" 2>/dev/null; }

# `compare_recorded NAME CANDUMP_LOG RECORDED_LOG KERNEL_DROPS`: the recorder holds every
# frame rimud received, so its frames are candump's except those the kernel dropped from
# rimud's socket (SO_RXQ_OVFL, STATS drops.kernel): candump's frames, less the ones the
# recording lacks when their number is exactly the kernel's count, must equal the recording.
compare_recorded() {
  frames_of "$3" >"$1.got"
  frames_of "$2" >"$1.all"
  awk 'NR == FNR { got[++n] = $0; next }
       { if (i < n && $0 == got[i + 1]) { i++; print } else skipped++ }
       END { print skipped + 0 >"/dev/stderr" }' "$1.got" "$1.all" >"$1.kept" 2>"$1.skipped"
  if [ "$(cat "$1.skipped")" = "${4:-0}" ]; then
    cp "$1.kept" "$1.want"
  else
    cp "$1.all" "$1.want"
  fi
  compare_lines "$1" "$1.want" "$1.got" "frames ($(basename "$3") against $(basename "$2"), $(cat "$1.skipped") of $(count_lines "$1.all") missing, kernel drops ${4:-0})"
}

# `after_outage WATCH PATTERN OUT`: the watcher's objects after the last one matching
# PATTERN (a source retrying), so that a verdict on "the nodes came back" cannot be
# satisfied by an object from before the outage.
after_outage() {
  awk -v p="$2" 'index($0, p) { n = NR } { line[NR] = $0 } END { for (i = n + 1; n > 0 && i <= NR; i++) print line[i] }' "$1" >"$3"
}
