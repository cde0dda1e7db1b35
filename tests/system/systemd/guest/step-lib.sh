# Helpers for the systemd guest's steps (bash). A step starts with
#   . "$SYSTEM_STEP_LIB"
# and has $VCAN (vcan0, made by rimud-vcan@vcan0.service), $SYSTEM_FILES (the --file files),
# $SHARED_DIR (for files a later step reads), $STEP_NAME and its working directory $STEP_DIR.

# One check: `pass NAME DETAIL...` / `fail NAME DETAIL...` print RESULT <step>:<NAME> ...
pass() { local n="$1"; shift; printf 'RESULT %s:%s PASS %s\n' "$STEP_NAME" "$n" "$*"; }
fail() { local n="$1"; shift; printf 'RESULT %s:%s FAIL %s\n' "$STEP_NAME" "$n" "$*"; STEP_FAILED=1; }
STEP_FAILED=0

# `check NAME DETAIL -- COMMAND...`: PASS when COMMAND succeeds.
check() {
  local n="$1" d="$2"; shift 2; [ "$1" = "--" ] && shift
  if "$@"; then pass "$n" "$d"; else fail "$n" "$d (failed: $*)"; fi
}

# `expect NAME WANT GOT [WHAT]`: PASS when GOT is WANT. With rimud.corrupt_expected=1 on the
# kernel command line WANT's last character is changed first, so every expect fails: the
# proof that they can.
expect() {
  local n="$1" want="$2" got="$3" what="${4:-}"
  if [ "${RIMUD_CORRUPT_EXPECTED:-0}" = 1 ]; then
    local last="${want: -1}"
    want="${want%?}$([ "$last" = x ] && echo y || echo x)"
  fi
  if [ "$got" = "$want" ]; then pass "$n" "${what:+$what: }'$got'"; else fail "$n" "${what:+$what: }expected '$want', got '$got'"; fi
}

# `expect_at_most NAME VALUE LIMIT WHAT`: PASS when the number VALUE <= LIMIT (corrupted: the
# limit is taken as VALUE - 1).
expect_at_most() {
  local n="$1" v="$2" limit="$3" what="$4"
  [ "${RIMUD_CORRUPT_EXPECTED:-0}" = 1 ] && limit=$(awk -v v="$v" 'BEGIN { print v - 1 }')
  if awk -v v="$v" -v l="$limit" 'BEGIN { exit !(v != "" && v + 0 <= l + 0) }'; then
    pass "$n" "$what: $v (limit $limit)"
  else
    fail "$n" "$what: ${v:-<none>}, above the limit $limit"
  fi
}

# A unit's property, as systemctl show gives it.
prop() { systemctl show -p "$2" --value "$1"; }
rimud_pid() { prop rimud.service MainPID; }

# Seconds since boot, as a decimal (for durations measured in the guest).
now_s() { local t _; read -r t _ </proc/uptime; echo "$t"; }
elapsed_since() { awk -v a="$1" -v b="$(now_s)" 'BEGIN { printf "%.2f", b - a }'; }

# `wait_for SECONDS COMMAND...`: polls COMMAND every 0.1 s; non-zero when time runs out.
wait_for() {
  local limit=$(( $1 * 10 )) i=0; shift
  while ! "$@" 2>/dev/null; do
    i=$((i + 1))
    [ "$i" -ge "$limit" ] && return 1
    sleep 0.1
  done
  return 0
}
is_state() { [ "$(systemctl is-active "$1")" = "$2" ]; }
main_pid_differs() { local p; p="$(rimud_pid)"; [ "$p" != 0 ] && [ "$p" != "$1" ]; }

# The candump frames (ID#DATA) of a log, one a line.
frames_of() { awk '/^\(/ { print $3 }' "$1"; }

# Background helpers a step starts are killed when it ends; a failed check fails the step.
STEP_PIDS=""
track() { STEP_PIDS="$STEP_PIDS $1"; }
end_step() {
  for p in $STEP_PIDS; do kill "$p" 2>/dev/null; done
  [ "$STEP_FAILED" = 0 ] || exit 1
}
trap end_step EXIT
