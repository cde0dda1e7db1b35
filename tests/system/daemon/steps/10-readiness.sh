#!/bin/sh
# Issue 7: rimud started as systemd starts a Type=notify service: NOTIFY_SOCKET names a
# datagram socket (rimu-notify-listen, the manager's end), rimud says READY=1 with a STATUS=
# line from its own pid once its vcan0 source is open and the health socket listens; it
# answers there; SIGTERM ends it with STOPPING=1, exit 0 and the socket file removed.
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"

write_rimud_config rimud-vcan.toml rimud.toml
if ! start_rimud rimud.toml ready; then
  rimud_failed_to_start ready
  exit 1
fi
pass ready_notified "READY=1 via NOTIFY_SOCKET: $(grep -m1 '^STATUS=' notify-ready.log)"
check status_line "a STATUS= line came with READY=1" -- grep -q '^STATUS=.' notify-ready.log
sender=$(grep -m1 -B1 '^READY=1$' notify-ready.log | sed -n 's/^DATAGRAM pid=\([0-9-]*\).*/\1/p')
check sender_is_rimud "READY=1 came from rimud's pid $RIMUD_PID (SCM_CREDENTIALS: $sender)" -- [ "$sender" = "$RIMUD_PID" ]
check socket_listens "health socket is there once READY=1 is" -- test -S "$RIMUD_SOCKET"
check receiving_on_vcan0 "rimud's CAN_RAW socket is bound to $VCAN" -- receivers_at_least "$VCAN" 1

if rimuctl --socket "$RIMUD_SOCKET" health --json >health.json 2>health.err; then
  pass health_answers "$(rimu-health-verdict summary health.json)"
else
  fail health_answers "rimuctl health --json: $(cat health.err)"
fi
expect_source_up() { [ "$(json_value health.json /bus/sources/0/state)" = up ]; }
check source_up "HEALTH bus.sources[0] (vcan0) is up" -- expect_source_up
check seven_sensors "HEALTH has 7 sensors" -- [ "$(json_value health.json /sensors/6/id)" = 7 ]

stop_rimud; rc=$?
check sigterm_exit_0 "SIGTERM: rimud exited $rc" -- [ "$rc" = 0 ]
check stopping_notified "STOPPING=1 sent on SIGTERM" -- grep -q '^STOPPING=1$' notify-ready.log
check socket_removed "health socket removed at exit" -- test ! -e "$RIMUD_SOCKET"
sed 's/^/  notify: /' notify-ready.log
