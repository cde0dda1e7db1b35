#!/usr/bin/env python3
"""A real Prometheus scrapes rimud during a replayed fault scenario (docs/daemon.md, "Metrics").

Prometheus (Debian's, on loopback, a temp config and storage dir) is started first, scraping
every 250 ms; then `rimud --replay LOG --speed 1 --socket ... --hold` with [metrics] on a free
port. The log is the bundled sample (a bias step on node 3 at 4 s of 12 s). Through
Prometheus' HTTP API the test asks:
  - sensor 3 is faulty at the end and no other sensor ever was;
  - sensor 3 was ok in earlier scrapes (Prometheus saw the transition, during the replay);
  - the target is up (the OpenMetrics page parsed) and rimud_epochs_total grew;
and `promtool check metrics` passes on the page as the 0.0.4 text.

usage: prometheus_scrape_test.py RIMUD LOG
"""

import json
import os
import queue
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.parse
import urllib.request

PROMETHEUS = shutil.which("prometheus") or "/usr/bin/prometheus"
PROMTOOL = shutil.which("promtool") or "/usr/bin/promtool"
WAIT_S = 60  # for events (Prometheus ready, the replay's end, a scrape); a failure past it


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def http_get(url, headers=None, timeout=5):
    req = urllib.request.Request(url, headers=headers or {})
    with urllib.request.urlopen(req, timeout=timeout) as r:
        return r.status, r.headers, r.read().decode()


def query(prom, expr):
    url = f"http://127.0.0.1:{prom}/api/v1/query?" + urllib.parse.urlencode({"query": expr})
    _, _, body = http_get(url)
    reply = json.loads(body)
    if reply.get("status") != "success":
        fail(f"query {expr}: {reply}")
    return reply["data"]["result"]


def wait_for(what, predicate, deadline_s=WAIT_S, every_s=0.1):
    """Polls predicate (an HTTP API has no push to wait on) until it is true or the deadline."""
    end = time.monotonic() + deadline_s
    while time.monotonic() < end:
        try:
            result = predicate()
            if result:
                return result
        except (OSError, ValueError):
            pass
        time.sleep(every_s)
    fail(f"timed out after {deadline_s} s waiting for {what}")


