#!/usr/bin/env bash
# system_daemon_replay_agreement: the offline and the online paths must agree. For each
# scenario the guest's live vcan run left (system_daemon's artifacts), on the host:
#   replay     `rimud --replay LOG --speed max` of the scenario's log ends in the health
#              the live run ended in (every sensor's state, the isolated sensors)
#   recording  the same for rimud's own recording of that live run (the frames with the
#              guest kernel's timestamps, as rimud received them)
# Both sides are taken as the step took the live one: the last HEALTH before a trailing run
# with stale sensors. Live that run is the silence after the log; a recording's kernel
# timestamps carry the guest's TCG stalls (bursts after a gap), so its replay can end on an
# epoch the deadline emitted just before the last burst, with nodes stale.
#   truth      and that health is the scenario truth's
# With --mixed CONFIG NAME: the recording of step 50's mixed run (vcan0 and ttyS1 frames,
# NAME.mixed.frames.log) replayed with that run's configuration ends in its live health.
#
#   replay-agreement.sh --rimud BIN --verdict BIN --config TOML --data DIR --artifacts DIR
#                       --work-dir DIR [--mixed CONFIG NAME] SCENARIO...
#
# RIMUD_SYSTEM_CORRUPT_EXPECTED=1 changes the expected side of every check (all must fail).
set -uo pipefail
rimud=""; verdict_bin=""; config=""; data=""; artifacts=""; work=""; scenarios=()
mixed_config=""; mixed_name=""
while (($#)); do
  case "$1" in
    --rimud) rimud="$2"; shift 2 ;;
    --verdict) verdict_bin="$2"; shift 2 ;;
    --config) config="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    --artifacts) artifacts="$2"; shift 2 ;;
    --work-dir) work="$2"; shift 2 ;;
    --mixed) mixed_config="$2"; mixed_name="$3"; shift 3 ;;
    -*) echo "replay-agreement: unknown option '$1'" >&2; exit 2 ;;
    *) scenarios+=("$1"); shift ;;
  esac
done
if [[ -z $rimud || -z $verdict_bin || -z $config || -z $data || -z $artifacts || -z $work || ${#scenarios[@]} -eq 0 ]]; then
  echo "replay-agreement: --rimud, --verdict, --config, --data, --artifacts, --work-dir and scenarios are required" >&2
  exit 2
fi
mkdir -p "$work"
corrupt=()
[[ ${RIMUD_SYSTEM_CORRUPT_EXPECTED:-0} != 0 && -n ${RIMUD_SYSTEM_CORRUPT_EXPECTED:-} ]] && corrupt=(--corrupt-expected)
passed=0; failed=0
result() {  # NAME PASS|FAIL DETAIL
  echo "RESULT $1 $2 $3"
  if [[ $2 == PASS ]]; then passed=$((passed + 1)); else failed=$((failed + 1)); fi
}
judge() {  # NAME MODE EXPECTED ACTUAL
  local out
  if out="$("$verdict_bin" "$2" "$3" "$4" "${corrupt[@]}" 2>&1)"; then
    result "$1" PASS "$out"
  else
    result "$1" FAIL "$(basename "$4") against $(basename "$3"): $(tr '\n' ';' <<<"$out")"
  fi
}
# `replay NAME LOG [CONFIG]`: rimud --replay's output in $work/NAME.jsonl, its final health (above)
# in $work/NAME.final.json.
replay() {
  if ! "$rimud" --replay "$2" --speed max --config "${3:-$config}" >"$work/$1.jsonl" 2>"$work/$1.err"; then
    result "$1" FAIL "rimud --replay $2 failed: $(tail -n 3 "$work/$1.err" | tr '\n' ' ')"
    return 1
  fi
  if ! "$verdict_bin" before-silence "$work/$1.jsonl" --or-last >"$work/$1.final.json" 2>>"$work/$1.err"; then
    result "$1" FAIL "no final health in rimud --replay $2: $(tail -n 1 "$work/$1.err")"
    return 1
  fi
}

for name in "${scenarios[@]}"; do
  live="$artifacts/$name.final.json"
  if [[ ! -f $live ]]; then
    result "$name:live" FAIL "no $live: the guest's live run of $name left no final health (see system_daemon)"
    continue
  fi
  judge "$name:truth" truth "$data/$name.truth.json" "$live"
  replay "$name.replay" "$data/$name.log" && judge "$name:replay" same "$live" "$work/$name.replay.final.json"
  if [[ -f $artifacts/$name.frames.log ]]; then
    replay "$name.recording" "$artifacts/$name.frames.log" &&
      judge "$name:recording" same "$live" "$work/$name.recording.final.json"
  else
    result "$name:recording" FAIL "no $artifacts/$name.frames.log (rimud's recording of the live run)"
  fi
done
if [[ -n $mixed_name ]]; then
  live="$artifacts/$mixed_name.mixed.final.json"
  recording="$artifacts/$mixed_name.mixed.frames.log"
  if [[ -f $live && -f $recording ]]; then
    replay "$mixed_name.mixed.recording" "$recording" "$mixed_config" &&
      judge "$mixed_name:mixed_recording" same "$live" "$work/$mixed_name.mixed.recording.final.json"
  else
    result "$mixed_name:mixed_recording" FAIL "no $live or $recording (step 50 of system_daemon)"
  fi
fi
echo "system_daemon_replay_agreement: $passed passed, $failed failed"
[[ $failed == 0 && $passed -gt 0 ]]
