#!/usr/bin/env python3
"""Issue 14's real-flight figures (docs/fdi.md, "Real flight dynamics"), by replay.

Each run is rimu-sim flying one of tests/scenarios/flights/ (the EuRoC flights, looped for long
runs, a fresh seed each time) into `rimud --replay --speed max`; the HEALTH lines (one per
change) say which sensor was isolated (-> faulty) or suspected (-> suspect) and when.

  healthy   false isolations and suspect episodes per flight-hour, per rate/bandwidth
  faults    detection and latency of each fault scenario (8 sigma within 1 s, 5 within 2 s)
  hour      the one-hour 1 kHz / 80 Hz healthy flight: isolations and suspect episodes
  fd        the per-epoch FD/sigma^2 of a healthy flight against chi-square(4), a gnuplot PNG
  latches   (not in the default set) every false isolation of the healthy flights, in process by
            rimu-flight-latches (tests/scenarios/flight_latches.cpp: rimud's pipeline): which path,
            when, how many epochs, the fault magnitude per epoch over the isolating window, and
            the simulator's truth: the alignment's true error over it (z = error / stated sigma)
  check     (CTest flight.stat.*) a few flight-minutes of each healthy flight; exit 1 on any
            false isolation

Called by scripts/flight-figures.sh, which says the options.
"""

import argparse
import datetime
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

HEALTHY = [(100, 10), (100, 25), (200, 40), (1000, 80)]
FLIGHTS = ["mh03", "v103"]
FLIGHT_LENGTH_S = {"mh03": 135.0, "v103": 107.0}
FAULT_KINDS = ["bias_5sigma", "bias_8sigma", "double_124_same_sign", "double_124_opposite_sign",
               "double_78_same_sign", "double_78_opposite_sign", "stuck", "ramp", "noise", "landing_bias"]
FAULT_RATES = [(100, 10), (200, 40)]
SIGMA = 0.01  # the scenarios' and rimud's default sensor sigma, m/s^2
BEGIN = "<!-- flight-figures:begin (scripts/flight-figures.sh writes this part; do not edit) -->"
END = "<!-- flight-figures:end -->"
# For the FD figure: rimud computing its per-epoch parity as always but never latching (a
# threshold no epoch reaches, persistence over the longest window, no bias_drift), so every
# epoch of the flight has all seven sensors in use and the distribution is the whole flight's.
OBSERVER = ("[fdi]\ndetector = \"epsa\"\nfalse_alarm_probability = 1e-300\npersistence_k = 64\npersistence_n = 64\n"
            "bias_limit_mps2 = 1000\n")
FD_FLIGHTS = [(100, 10), (200, 40), (1000, 80)]


