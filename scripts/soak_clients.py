#!/usr/bin/env python3
"""The soak runs' client load on rimud's health socket (scripts/soak.sh, scripts/soak-live.sh).

Every second 16 connections that never send a byte, each held 1-8 s, and every 5 s an
operator's `rimuctl health`, which must be answered within --timeout s; until the process
WATCH_PID ends. Prints one summary line (with the slowest and the median answer's time),
then up to 20 refusals:

    soak_clients.py SOCKET RIMUCTL WATCH_PID --seed N --timeout S [--ready FIFO] [--forgive-end]
"""
import argparse
import os
import random
import socket
import subprocess
import time

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("path", metavar="SOCKET")
parser.add_argument("rimuctl", metavar="RIMUCTL")
parser.add_argument("pid", metavar="WATCH_PID", type=int, help="the load runs while this process does")
parser.add_argument("--seed", type=int, required=True, help="for the connections' hold times")
parser.add_argument("--timeout", required=True, help="rimuctl's --timeout for each health query, seconds")
parser.add_argument("--ready", help="a FIFO to write 'go' to once the first connections are open")
parser.add_argument("--forgive-end", action="store_true",
                    help="a failed query is a refusal only if WATCH_PID and the socket are still there 1 s later")
args = parser.parse_args()
path, rimuctl, pid, ready = args.path, args.rimuctl, args.pid, args.ready
rng = random.Random(args.seed)
held, opened, queries, answered, failures, took = [], 0, 0, 0, [], []


def alive():  # and not a zombie, which kill(pid, 0) cannot tell from a live process
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def release(ready):
    with open(ready, "w") as f:
        f.write("go\n")


while not os.path.exists(path) and alive():
    time.sleep(0.05)
tick = 0
while alive():
    now = time.monotonic()
    for s, until in [h for h in held if h[1] <= now]:
        s.close()
    held = [h for h in held if h[1] > now]
    for _ in range(16):
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            s.connect(path)
            held.append((s, now + rng.uniform(1, 8)))
            opened += 1
        except OSError:
            s.close()
    if ready:
        # The flight starts once the first connections are open, so that even a short one
        # has them.
        release(ready)
        ready = None
    if tick % 5 == 0:
        queries += 1
        sent = time.monotonic()
        r = subprocess.run([rimuctl, "--socket", path, "--timeout", args.timeout, "health", "--json"],
                           capture_output=True, text=True)
        if r.returncode == 0 and '"HEALTH"' in r.stdout:
            answered += 1
            took.append(time.monotonic() - sent)
        else:
            if args.forgive_end:
                # A query cut by the end of a replay (the socket closed, then removed) is not a
                # refusal; a rimud still serving a second later should have answered it.
                time.sleep(1)
            if not args.forgive_end or (alive() and os.path.exists(path)):
                failures.append(f"{time.strftime('%T')}: exit {r.returncode}: {r.stderr.strip()}")
    tick += 1
    time.sleep(1)
if ready:  # the watched process went before the first round: let the waiter go, the checks will say why
    release(ready)
took.sort()
slowest = f"{took[-1]:.3f}" if took else "-"
median = f"{took[len(took) // 2]:.3f}" if took else "-"
# soak.sh and soak-live.sh read the counts from this line: keep "refused N" last.
print(f"idle connections opened {opened}, health queries {queries}, answered {answered} (slowest {slowest} s, "
      f"median {median} s, rimuctl's start included), refused {len(failures)}")
for f in failures[:20]:
    print("refused:", f)
