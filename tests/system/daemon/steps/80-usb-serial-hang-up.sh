#!/bin/sh
# Issue 17 item 6, docs/robustness.md "a serial adapter that opens and hangs up at once": node
# 7's USB slcan adapter hangs up right after every set-up for 25 s (the host unplugs it 0.3 s
# after it has seen C\rS8\rO\r and plugs it back 0.2 s later). rimud's reopens stay within
# what its backoff allows (the bound is derived from retry_backoff.hpp in usb-hang-up-lib.sh),
# it keeps trying, answers throughout, node 7 is stale (never faulty) meanwhile and ok once a
# plug-in stays, nodes 1..6 are unaffected. The negative control (the backoff reset by every
# open) is usb-hang-up-control/ (docs/system-test.md).
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
. "$SYSTEM_FILES/usb-hang-up-lib.sh"
usb_hang_up within
