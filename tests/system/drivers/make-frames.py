#!/usr/bin/python3
"""Makes the frames the driver steps put on vcan0 and ttyS1, straight from protocol.md and
sharing no code with the C++ codec, so that a capture which matches them shows our driver
and decoder agree with the datasheet, not merely with themselves.

    make-frames.py OUT_DIR

writes
    samples.log           140 sample frames (7 nodes x 20 samples at 100 Hz), candump -l format
    frames.log            the same plus frames that are not samples: RTR, wrong DLC, unknown
                          and extended identifiers, a CAN FD frame, an error frame
    expected-samples.txt  what samples.log must decode to, in rimu-frame-capture's --samples
                          format without the source field
    slcan-feed.txt        what an slcan adapter would send for them: three OK replies (to C,
                          S8, O), the first half without timestamps, one malformed line, an RTR
                          and an extended frame, the second half with 4-digit timestamps
    slcan-expected.log    the frames slcan-feed.txt carries, candump -l format
Deterministic: the same files every run.
"""

import math
import os
import random
import struct
import sys

NODES = 7
SAMPLES = 20
RATE_HZ = 100.0
BASE_ID = 0x100
CONE_HALF_ANGLE_DEG = 54.74
LSB_MPS2 = 1e-6
NO_MEASUREMENT = -2**31
NODE_CLOCK_MODULUS_US = 1 << 24
START_S = 1700000000.0
SATURATED, SELF_TEST_FAILED, OVER_TEMPERATURE = 1, 2, 4   # byte 7 bits 4..6, shifted down


def axis(k):
    a = math.radians(CONE_HALF_ANGLE_DEG)
    t = 2.0 * math.pi * (k - 1) / NODES
    return (math.sin(a) * math.cos(t), math.sin(a) * math.sin(t), math.cos(a))


def specific_force(t_s):
    # Gravity plus a slow sway: realistic magnitudes, different on every node.
    return (0.05 * math.sin(2 * math.pi * 1.0 * t_s), -0.03 * math.cos(2 * math.pi * 0.5 * t_s), 9.80665)


def candump_line(time_us, interface, frame_text):
    return f"({time_us // 1_000_000:010d}.{time_us % 1_000_000:06d}) {interface} {frame_text}\n"


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: make-frames.py OUT_DIR")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    rng = random.Random(20240607)

    nodes = []
    for k in range(1, NODES + 1):
        nodes.append({
            "k": k,
            "clock_offset_us": rng.randrange(NODE_CLOCK_MODULUS_US),
            "drift_ppm": rng.uniform(-100.0, 100.0),
            "phase_us": rng.randrange(10_000),
            "counter0": rng.randrange(16),
        })
    # Node 4's clock wraps (mod 2^24) in the middle of the run.
    nodes[3]["clock_offset_us"] = NODE_CLOCK_MODULUS_US - 95_000

    samples = []  # (host_time_us, can_id, data bytes, expected line)
    for i in range(SAMPLES):
        for n in nodes:
            k = n["k"]
            t_us = round(i * 1e6 / RATE_HZ) + n["phase_us"]
            x = specific_force(t_us * 1e-6)
            h = axis(k)
            raw = round(sum(h[j] * x[j] for j in range(3)) / LSB_MPS2)
            status = 0
            if (k, i) == (3, 5):
                status |= SATURATED
            if (k, i) == (2, 7):
                status |= OVER_TEMPERATURE
            if (k, i) == (5, 12):
                status |= SELF_TEST_FAILED
            if (k, i) == (6, 10):
                raw = NO_MEASUREMENT
            node_time = int(n["clock_offset_us"] + t_us * (1.0 + n["drift_ppm"] * 1e-6)) % NODE_CLOCK_MODULUS_US
            counter = (n["counter0"] + i) % 16
            data = struct.pack("<i", raw) + node_time.to_bytes(3, "little") + bytes([counter | (status << 4)])
            host_us = round(START_S * 1e6) + t_us + 300  # 0.3 ms to reach the host
            force = "none" if raw == NO_MEASUREMENT else "%.6f" % (raw * LSB_MPS2)
            expected = f"sample node={k} force_mps2={force} node_time_us={node_time} counter={counter} status={status}\n"
            samples.append((host_us, BASE_ID + k, data, expected))
    samples.sort(key=lambda s: s[0])

    def sample_text(s):
        return f"{s[1]:03X}#{s[2].hex().upper()}"

    with open(os.path.join(out, "samples.log"), "w") as f:
        for s in samples:
            f.write(candump_line(s[0], "can0", sample_text(s)))
    with open(os.path.join(out, "expected-samples.txt"), "w") as f:
        for s in samples:
            f.write(s[3])

    # Not samples, each of a kind protocol.md says can share the bus; candump -l spelling.
    extras = {
        10: "101#R",                                               # RTR on a node's identifier
        25: "102#01020304",                                        # a node's identifier, DLC 4
        40: "200#1122334455667788",                                # nobody's identifier
        55: "12345678#DEADBEEF",                                   # 29-bit identifier
        70: "103##1" + "00112233445566778899AABBCCDDEEFF",         # CAN FD, bit rate switch
        85: "20000004#0004000000000000",                           # error frame: RX warning
    }
    with open(os.path.join(out, "frames.log"), "w") as f:
        for i, s in enumerate(samples):
            if i in extras:
                between_us = (samples[i - 1][0] + s[0]) // 2  # keeps the log in time order
                f.write(candump_line(between_us, "can0", extras[i]))
            f.write(candump_line(s[0], "can0", sample_text(s)))

    half = len(samples) // 2
    feed = ["\r", "\r", "\r"]
    expected = []
    for s in samples[:half]:
        feed.append(f"t{s[1]:03X}8{s[2].hex().upper()}\r")
        expected.append(candump_line(s[0], "ttyS1", sample_text(s)))
    feed.append("t1018NOTHEX00112233445566\r")                    # dropped: bad hex
    feed.append("r1010\r")
    expected.append(candump_line(samples[half][0] - 20, "ttyS1", "101#R"))
    feed.append("T123456784DEADBEEF\r")
    expected.append(candump_line(samples[half][0] - 10, "ttyS1", "12345678#DEADBEEF"))
    for s in samples[half:]:
        stamp_ms = (s[0] // 1000) % 60000
        feed.append(f"t{s[1]:03X}8{s[2].hex().upper()}{stamp_ms:04X}\r")
        expected.append(candump_line(s[0], "ttyS1", sample_text(s)))
    with open(os.path.join(out, "slcan-feed.txt"), "w", newline="") as f:
        f.write("".join(feed))
    with open(os.path.join(out, "slcan-expected.log"), "w") as f:
        f.write("".join(expected))


if __name__ == "__main__":
    main()