class Tools:
    def __init__(self, args):
        self.sim = os.path.join(args.build, "tools/sim/rimu-sim")
        self.rimud = os.path.join(args.build, "daemon/rimud")
        self.latches = os.path.join(args.build, "tests/scenarios/rimu-flight-latches")
        self.scenarios = os.path.join(args.source, "tests/scenarios/flights")
        self.env = dict(os.environ, RIMU_REAL_DATA_DIR=args.real_data)
        self.work = tempfile.mkdtemp(prefix="rimu-flight-figures-")
        for exe in (self.sim, self.rimud):
            if not os.access(exe, os.X_OK):
                sys.exit(f"flight-figures: {exe} is not built (cmake --build BUILD --target rimu-sim rimud)")

    def config(self, rate_hz, observer=False):
        path = os.path.join(self.work, f"rimud_{rate_hz}{'_observer' if observer else ''}.toml")
        with open(path, "w") as f:
            f.write(f"[imu]\nnode_count = 7\nsample_rate_hz = {float(rate_hz)}\n[can]\nbase_id = 256\n"
                    "[[source]]\nname = \"can0\"\ninterface = \"can0\"\n")
            if observer:
                f.write(OBSERVER)
        return path

    def fly(self, name, rate_hz, seed=None, duration_s=None, epoch_csv=None, observer=False):
        """One replay; returns (health lines, truth, wall seconds)."""
        # Through a FIFO, as scripts/soak.sh: rimu-sim and rimud run side by side and a
        # 10-hour 1 kHz flight never touches the disk.
        log = os.path.join(self.work, "flight.fifo")
        if not os.path.exists(log):
            os.mkfifo(log)
        truth_path = os.path.join(self.work, "flight.truth.json")
        cmd = [self.sim, os.path.join(self.scenarios, name + ".toml"), "-o", log, "--truth", truth_path]
        if seed is not None:
            cmd += ["--seed", str(seed)]
        if duration_s is not None:
            cmd += ["--duration-s", str(duration_s)]
        start = time.monotonic()
        sim = subprocess.Popen(cmd, env=self.env)
        replay = [self.rimud, "--replay", log, "--speed", "max", "--config", self.config(rate_hz, observer)]
        if epoch_csv:
            replay += ["--epoch-csv", epoch_csv]
        out = subprocess.run(replay, check=True, capture_output=True, text=True).stdout
        if sim.wait() != 0:
            sys.exit(f"flight-figures: {' '.join(cmd)} exited {sim.returncode}")
        wall = time.monotonic() - start
        with open(truth_path) as f:
            truth = json.load(f)
        return [json.loads(line) for line in out.splitlines() if line.strip()], truth, wall


def seconds(health, start_ns):
    t = datetime.datetime.fromisoformat(health["time"].replace("Z", "+00:00"))
    return t.timestamp() - start_ns * 1e-9


def transitions(lines, truth):
    """Per sensor id: the times it entered faulty and entered suspect."""
    start_ns = truth["scenario"]["start_time_ns"]
    faulty, suspect, last = {}, {}, {}
    for h in lines:
        if h.get("time") is None:
            continue
        for s in h["sensors"]:
            k, state = s["id"], s["state"]
            if state != last.get(k):
                if state == "faulty":
                    faulty.setdefault(k, []).append(seconds(h, start_ns))
                elif state == "suspect":
                    suspect.setdefault(k, []).append(seconds(h, start_ns))
            last[k] = state
    return faulty, suspect, last


