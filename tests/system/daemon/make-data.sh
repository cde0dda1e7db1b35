#!/bin/sh
# The logs the system_daemon steps play, made at build time by rimu-sim from the scenario
# library (tests/scenarios/), cut to the shortest length that still shows each truth: TCG
# and the sanitizer build are slow, and the guest plays them at real time.
#
#   make-data.sh RIMU_SIM SCENARIO_DIR OUT_DIR
#
# For each scenario: NAME.log (candump, interface can0), NAME.truth.json, NAME.slcan. Also:
#   mixed-can.log        bias_single's frames of nodes 1..6 (canplayer on vcan0)
#   mixed-serial.slcan   bias_single's slcan lines of node 7 (the host, into ttyS1)
#   replug-can.log       healthy_static_15s's frames of nodes 1..6 (USB serial replug step:
#                        3 s before the unplug, an outage as long as the guest's checks
#                        take, then enough for node 7 to settle again)
#   replug-serial.slcan  healthy_static_15s's slcan lines of node 7
#   hangup-serial.slcan  its first 6 s of node 7's lines (the hang-up step: node 7 ok again
#                        once the plug-in stays, 2 s settling and a few seconds judged)
#   slcan-acks.txt       the adapter's three CR answers to C, S8, O
set -eu
sim="$1"; scenarios="$2"; out="$3"
mkdir -p "$out"

# name  seconds  why that long
#   healthy_static       4   FDI starts after the 2 s clock settling; 2 s of verdicts
#   bias_single          7   onset 5 s, detectable by 5.5 s, isolated within 1 s of that
#   double_78_same_sign  8   onset 6 s, both isolated by 7.5 s
#   dropout_temporary    9   node 1 silent 5..7 s; 2 s to come back ok
#   healthy_static_10s  10   the down/up and SIGKILL steps cut it in parts
#   healthy_static_15s  15   the USB serial replug step (below)
#   healthy_static_60s  60   the clock step step: 30 s busy, the silent checks, 4 s more
#   healthy_static_572hz 10  system_power_cut's slow disk: 7 nodes x 572 Hz = 4,004 frames/s
make() {
  "$sim" "$scenarios/$1.toml" --duration-s "$3" -o "$out/$2.log" --truth "$out/$2.truth.json" \
    --slcan "$out/$2.slcan" --slcan-timestamps
}
make healthy_static healthy_static 4
make bias_single bias_single 7
make double_78_same_sign double_78_same_sign 8
make dropout_temporary dropout_temporary 9
make healthy_static healthy_static_10s 10
make healthy_static healthy_static_15s 15
make healthy_static healthy_static_60s 60
"$sim" "$scenarios/healthy_static.toml" --duration-s 10 --rate-hz 572 -o "$out/healthy_static_572hz.log"

# Serial carries node 7 only: 100 lines/s of 26 characters is 23 % of 115200 baud. Under
# TCG each received byte costs the guest two emulated port reads; two nodes (45 %) fell
# behind on a loaded host (492 of 1400 lines read in 11 s).
grep -v -E ' can0 107#' "$out/bias_single.log" >"$out/mixed-can.log"
tr '\r' '\n' <"$out/bias_single.slcan" | grep -E '^t107' | tr '\n' '\r' >"$out/mixed-serial.slcan"
grep -v -E ' can0 107#' "$out/healthy_static_15s.log" >"$out/replug-can.log"
tr '\r' '\n' <"$out/healthy_static_15s.slcan" | grep -E '^t107' | tr '\n' '\r' >"$out/replug-serial.slcan"
head -c "$((600 * 26))" "$out/replug-serial.slcan" >"$out/hangup-serial.slcan"
printf '\r\r\r' >"$out/slcan-acks.txt"
[ -s "$out/mixed-can.log" ] && [ -s "$out/mixed-serial.slcan" ] && [ -s "$out/replug-serial.slcan" ] &&
  [ -s "$out/hangup-serial.slcan" ]
