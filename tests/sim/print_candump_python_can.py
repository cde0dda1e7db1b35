#!/usr/bin/python3
"""Prints each frame of a candump log as python-can's CanutilsLogReader sees it, one a line:
time channel id extended remote fd brs dlc data, or "time ERROR" for what it calls an error frame.
Used by tests/sim/python_can_test.cpp to compare python-can's reading with the project's."""
import sys

import can

for m in can.CanutilsLogReader(sys.argv[1]):
    if m.is_error_frame:
        print("%.6f ERROR" % m.timestamp)
        continue
    data = m.data.hex().upper() if m.data else ""
    print("%.6f %s %X %d %d %d %d %d %s" % (m.timestamp, m.channel, m.arbitration_id, m.is_extended_id,
                                           m.is_remote_frame, m.is_fd, m.bitrate_switch, m.dlc, data))
