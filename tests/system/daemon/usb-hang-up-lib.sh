# A serial adapter that hangs up right after each set-up (issue 17 item 6), for busybox sh,
# sourced after step-lib.sh and daemon-lib.sh:
#   usb_hang_up within   rimud: its reopens stay within what the backoff allows
#   usb_hang_up over     RIMUD_BIN's build (the negative control) must exceed that bound
# Nodes 1..6 on vcan0 (healthy_static_60s), node 7 through the slcan adapter on /dev/ttyUSB0
# (QEMU's usb-serial, ftdi_sio). For USB_HANG_UP_SPAN_S from rimud's first set-up the host
# answers every set-up (C\rS8\rO\r) 0.3 s later with a real unplug (device_del: ftdi_sio
# sees the device go, rimud's read fails) and plugs it back 0.2 s after that (device_add);
# then it stays, and the host plays 6 s of node 7's lines. Opens are counted on both sides:
# the host's set-ups, and rimud's STATS `opens` and "source ttyUSB0: up" lines.

# 25 s of hang-ups tells the two apart (10 set-ups at most; the control sent 29 in 30 s,
# docs/robustness.md) within the ~40 s of CI time the step may cost.
USB_HANG_UP_SPAN_S=25

# `backoff_constant NAME`: a RetryPolicy default from the header rimud was built with (the
# rimud-usb.toml source sets no retry keys), so the bound follows the code.
backoff_constant() {
  sed -n "s/^ *std::int64_t $1 = \([0-9]*\);.*/\1/p" "$SYSTEM_FILES/retry_backoff.hpp"
}

# The bound, from RetryBackoff: each failure waits twice the one before, from initial_ms up
# to max_ms, and without valid frames nothing forgives them. Every reopen follows at least
# one wait, and a failed open (the port not back yet) is one more failure with a longer
# wait, so r reopens take at least the sum of the first r waits (100 + 200 + ... + 3,200,
# then 5,000 each): USB_HANG_UP_MOST_OPENS is the first open plus the r that fit in the span.
# The re-enumeration (about a second) only makes it fewer. USB_HANG_UP_LEAST_OPENS: at the
# cap a reopen comes at least every max_ms plus a re-enumeration (well under another max_ms),
# so it keeps trying at least that often. Before issue 17 each open reset the backoff: the
# next retry came initial_ms after the hang-up, doubling only until the port was back.
usb_hang_up_bounds() {
  _initial=$(backoff_constant initial_ms); _max=$(backoff_constant max_ms)
  if [ -z "$_initial" ] || [ -z "$_max" ]; then
    fail bound "no initial_ms / max_ms in $SYSTEM_FILES/retry_backoff.hpp"
    return 1
  fi
  _span_ms=$((USB_HANG_UP_SPAN_S * 1000))
  USB_HANG_UP_MOST_OPENS=1; _waited=0; _wait=$_initial
  while [ $((_waited + _wait)) -le "$_span_ms" ]; do
    _waited=$((_waited + _wait)); USB_HANG_UP_MOST_OPENS=$((USB_HANG_UP_MOST_OPENS + 1))
    _wait=$((_wait * 2)); [ "$_wait" -gt "$_max" ] && _wait=$_max
  done
  USB_HANG_UP_LEAST_OPENS=$((_span_ms / (2 * _max)))
  USB_HANG_UP_BACKOFF="initial_ms $_initial, max_ms $_max"
}

# `sensor_states WATCH`: one line per HEALTH object: the states of sensors 1..7 and the
# slcan source's state (JSON keys are sorted: a sensor's "state" ends it, a source is error,
# level, name, state).
sensor_states() {
  awk '/"class":"HEALTH"/ {
    out = ""
    for (k = 1; k <= 7; k++) {
      s = $0; i = index(s, "\"id\":" k ",\"in_use\"")
      s = substr(s, i); j = index(s, "\"state\":\""); s = substr(s, j + 9)
      out = out (i > 0 ? substr(s, 1, index(s, "\"") - 1) : "?") " "
    }
    s = $0; i = index(s, "\"name\":\"ttyUSB0\",\"state\":\""); s = substr(s, i + 26)
    print out (i > 0 ? substr(s, 1, index(s, "\"") - 1) : "?")
  }' "$1"
}

