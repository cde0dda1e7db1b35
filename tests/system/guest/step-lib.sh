# Helpers for guest steps (busybox sh). A step starts with
#   . "$SYSTEM_STEP_LIB"
# and has: $VCAN (vcan0, up, CAN FD capable), $SERIAL_TTY (/dev/ttyS1, a 16550 whose far end
# is the host), $SYSTEM_FILES (the --file files), our binaries on PATH, $STEP_NAME, and a
# fresh working directory $STEP_DIR as its cwd.

# Debian's busybox sh prefers its own applets to PATH; busybox's ip lacks -d and CAN details.
ip() { /bin/ip "$@"; }

# One check: `pass NAME DETAIL...` / `fail NAME DETAIL...` print RESULT <step>:<NAME> ...
# (printf, not echo: details may hold backslashes).
pass() { _n="$1"; shift; printf 'RESULT %s:%s PASS %s\n' "$STEP_NAME" "$_n" "$*"; }
fail() { _n="$1"; shift; printf 'RESULT %s:%s FAIL %s\n' "$STEP_NAME" "$_n" "$*"; STEP_FAILED=1; }
STEP_FAILED=0

# `check NAME DETAIL -- COMMAND...`: PASS when COMMAND succeeds.
check() {
  _n="$1"; _d="$2"; shift 2; [ "$1" = "--" ] && shift
  if "$@"; then pass "$_n" "$_d"; else fail "$_n" "$_d (failed: $*)"; fi
}

# A request to the host runner (see run-guest.py): HOST serial-expect ..., HOST serial-send ...
host_request() { printf 'HOST %s\n' "$*"; }

# `wait_for SECONDS COMMAND...`: polls COMMAND every 0.1 s; non-zero when time runs out.
# COMMAND's arguments are expanded once, by the caller: poll a condition that changes with
# one of the predicates below (receivers_at_least, lines_at_least, matches_at_least), not
# with [ "$(...)" ... ].
wait_for() {
  _limit=$(( $1 * 10 )); shift
  _i=0
  while ! "$@" 2>/dev/null; do
    _i=$((_i + 1))
    [ "$_i" -ge "$_limit" ] && return 1
    sleep 0.1
  done
  return 0
}

# Background helpers the step starts are killed when it exits, however it exits.
STEP_PIDS=""
track() { STEP_PIDS="$STEP_PIDS $1"; }
cleanup_step() {
  for _p in $STEP_PIDS; do kill "$_p" 2>/dev/null; done
}
trap cleanup_step EXIT

# Lines in a file (0 when it does not exist).
count_lines() { [ -f "$1" ] && wc -l <"$1" | tr -d ' ' || echo 0; }

# The frames of a candump log, one a line, as two captures of the same bus must agree on
# them: `frames_of LOG` gives ID#DATA, `stamped_frames_of LOG` "(time) ID#DATA" (interface
# names may differ). CAN FD flags are compared without CANFD_FDF (0x04): Linux 6.x sets it on
# every FD frame it delivers and candump 2020.11 prints it ("##5"), while our log writer
# prints only BRS and ESI ("##1"); the frame is the same.
_frames_awk() {
  awk -v stamped="$1" '
    /^\(/ {
      f = $3
      i = index(f, "##")
      if (i > 0) {
        m = index("4567CDEF", substr(f, i + 2, 1))
        if (m > 0) f = substr(f, 1, i + 1) substr("012389AB", m, 1) substr(f, i + 3)
      }
      print (stamped ? $1 " " f : f)
    }' "$2"
}
frames_of() { _frames_awk 0 "$1"; }
stamped_frames_of() { _frames_awk 1 "$1"; }

# `compare_lines NAME EXPECTED ACTUAL WHAT`: one check that two files hold the same lines in
# the same order. With rimud.corrupt_expected=1 on the kernel command line the expected
# side's first line has its last character changed, so every such check must fail: the
# proof that they can.
compare_lines() {
  if [ "${RIMUD_CORRUPT_EXPECTED:-0}" = 1 ]; then
    awk 'NR == 1 { d = substr($0, length($0)); $0 = substr($0, 1, length($0) - 1) (d == "0" ? "1" : "0") } { print }' "$2" >"$1.expected"
  else
    cp "$2" "$1.expected"
  fi
  _e=$(count_lines "$1.expected"); _a=$(count_lines "$3")
  if [ "$_a" -gt 0 ] && cmp -s "$1.expected" "$3"; then
    pass "$1" "$_a $4, identical"
  else
    _diff=$(diff "$1.expected" "$3" | grep '^[-+][^-+]' | head -n 4 | tr '\n' ' ')
    fail "$1" "expected $_e $4, got $_a; first differences: $_diff"
  fi
}

# `compare_frames NAME EXPECTED_LOG ACTUAL_LOG`: same frames (ID#DATA), same order.
compare_frames() {
  frames_of "$2" >"$1.want"; frames_of "$3" >"$1.got"
  compare_lines "$1" "$1.want" "$1.got" "frames ($(basename "$3") against $(basename "$2"))"
}

# `compare_stamped_frames NAME EXPECTED_LOG ACTUAL_LOG`: same frames with the same timestamps.
compare_stamped_frames() {
  stamped_frames_of "$2" >"$1.want"; stamped_frames_of "$3" >"$1.got"
  compare_lines "$1" "$1.want" "$1.got" "timestamped frames ($(basename "$3") against $(basename "$2"))"
}

# `expect_field NAME FILE WORD KEY VALUE`: one check that KEY=VALUE on FILE's WORD line.
expect_field() {
  _v=$(field "$2" "$3" "$4")
  if [ "$_v" = "$5" ]; then pass "$1" "$3 $4=$_v"; else fail "$1" "$3 $4=${_v:-<missing>}, expected $5"; fi
}

# `background_wait PID SECONDS`: waits for a background job, killing it when it outlives
# SECONDS; returns its exit status (137 when killed).
background_wait() {
  if ! wait_for "$2" eval "! kill -0 $1"; then kill -9 "$1" 2>/dev/null; fi
  wait "$1"
}

# `field FILE WORD KEY`: the value of KEY=... on the first line of FILE starting with WORD
# (the capture's status/summary/decoded/end lines). Values without spaces only.
field() {
  awk -v w="$2" -v k="$3" '$1 == w { for (i = 2; i <= NF; i++) if (index($i, k "=") == 1) { print substr($i, length(k) + 2); exit } }' "$1"
}

# `receivers_on IFACE`: how many CAN_RAW sockets are bound to IFACE without filters; a
# capture or candump is ready to receive once it shows up here.
receivers_on() {
  awk -v dev="$1" '$1 == dev { n++ } END { print n + 0 }' /proc/net/can/rcvlist_all 2>/dev/null
}

# Predicates for wait_for.
receivers_at_least() { [ "$(receivers_on "$1")" -ge "$2" ]; }
lines_at_least() { [ "$(count_lines "$1")" -ge "$2" ]; }
matches_at_least() { [ "$(grep -c -- "$2" "$1" 2>/dev/null)" -ge "$3" ]; }