def healthy_table(tools, hours, seeds_per_flight):
    rows = ["| nodes' rate / bandwidth | flight-hours | runs | false isolations | per flight-hour |"
            " first isolation (median of runs) | suspect episodes | per flight-hour | replay wall time |",
            "|---|---|---|---|---|---|---|---|---|"]
    for rate, bw in HEALTHY:
        flown = isolations = suspects = runs = 0
        wall = 0.0
        firsts = []
        # Each run is one flight repeated (the scenarios loop) for hours / (2 flights x seeds).
        per_run_s = hours * 3600.0 / (len(FLIGHTS) * seeds_per_flight)
        for flight in FLIGHTS:
            for seed in range(1, seeds_per_flight + 1):
                lines, truth, w = tools.fly(f"flight_{flight}_{rate}hz_{bw}hz", rate, seed, per_run_s)
                faulty, suspect, _ = transitions(lines, truth)
                isolations += sum(len(v) for v in faulty.values())
                firsts.append(min((t for v in faulty.values() for t in v), default=math.inf))
                suspects += sum(len(v) for v in suspect.values())
                flown += truth["scenario"]["duration_s"]
                runs += 1
                wall += w
        h = flown / 3600.0
        first = sorted(firsts)[len(firsts) // 2]
        shown = "none" if first == math.inf else f"{first:.1f} s"
        rows.append(f"| {rate} Hz / {bw} Hz | {h:.2f} | {runs} | {isolations} | {isolations / h:.1f} | {shown} | {suspects} |"
                    f" {suspects / h:.1f} | {wall:.0f} s |")
    return rows


def fault_table(tools):
    rows = ["| scenario | faulty nodes (truth) | end state right | isolated, from the onset | target | false isolations |",
            "|---|---|---|---|---|---|"]
    met = total = 0
    for rate, bw in FAULT_RATES:
        for kind in FAULT_KINDS:
            name = f"flight_mh03_{rate}hz_{bw}hz_{kind}"
            lines, truth, _ = tools.fly(name, rate)
            faulty, _, last = transitions(lines, truth)
            bad = [n["node"] for n in truth["nodes"] if n["expected"]["state"] == "faulty"]
            onset = min(f["onset_s"] for n in truth["nodes"] for f in n["faults"])
            # Issue 14's targets for steps (8 sigma within 1 s, 5 within 2 s); for the others
            # the replay check's: the truth's detectable_by_s plus 1 s.
            if "bias" in kind or "double" in kind:
                target = 2.0 if kind == "bias_5sigma" else 1.0
            else:
                target = max(n["expected"]["detectable_by_s"] or onset for n in truth["nodes"]) - onset + 1.0
            latencies = []
            for k in bad:
                after = [t - onset for t in faulty.get(k, []) if t >= onset]
                before = [t for t in faulty.get(k, []) if t < onset]
                latencies.append(after[0] if after else (f"before the onset ({before[0]:.1f} s)" if before else None))
            false = sum(len(v) for k, v in faulty.items() if k not in bad)
            right = all((last.get(n["node"]) == n["expected"]["state"]) for n in truth["nodes"])
            within = all(isinstance(x, float) and x <= target for x in latencies) and false == 0
            met += within
            total += 1
            shown = ", ".join(f"{k}: " + ("not isolated" if x is None else x if isinstance(x, str) else f"{x:.2f} s")
                              for k, x in zip(bad, latencies))
            rows.append(f"| `{name}` | {', '.join(map(str, bad))} | {'yes' if right else 'no'} | {shown} |"
                        f" {target:.1f} s: {'met' if within else 'missed'} | {false} |")
    rows.append("")
    rows.append(f"Targets met (every faulty node isolated within the target, no healthy node isolated): {met} of {total}.")
    return rows


def hour_table(tools):
    lines, truth, wall = tools.fly("flight_mh03_1000hz_80hz", 1000, seed=1, duration_s=3600.0)
    faulty, suspect, last = transitions(lines, truth)
    first = min((t for v in faulty.values() for t in v), default=None)
    return [f"One hour of MH_03 looped at 1 kHz / 80 Hz (seed 1, {wall:.0f} s of replay): "
            f"{sum(len(v) for v in faulty.values())} isolations (sensors {sorted(faulty) or 'none'}"
            + (f", the first at {first:.1f} s" if first is not None else "") + "), "
            f"{sum(len(v) for v in suspect.values())} suspect episodes; end states "
            + " ".join(last[k] for k in sorted(last)) + "."]


def chi2_4_density(x):
    return x / 4.0 * math.exp(-x / 2.0)


def fd_figure(tools, png, source):
    results, series = [], {}
    for rate, bw in FD_FLIGHTS:
        csv = os.path.join(tools.work, "epochs.csv")
        lines, _, _ = tools.fly(f"flight_mh03_{rate}hz_{bw}hz", rate, epoch_csv=csv, observer=True)
        with open(csv) as f:
            rows = [line.rstrip("\n").split(",") for line in f if not line.startswith("#")]
        os.unlink(csv)
        header, data = rows[0], rows[1:]
        columns = [c for c in header if c == "parity_d" or c.startswith("parity_d_") or "whitened" in c]
        in_use = header.index("in_use")
        for c in columns:
            i = header.index(c)
            values = sorted(float(r[i]) / SIGMA**2 for r in data if r[in_use] == "7" and r[i] != "")
            if not values:
                continue
            series[f"{rate} Hz / {bw} Hz {c}"] = values
            mean = sum(values) / len(values)
            p99 = values[int(0.99 * (len(values) - 1))]
            results.append(f"| {rate} Hz / {bw} Hz | `{c}` | {len(values)} | {mean:.1f} | {values[len(values) // 2]:.1f} |"
                           f" {p99:.1f} | {values[-1]:.0f} |")
    results = ["| nodes | column | epochs (7 in use) | mean | median | p99 | max |", "|---|---|---|---|---|---|---|",
               "| chi-square(4) | | | 4.0 | 3.4 | 13.3 | |"] + results
    width, top = 0.5, 80.0
    dat = os.path.join(tools.work, "fd.dat")
    with open(dat, "w") as f:
        for b in range(int(top / width)):
            lo = b * width
            x = lo + width / 2
            cells = [f"{x:.3f}", f"{chi2_4_density(x):.6g}"]
            for values in series.values():
                count = sum(1 for v in values if lo <= v < lo + width)
                cells.append(f"{count / (len(values) * width):.6g}")
            f.write(" ".join(cells) + "\n")
    plots = [f"'{dat}' using 1:2 with lines lw 3 title 'chi-square(4) density'"]
    for n, name in enumerate(series):
        label = "MH\\_03 " + name.replace("_", "\\_") + " / sigma^2"
        plots.append(f"'{dat}' using 1:{n + 3} with steps lw 2 title '{label}'")
    script = (f"set terminal pngcairo size 900,500\nset output '{png}'\nset logscale y\nset yrange [1e-6:1]\n"
              f"set xlabel 'per-epoch FD / sigma^2'\nset ylabel 'density'\nset key top right\n"
              f"set title 'Per-epoch parity statistic of the whole MH\\_03 flight (rimud --epoch-csv)'\n"
              f"plot {', '.join(plots)}\n")
    subprocess.run(["gnuplot"], input=script, text=True, check=True)
    return results + ["", f"![per-epoch FD/sigma^2 on MH_03 against chi-square(4)]"
                          f"({os.path.relpath(png, os.path.join(source, 'docs'))})"]


LATCH_RATES = [(100, 10), (100, 25), (200, 40), (1000, 80)]


def latches_table(tools, hours, seeds_per_flight):
    rows = ["| flight, nodes | seed | time (in the flight) | sensors | reason | window (epochs) |"
            " per-epoch magnitude / its sigma over the window | spread chi2 / dof (epochs; 4 segments) |"
            " largest alignment sigma / sigma | largest value rate (m/s^3) |"
            " true error of the latched (mean / sigma) | true z rms, largest |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    per_run_s = hours * 3600.0 / (len(FLIGHTS) * seeds_per_flight)
    for rate, bw in LATCH_RATES:
        for flight in FLIGHTS:
            for seed in range(1, seeds_per_flight + 1):
                name = f"flight_{flight}_{rate}hz_{bw}hz"
                out = subprocess.run([tools.latches, os.path.join(tools.scenarios, name + ".toml"), str(seed),
                                      str(per_run_s), str(rate)], check=True, capture_output=True, text=True,
                                     env=tools.env).stdout
                for line in out.splitlines():
                    d = json.loads(line)
                    loop = FLIGHT_LENGTH_S[flight] + 2.0
                    m = d["epoch_magnitudes_sigma"]
                    shown = " ".join(f"{x:.1f}" for x in m) if len(m) <= 8 else (
                        f"{min(m):.1f} to {max(m):.1f}, mean {sum(m) / len(m):.1f}")
                    rows.append(f"| {flight} {rate}/{bw} | {seed} | {d['t_s']:.2f} s ({d['t_s'] % loop:.2f} s) |"
                                f" {', '.join(map(str, d['sensors']))} | {d['reason']} | {d['window_epochs']} | {shown} |"
                                f" {d['epoch_spread_chi2']:.0f} / {d['epoch_spread_dof']};"
                                f" {d['segment_spread_chi2']:.0f} / {d['segment_spread_dof']} |"
                                f" {d['largest_alignment_sigma_over_sigma']:.1f} | {d['largest_rate_mps3']:.0f} |"
                                f" {d['true_error_of_latched_sigma']:.2f} | {d['true_z_rms']:.2f}, {d['true_z_largest']:.1f} |")
    if len(rows) == 2:
        rows.append("| none | | | | | | | | | | | |")
    return rows


def check(tools, minutes):
    failures = []
    for rate, bw in HEALTHY:
        for flight in FLIGHTS:
            name = f"flight_{flight}_{rate}hz_{bw}hz"
            lines, truth, wall = tools.fly(name, rate, seed=7, duration_s=minutes * 60.0)
            faulty, suspect, _ = transitions(lines, truth)
            n = sum(len(v) for v in faulty.values())
            print(f"{name}: {minutes} flight-minutes, {n} isolations {dict(faulty)}, "
                  f"{sum(len(v) for v in suspect.values())} suspect episodes ({wall:.1f} s)")
            if n:
                failures.append(name)
    if failures:
        print("false isolations on healthy flights: " + ", ".join(failures), file=sys.stderr)
        return 1
    return 0


def write_section(doc, body):
    with open(doc) as f:
        text = f.read()
    if BEGIN not in text or END not in text:
        sys.exit(f"flight-figures: {doc} has no '{BEGIN}' ... '{END}' markers")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    with open(doc, "w") as f:
        f.write(head + BEGIN + "\n" + "\n".join(body) + "\n" + END + tail)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--source", required=True)
    p.add_argument("--build", required=True)
    p.add_argument("--real-data", required=True)
    p.add_argument("--hours", type=float, default=1.0, help="healthy flight-hours per rate/bandwidth")
    p.add_argument("--seeds", type=int, default=2, help="seeds per flight and rate/bandwidth")
    p.add_argument("--only", choices=["healthy", "faults", "hour", "fd", "latches"], action="append")
    p.add_argument("--check-minutes", type=float, help="the CTest: exit 1 on a false isolation")
    p.add_argument("--doc", help="rewrite this file's flight-figures section (docs/fdi.md)")
    a = p.parse_args()
    tools = Tools(a)
    try:
        return run(a, tools)
    finally:
        shutil.rmtree(tools.work, ignore_errors=True)


def run(a, tools):
    if a.check_minutes:
        return check(tools, a.check_minutes)
    parts = a.only or ["healthy", "faults", "hour", "fd"]
    commit = subprocess.run(["git", "-C", a.source, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    body = [f"Written by `scripts/flight-figures.sh --hours {a.hours:g} --seeds {a.seeds}"
            + (" --only " + " --only ".join(a.only) if a.only else "") + f"` at {commit}."]
    if "healthy" in parts:
        body += ["", f"**Healthy flights** (each run one flight looped for {a.hours * 3600 / (2 * a.seeds):.0f} s with"
                 " 2 s on the ground between landing and take-off, seeds 1..N; a latched sensor stays faulty and"
                 " after three no parity is left, so 3 isolations is the most one run can show):", ""]
        body += healthy_table(tools, a.hours, a.seeds)
    if "faults" in parts:
        body += ["", "**Fault scenarios** (tests/scenarios/flights/, their own seeds; latency from the onset):", ""]
        body += fault_table(tools)
    if "hour" in parts:
        body += ["", "**The one-hour 1 kHz flight:** "] + hour_table(tools)
    if "fd" in parts:
        png = os.path.join(a.source, "docs/figures/flight_fd_chi2.png")
        body += ["", "**Per-epoch FD/sigma^2 on a real flight** (the whole of MH_03, `rimud --epoch-csv`, rimud set"
                 " to observe without latching: OBSERVER in scripts/flight_figures.py):", ""]
        body += fd_figure(tools, png, a.source)
    if "latches" in parts:
        body += ["", "**What latched on the healthy flights** (rimu-flight-latches, in process; time since the"
                 " run began and within the looped flight):", ""]
        body += latches_table(tools, a.hours, a.seeds)
    print("\n".join(body))
    if a.doc:
        write_section(a.doc, body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