usb_hang_up_within() { [ "$1" -ge "$USB_HANG_UP_LEAST_OPENS" ] && [ "$1" -le "$USB_HANG_UP_MOST_OPENS" ]; }
usb_hang_up_all_ok() { case "$1" in *"states=ok,ok,ok,ok,ok,ok,ok "*) return 0 ;; esac; return 1; }

# `usb_hang_up within|over`: the whole run and its checks.
usb_hang_up() {
  _expect=$1
  usb=/dev/ttyUSB0
  usb_hang_up_bounds || return 1
  if ! wait_for 30 test -c "$usb"; then
    fail adapter "no $usb after 30 s"
    return 1
  fi
  grep -v -E ' can0 107#' "$SYSTEM_FILES/healthy_static_60s.log" >can.log
  if [ "$_expect" = within ]; then
    host_request usb-serial-hang-up-after-setup within_bound "$USB_HANG_UP_SPAN_S" \
      "$USB_HANG_UP_LEAST_OPENS" "$USB_HANG_UP_MOST_OPENS"
  else
    host_request usb-serial-hang-up-after-setup over_bound "$USB_HANG_UP_SPAN_S" \
      $((USB_HANG_UP_MOST_OPENS + 1)) 1000000
  fi
  host_request usb-serial-play hangup-serial.slcan
  write_rimud_config rimud-usb.toml rimud.toml
  canplayer -I can.log "$VCAN=can0" &
  _player=$!; track "$_player"
  if ! start_rimud rimud.toml hangup; then
    rimud_failed_to_start hangup
    return 1
  fi
  start_watch watch.jsonl || fail watch "no HEALTH from rimuctl watch: $(cat watch.jsonl.err)"

  # Through the span, until node 7's lines arrive (the plug-in stayed, the host plays):
  # rimud must answer every request.
  _asked=0; _answered=0; _why=""; _t0=$(date +%s)
  while :; do
    _asked=$((_asked + 1))
    if rimuctl --socket "$RIMUD_SOCKET" --timeout 2 health --json >h.json 2>h.err; then
      _answered=$((_answered + 1))
    else
      _why="$(cat h.err)"
    fi
    if rimuctl --socket "$RIMUD_SOCKET" --timeout 2 stats --json >s.json 2>/dev/null &&
       [ "$(json_value s.json /nodes/6/samples)" -gt 0 ] 2>/dev/null; then
      break
    fi
    if [ $(($(date +%s) - _t0)) -gt $((USB_HANG_UP_SPAN_S + 60)) ]; then
      fail node7_lines "no node 7 samples $((USB_HANG_UP_SPAN_S + 60)) s after rimud started"
      break
    fi
    sleep 1
  done
  check answers_throughout "rimuctl health answered $_answered of $_asked while the adapter hung up${_why:+ ($_why)}" -- \
    [ "$_answered" = "$_asked" ]
  check still_running "rimud is the same process" -- kill -0 "$RIMUD_PID"
  # What reached the adapter: every open but the last (the plug-in that stayed) fell in the
  # span, and so did the attempts that failed after writing the set-up (the host unplugs the
  # moment it has it: the rest of the open, tcgetattr on, may then fail with EIO). Those are
  # the steps after the write in serial_slcan_source.cpp's try_open.
  _opens=$(json_value s.json /sources/1/opens)
  _ups=$(grep -c -E '^rimud: source [^ ]*ttyUSB0: up$' rimud-hangup.err)
  _late=$(grep -c -E '^rimud: source [^ ]*ttyUSB0: retrying \(.*(reading the terminal attributes|setting VMIN = 1|getting the descriptor|dup of the descriptor|adding the descriptor to the event loop) failed' rimud-hangup.err)
  check journal_counts_the_same "rimud's stderr says \"source ttyUSB0: up\" $_ups times, STATS opens $_opens" -- \
    [ "$_ups" = "$_opens" ]
  _span_opens=$((${_opens:-0} - 1 + _late))
  host_request usb-serial-hang-up-count host_counts_the_same "$_span_opens"
  _rate="$_span_opens set-ups sent in $USB_HANG_UP_SPAN_S s ($(awk -v n="$_span_opens" -v s="$USB_HANG_UP_SPAN_S" 'BEGIN { printf "%.1f", n * 60 / s }') a minute: $((_opens - 1)) opens and $_late opens failing after the set-up; STATS failures $(json_value s.json /sources/1/failures)), backoff $USB_HANG_UP_BACKOFF"
  if [ "$_expect" = within ]; then
    check opens_within_bound "$_rate: allowed $USB_HANG_UP_LEAST_OPENS..$USB_HANG_UP_MOST_OPENS" -- \
      usb_hang_up_within "$_span_opens"
  else
    check negative_control_over_bound "$_rate: the fixed backoff allows at most $USB_HANG_UP_MOST_OPENS" -- \
      [ "$_span_opens" -gt "$USB_HANG_UP_MOST_OPENS" ]
  fi

  check node7_back_ok "sensor 7 ok once the plug-in stayed" -- wait_for 30 health_is /sensors/6/state ok
  cp .health-now.json back.json
  _back=$(rimu-health-verdict summary back.json)
  check all_ok_after "every sensor ok then: $_back" -- usb_hang_up_all_ok "$_back"
  # The host's play ends within the step (its 600 lines all read), else it reports the guest gone.
  check node7_all_lines "node 7's 600 lines read once the plug-in stayed" -- wait_for 20 stats_at_least /nodes/6/samples 600
  stop_watch
  stop_rimud; _rc=$?
  check exit "rimud exited $_rc on SIGTERM" -- [ "$_rc" = 0 ]
  kill "$_player" 2>/dev/null

  # The hang-ups as the watcher saw them, up to sensor 7's first ok.
  sensor_states watch.jsonl | awk '{ print } $7 == "ok" { exit }' >states.txt
  _seven=$(awk '{ print $7 }' states.txt | sort -u | tr '\n' ' ')
  check node7_stale_not_faulty "sensor 7 while the adapter hung up: $_seven" -- \
    eval "! awk '\$7 != \"ok\" && \$7 != \"stale\" && \$7 != \"settling\"' states.txt | grep -q ."
  check node7_stale "sensor 7 stale with ttyUSB0 retrying" -- \
    eval "awk '\$7 == \"stale\" && \$8 == \"retrying\"' states.txt | grep -q ."
  # Nodes 1..6 are not judged on the hang-ups: never faulty, suspect or invalid from their
  # first all-ok object on. Their brief stale runs are the guest's CPU stalling (under TCG a
  # stall longer than the 30 ms stale window makes every node stale, and a long one restarts
  # a node's clock model: settling); counted, not failed.
  awk '{ ok = 1; for (k = 1; k <= 6; k++) if ($k != "ok") ok = 0 }
       ok { seen = 1 }
       seen { for (k = 1; k <= 6; k++) if ($k != "ok" && $k != "stale" && $k != "settling") { print; break } }' states.txt >others-bad.txt
  _first_ok=$(awk '$1 $2 $3 $4 $5 $6 == "okokokokokok" { print NR; exit }' states.txt)
  _blips=$(awk -v f="${_first_ok:-0}" 'NR > f && f > 0 { s = 0; for (k = 1; k <= 6; k++) if ($k != "ok") s = 1; if (s && !was) n++; was = s }
               END { print n + 0 }' states.txt)
  check others_unaffected "nodes 1..6 all ok from HEALTH object ${_first_ok:-none} of $(count_lines states.txt) on, then never faulty, suspect or invalid ($(count_lines others-bad.txt) objects$(head -n 1 others-bad.txt | sed 's/^/, first: /')); $_blips brief runs with one of them stale or settling (the guest stalling)" -- \
    eval "[ -n '$_first_ok' ] && [ ! -s others-bad.txt ]"
  keep_artifact watch.jsonl "usb-hang-up-$_expect.watch.jsonl"
  keep_artifact rimud-hangup.err "usb-hang-up-$_expect.rimud.err"
}
