#!/bin/bash
# Check 2: the watchdog. rimud sends WATCHDOG=1 from its epoch loop; stopped with SIGSTOP it
# sends nothing, and systemd must kill it and start a new one within WatchdogSec (+ RestartSec
# and a margin for the emulated machine). The controls, rimud left alone outliving WatchdogSec,
# are in 05-silent-bus (no frames) and 40-scenario-and-stop (frames).
. "$SYSTEM_STEP_LIB"
log="$SYSTEM_FILES/scenario.log"

systemctl is-active --quiet rimud.service || systemctl start rimud.service
watchdog="$(prop rimud.service WatchdogUSec)"
expect watchdog_sec 10s "$watchdog" "rimud.service WatchdogUSec"
expect restart_sec 2s "$(prop rimud.service RestartUSec)" "rimud.service RestartUSec"
watchdog_s=10 restart_s=2

# Frames flowing (the scenario log, looped, for the rest of the step), so that rimud is
# sending keep-alives from its epochs when it is stopped. 40-scenario-and-stop has the
# control: 12 s of frames without a restart.
canplayer -l i -I "$log" vcan0=can0 2>canplayer.err &
track $!
sleep 2

# Stopped: no more keep-alives.
pid="$(rimud_pid)"; restarts="$(prop rimud.service NRestarts)"
stopped_at=$(now_s)
kill -STOP "$pid"
limit_s=$((watchdog_s + restart_s + 15))
# Waits for both a new MainPID and the unit active again (it may be activating a moment).
restarted() { main_pid_differs "$pid" && is_state rimud.service active; }
took=""
wait_for "$limit_s" restarted && took="$(elapsed_since "$stopped_at")"
new_pid="$(rimud_pid)"
new_process=no
[ -n "$new_pid" ] && [ "$new_pid" != 0 ] && [ "$new_pid" != "$pid" ] && new_process=yes
expect restarted_with_new_pid yes "$new_process" "a new main process: MainPID $pid -> $new_pid"
expect_at_most restarted_within_limit "${took:-}" "$limit_s" "seconds from SIGSTOP until a new rimud was active (WatchdogSec $watchdog_s s + RestartSec + 15 s: rimud itself takes 1-5 s to start under TCG)"
expect nrestarts_grew "$((restarts + 1))" "$(prop rimud.service NRestarts)" "NRestarts"
expect active_again active "$(systemctl is-active rimud.service)" "is-active after the restart"
journalctl --no-pager -u rimud.service -o cat --since "-2min" >journal.txt 2>&1
check journal_watchdog_timeout "systemd logged the watchdog timeout" -- grep -q "Watchdog timeout" journal.txt
check journal_result_watchdog "and the result 'watchdog'" -- grep -q "Failed with result 'watchdog'" journal.txt
grep -E "Watchdog|result|Scheduled restart|Killing" journal.txt | sed 's/^/journal| /' | tail -n 6
