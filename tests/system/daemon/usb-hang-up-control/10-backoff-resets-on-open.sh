#!/bin/sh
# The negative control of system_daemon's 80-usb-serial-hang-up: the same run with
# rimud-backoff-resets-on-open (the backoff forgiven by every open, as before issue 17),
# whose opens must exceed the bound the real rimud stays within. CTest
# system_usb_hang_up_control, only under `ctest -C control` (docs/system-test.md).
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
. "$SYSTEM_FILES/usb-hang-up-lib.sh"
RIMUD_BIN=rimud-backoff-resets-on-open
usb_hang_up over