def main():
    if len(sys.argv) != 3:
        fail("usage: prometheus_scrape_test.py RIMUD LOG")
    rimud, log = sys.argv[1], sys.argv[2]
    work = tempfile.mkdtemp(prefix="rimud-prom-")
    procs = []
    try:
        metrics_port, prom_port = free_port(), free_port()
        with open(os.path.join(work, "prometheus.yml"), "w") as f:
            f.write(
                "global:\n  scrape_interval: 250ms\n  scrape_timeout: 200ms\n"
                "scrape_configs:\n  - job_name: rimud\n    static_configs:\n"
                f"      - targets: ['127.0.0.1:{metrics_port}']\n"
            )
        prom = subprocess.Popen(
            [PROMETHEUS, f"--config.file={work}/prometheus.yml", f"--storage.tsdb.path={work}/data",
             f"--web.listen-address=127.0.0.1:{prom_port}", "--log.level=warn"],
            stdout=subprocess.DEVNULL, stderr=open(os.path.join(work, "prometheus.log"), "w"))
        procs.append(prom)
        wait_for("Prometheus ready", lambda: http_get(f"http://127.0.0.1:{prom_port}/-/ready")[0] == 200)
        # Its discovery hands targets to the scrape loop only every 5 s: wait until it has ours
        # (scraped and found down), so that the replay's first seconds are scraped too.
        wait_for("Prometheus scraping the target", lambda: any(
            t["scrapeUrl"].startswith(f"http://127.0.0.1:{metrics_port}/") and t["lastScrape"][:4] != "0001"
            for t in json.loads(http_get(f"http://127.0.0.1:{prom_port}/api/v1/targets")[2])["data"]["activeTargets"]))

        with open(os.path.join(work, "rimud.toml"), "w") as f:
            f.write(f'[metrics]\nlisten = "127.0.0.1:{metrics_port}"\n')
        rimud_proc = subprocess.Popen(
            [rimud, "--config", f"{work}/rimud.toml", "--replay", log, "--speed", "1",
             "--socket", f"{work}/rimud.sock", "--hold"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        procs.append(rimud_proc)
        lines = queue.Queue()
        threading.Thread(target=lambda: [lines.put(l) for l in rimud_proc.stderr], daemon=True).start()

        def stderr_line(prefix):
            end = time.monotonic() + WAIT_S
            while time.monotonic() < end:
                try:
                    line = lines.get(timeout=end - time.monotonic())
                except queue.Empty:
                    break
                print("rimud: " + line.rstrip() if not line.startswith("rimud:") else line.rstrip())
                if line.startswith(prefix):
                    return line
            fail(f"rimud never said '{prefix}'")

        stderr_line("rimud: metrics: serving")
        started = time.time()
        stderr_line("rimud: replayed ")  # the log has ended; --hold keeps serving
        ended = time.time()

        # A scrape after the end, so the final state is in Prometheus.
        wait_for("a scrape after the replay ended", lambda: any(
            float(r["value"][0]) > ended for r in query(prom_port, 'timestamp(up{job="rimud"})')))

        faulty = query(prom_port, 'rimud_sensor_state{state="faulty"} == 1')
        sensors = sorted(r["metric"]["sensor"] for r in faulty)
        if sensors != ["3"]:
            fail(f"faulty sensors at the end: {sensors}, expected ['3']")
        if faulty[0]["metric"].get("node") != "0x103":
            fail(f"sensor 3's node label: {faulty[0]['metric']}")
        ever_faulty = query(prom_port, 'max_over_time(rimud_sensor_state{state="faulty",sensor!="3"}[5m]) == 1')
        if ever_faulty:
            fail(f"other sensors were faulty in some scrape: {ever_faulty}")
        # Scraped during the replay: ok before the fault, faulty after, in one series of scrapes.
        was_ok = query(prom_port, 'max_over_time(rimud_sensor_state{sensor="3",state="ok"}[5m])')
        if not was_ok or was_ok[0]["value"][1] != "1":
            fail(f"no scrape saw sensor 3 ok before its fault: {was_ok}")
        scrapes = query(prom_port, 'count_over_time(rimud_epochs_total[5m])')
        n_scrapes = int(scrapes[0]["value"][1]) if scrapes else 0
        during = ended - started
        if n_scrapes < during / 0.25 / 2:
            fail(f"{n_scrapes} scrapes in a {during:.1f} s replay at 250 ms")
        up = query(prom_port, 'up{job="rimud"}')
        if not up or up[0]["value"][1] != "1":
            fail(f"target not up (the OpenMetrics page did not parse?): {up}")
        growth = query(prom_port, 'max_over_time(rimud_epochs_total[5m]) - min_over_time(rimud_epochs_total[5m])')
        if not growth or float(growth[0]["value"][1]) <= 0:
            fail(f"rimud_epochs_total did not grow across the scrapes: {growth}")
        print(f"ok: {n_scrapes} scrapes over a {during:.1f} s replay; sensor 3 seen ok then faulty, alone")

        # The same page as the 0.0.4 text through promtool's parser and linter.
        status, headers, page = http_get(f"http://127.0.0.1:{metrics_port}/metrics")
        if status != 200 or not headers["Content-Type"].startswith("text/plain; version=0.0.4"):
            fail(f"plain scrape: {status} {headers['Content-Type']}")
        check = subprocess.run([PROMTOOL, "check", "metrics"], input=page, capture_output=True, text=True)
        if check.returncode != 0 or check.stdout.strip() or check.stderr.strip():
            fail(f"promtool check metrics: rc {check.returncode}\n{check.stdout}{check.stderr}")
        _, headers, om = http_get(f"http://127.0.0.1:{metrics_port}/metrics",
                                  {"Accept": "application/openmetrics-text;version=1.0.0"})
        if not om.endswith("# EOF\n") or "openmetrics-text" not in headers["Content-Type"]:
            fail("the OpenMetrics page does not end with # EOF")
        print("ok: promtool check metrics passes on the 0.0.4 page")
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
        if os.environ.get("KEEP_WORK") is None:
            shutil.rmtree(work, ignore_errors=True)
        else:
            print("work dir kept: " + work)


if __name__ == "__main__":
    main()
