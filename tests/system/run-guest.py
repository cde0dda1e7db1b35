#!/usr/bin/python3
"""Boots the system-test guest under QEMU (TCG) and tallies what its steps report.

The guest's console (ttyS0) goes to run/console.log, which is kept as the artifact and read
while the guest runs. ttyS1 is a 16550 UART whose other end is here: the guest's output on
it is recorded in run/ttyS1-out.bin, and steps ask for host actions on it by printing

    HOST serial-expect <check> <text> <timeout_s>   wait until ttyS1 has sent <text> (C escapes
                                                    such as \\r allowed); a PASS/FAIL result
    HOST serial-send <file> [<gap_ms>]              write a --file to ttyS1, line by line
    HOST serial-play <file>                         write an slcan --file to ttyS1 at the pace
                                                    of its 4-digit adapter timestamps
    HOST usb-serial-{expect,send,play} ...          the same on the USB serial adapter
                                                    (--usb-serial); its play runs in the
                                                    background, dropping lines while unplugged
    HOST usb-serial-unplug [<s>] / usb-serial-plug  device_del / device_add of that adapter
                                                    through QEMU's monitor; unplug <s> plugs it
                                                    back <s> seconds later (the outage's length
                                                    then does not depend on the guest's pace)
    HOST usb-serial-hang-up-after-setup <check> <seconds> <min> <max> [<after_s> [<plug_s>]]
                                                    an adapter that hangs up right after each
                                                    set-up: from the first C\\rS8\\rO\\r after the
                                                    request (within 60 s) for <seconds>, every
                                                    set-up it receives is answered <after_s>
                                                    (0.3) later by device_del and, <plug_s> (0.2)
                                                    after that, device_add;
                                                    then it stays plugged in, and the next set-up
                                                    must come within 60 s. PASS when the span's
                                                    set-ups (each one an open) number <min>..<max>;
                                                    the count is kept for
    HOST usb-serial-hang-up-count <check> <n>       PASS when the last hang-up run saw <n>
                                                    set-ups (the guest's own count of opens)

    HOST power-cut <note>                           kill QEMU at once (no shutdown: the guest's
                                                    page cache is lost, as in a power cut) and
                                                    boot again on the same disks
                                                    (--persistent-disk), continuing with the
                                                    step after this one; <note> ([A-Za-z0-9._:,-],
                                                    at most 200) reaches it as $SYSTEM_BOOT_NOTE

on the console. Requests run in order, one at a time. With --artifacts DIR the guest also
gets a virtio disk; init writes a tar of what steps left in $SYSTEM_ARTIFACTS onto it, and
it is unpacked into DIR after the run. With --persistent-disk MIB it gets an ext4 disk
(made here by mkfs.ext4) that outlives a power cut, named to the guest by rimud.disk=; with
--slow-disk MIB another, which QEMU throttles as a slow SD card would be (SLOW_DISK_THROTTLE),
named by rimud.slow_disk=.
Each check is one line
`RESULT <name> PASS|FAIL <detail>`; the run ends with `<name>: N passed, N failed` and exits
non-zero unless every check passed and every step ran, finished and reported.

Uses only the standard library (run with /usr/bin/python3).
"""

import argparse
import codecs
import os
import queue
import re
import select
import shutil
import subprocess
import sys
import tarfile
import threading
import time

RESULT_RE = re.compile(r"RESULT (\S+) (PASS|FAIL)\s?(.*)$")
STEP_BEGIN_RE = re.compile(r"STEP-BEGIN (\S+)$")
STEP_END_RE = re.compile(r"STEP-END (\S+) rc=(\d+)$")
HOST_RE = re.compile(r"HOST (\S+)\s?(.*)$")
POWER_CUT_NOTE_RE = re.compile(r"[A-Za-z0-9._:,-]{0,200}")
# SeaBIOS and the kernel's early console clear the screen; their escapes can share a line
# with the first thing init prints.
TERMINAL_ESCAPE_RE = re.compile(r"\x1b(?:\[[0-9;?]*[A-Za-z]|c)")


class Result:
    def __init__(self, name, passed, detail, step, host):
        self.name, self.passed, self.detail, self.step = name, passed, detail, step
        self.host = host  # decided on the host side, not printed by the guest

    def line(self):
        return f"RESULT {self.name} {'PASS' if self.passed else 'FAIL'} {self.detail}".rstrip()


class Tally:
    """Everything the guest and the host side reported, in the order it happened."""

    def __init__(self):
        self.lock = threading.Lock()
        self.results = []
        self.began = {}      # step -> time since boot
        self.ended = {}      # step -> rc
        self.current_step = None
        self.done = False
        self.done_s = None
        self.first_line_s = None

    def add(self, name, passed, detail, step=None, host=False):
        with self.lock:
            r = Result(name, passed, detail, step, host)
            self.results.append(r)
            return r


class SerialPeer:
    """The host end of the guest's ttyS1: QEMU's -serial pipe:BASE reads BASE.in and writes
    BASE.out. Both FIFOs are opened O_RDWR here, so neither side ever blocks in open() and a
    reader never sees end-of-file while the other side restarts."""

    def __init__(self, base, record_path):
        for suffix in (".in", ".out"):
            path = base + suffix
            if os.path.exists(path):
                os.unlink(path)
            os.mkfifo(path, 0o600)
        self.to_guest = os.open(base + ".in", os.O_RDWR | os.O_NONBLOCK)
        self.from_guest = os.open(base + ".out", os.O_RDWR | os.O_NONBLOCK)
        self.record = open(record_path, "wb")
        self.received = bytearray()
        self.cursor = 0           # serial-expect matches after the previous match
        self.changed = threading.Condition()
        self.stopping = False
        self.connected = True     # False while a hot-pluggable device is unplugged

    def pump(self):
        """Thread body: collects whatever the guest sends on ttyS1."""
        while not self.stopping:
            ready, _, _ = select.select([self.from_guest], [], [], 0.1)
            if not ready:
                continue
            try:
                chunk = os.read(self.from_guest, 4096)
            except BlockingIOError:
                continue
            if not chunk:
                continue
            self.record.write(chunk)
            self.record.flush()
            with self.changed:
                self.received += chunk
                self.changed.notify_all()

    def expect(self, text, timeout_s, guest_gone):
        """True when `text` arrives (after the previous match) within timeout_s."""
        deadline = time.monotonic() + timeout_s
        with self.changed:
            while True:
                at = self.received.find(text, self.cursor)
                if at >= 0:
                    self.cursor = at + len(text)
                    return True, ""
                left = deadline - time.monotonic()
                if left <= 0 or guest_gone():
                    seen = bytes(self.received[self.cursor:])[-80:]
                    return False, f"not seen within {timeout_s} s; after the last match ttyS1 sent {seen!r}"
                self.changed.wait(min(left, 0.2))

    def send(self, data, gap_s, guest_gone):
        lines = re.findall(rb"[^\r\n]*(?:\r\n|\r|\n)|[^\r\n]+$", data) if gap_s > 0 else [data]
        for line in lines:
            view = memoryview(line)
            while view:
                if guest_gone():
                    return False
                _, writable, _ = select.select([], [self.to_guest], [], 0.2)
                if not writable:
                    continue
                try:
                    n = os.write(self.to_guest, view)
                except BlockingIOError:
                    continue
                view = view[n:]
            if gap_s > 0:
                time.sleep(gap_s)
        return True

    def play(self, data, guest_gone):
        """Sends slcan lines when their adapter timestamps (the last 4 hex digits of a t/T
        line, milliseconds modulo 60000) say, relative to the first, as the adapter would
        have. Lines without a timestamp go out at once. Returns (ok, lines, late_max_ms)."""
        lines = re.findall(rb"[^\r]*\r|[^\r]+$", data)
        start = time.monotonic()
        first_ms = None
        previous_ms = None
        unwrapped_ms = 0
        late_max_ms = 0.0
        self.dropped = 0
        for line in lines:
            stamp = slcan_timestamp_ms(line)
            if stamp is not None:
                if first_ms is None:
                    first_ms = previous_ms = stamp
                unwrapped_ms += (stamp - previous_ms) % 60000
                previous_ms = stamp
                due = start + unwrapped_ms / 1000.0
                wait = due - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
                else:
                    late_max_ms = max(late_max_ms, -wait * 1000.0)
            if not self.connected:
                # An unplugged adapter's frames are lost, not queued for its return.
                self.dropped += 1
                continue
            if not self.send(line, 0, guest_gone):
                return False, len(lines), late_max_ms
        return True, len(lines), late_max_ms

    def close(self, pump_thread):
        self.stopping = True
        pump_thread.join(2)
        self.record.close()
        os.close(self.to_guest)
        os.close(self.from_guest)


def slcan_timestamp_ms(line):
    """The adapter timestamp of an slcan frame line (t/r: 3-digit id, T/R: 8-digit), or None."""
    text = line.rstrip(b"\r")
    if not text or text[:1] not in b"tTrR":
        return None
    id_digits = 3 if text[:1] in b"tr" else 8
    if len(text) < 1 + id_digits + 1:
        return None
    try:
        length = int(text[1 + id_digits:2 + id_digits], 16)
    except ValueError:
        return None
    data_digits = 0 if text[:1] in b"rR" else 2 * length
    stamp = text[2 + id_digits + data_digits:]
    if len(stamp) != 4:
        return None
    try:
        return int(stamp, 16)
    except ValueError:
        return None


class Monitor:
    """QEMU's human monitor on a Unix socket: one command at a time, its output returned."""

    PROMPT = b"(qemu) "

    def __init__(self, path):
        self.path = path
        self.sock = None

    def command(self, text, timeout_s=10.0):
        import socket
        if self.sock is None:
            self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            self.sock.settimeout(timeout_s)
            self.sock.connect(self.path)
            self._read_to_prompt()  # the banner
        self.sock.sendall(text.encode() + b"\n")
        out = self._read_to_prompt().decode("utf-8", "replace")
        # The monitor echoes the command (with terminal escapes); keep what follows it.
        out = TERMINAL_ESCAPE_RE.sub("", out).replace("\r", "")
        lines = [l for l in out.split("\n") if l.strip() and not l.startswith("(qemu)") and text not in l]
        return " ".join(lines).strip()

    def _read_to_prompt(self):
        data = b""
        while not data.endswith(self.PROMPT):
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("QEMU monitor closed")
            data += chunk
        return data

    def close(self):
        if self.sock is not None:
            self.sock.close()


USB_SERIAL_DEVICE = "usb-serial,chardev=usbserial,id=usbserial0,bus=xhci.0"


class HostRequests:
    """Runs the guest's HOST requests in order on a worker thread."""

    def __init__(self, serial, files, tally, guest_gone, usb_serial=None, monitor=None):
        self.serial, self.files, self.tally, self.guest_gone = serial, files, tally, guest_gone
        self.usb_serial, self.monitor = usb_serial, monitor
        self.power_cut = None  # main() sets it: cuts the power for (step, note)
        self.background = []
        self.hang_up_setups = None  # the last usb-serial-hang-up-after-setup run's count
        self.requests = queue.Queue()

    def submit(self, verb, args, step):
        self.requests.put((verb, args, step))

    def finish(self):
        self.requests.put(None)

    def run(self):
        while True:
            item = self.requests.get()
            if item is None:
                return
            verb, args, step = item
            where = f"host:{step or 'init'}"
            try:
                self.handle(verb, args, step, where)
            except Exception as e:  # a bad request fails its check, never the runner
                self.tally.add(f"{where}:{verb}", False, f"request '{verb} {args}' failed: {e}", step, host=True)

    def handle(self, verb, args, step, where):
        words = args.split()
        if verb.startswith("usb-"):
            if self.usb_serial is None:
                raise ValueError("the guest has no USB serial adapter (run-guest.py --usb-serial)")
            return self.handle_usb(verb[len("usb-"):], words, step, where)
        if verb == "power-cut":
            if self.power_cut is None:
                raise ValueError("power-cut needs a disk that outlives it (run-guest.py --persistent-disk)")
            note = words[0] if words else ""
            if len(words) > 1 or not POWER_CUT_NOTE_RE.fullmatch(note):
                raise ValueError("usage: power-cut [<note>]: one word of [A-Za-z0-9._:,-], at most 200")
            if step is None:
                raise ValueError("power-cut outside a step")
            self.power_cut(step, note)
        elif verb == "serial-expect":
            if len(words) != 3:
                raise ValueError("usage: serial-expect <check> <text> <timeout_s>")
            check, text, timeout_s = words[0], codecs.decode(words[1], "unicode_escape").encode("latin-1"), float(words[2])
            ok, why = self.serial.expect(text, timeout_s, self.guest_gone)
            self.tally.add(f"{where}:{check}", ok, f"ttyS1 sent {words[1]}" if ok else why, step, host=True)
        elif verb == "serial-send":
            if len(words) not in (1, 2):
                raise ValueError("usage: serial-send <file> [<gap_ms>]")
            path = self.files.get(words[0])
            if path is None:
                raise ValueError(f"no --file named {words[0]} (have: {', '.join(sorted(self.files)) or 'none'})")
            gap_s = float(words[1]) / 1000.0 if len(words) == 2 else 0.0
            with open(path, "rb") as f:
                data = f.read()
            if not self.serial.send(data, gap_s, self.guest_gone):
                self.tally.add(f"{where}:serial-send", False, f"guest stopped while {words[0]} was being sent", step, host=True)
        elif verb == "serial-play":
            if len(words) != 1:
                raise ValueError("usage: serial-play <file>")
            path = self.files.get(words[0])
            if path is None:
                raise ValueError(f"no --file named {words[0]} (have: {', '.join(sorted(self.files)) or 'none'})")
            with open(path, "rb") as f:
                data = f.read()
            ok, count, late_max_ms = self.serial.play(data, self.guest_gone)
            detail = f"{count} lines of {words[0]} played, at most {late_max_ms:.1f} ms behind their timestamps"
            self.tally.add(f"{where}:serial-play", ok, detail if ok else f"guest stopped while {words[0]} was played", step, host=True)
        else:
            raise ValueError(f"unknown host request '{verb}'")

    UNPLUG = "device_del usbserial0"
    PLUG = f"device_add {USB_SERIAL_DEVICE}"

    def unplug_adapter(self):
        """Takes the usb-serial adapter away (the port stops taking bytes first); returns what
        QEMU's monitor said, empty on success."""
        self.usb_serial.connected = False
        return self.monitor.command(self.UNPLUG)

    def plug_adapter(self):
        """Gives the adapter back (the port takes bytes once the monitor has answered)."""
        out = self.monitor.command(self.PLUG)
        self.usb_serial.connected = True
        return out

    def handle_usb(self, verb, words, step, where):
        port = self.usb_serial
        if verb == "serial-unplug" or verb == "serial-plug":
            unplugging = verb == "serial-unplug"
            command = self.UNPLUG if unplugging else self.PLUG
            out = self.unplug_adapter() if unplugging else self.plug_adapter()
            self.tally.add(f"{where}:usb-{verb}", out == "", f"monitor: {command}" + (f": {out}" if out else ""), step, host=True)
            if verb == "serial-unplug" and words:
                time.sleep(float(words[0]))
                self.handle_usb("serial-plug", [], step, where)
        elif verb == "serial-hang-up-after-setup":
            self.hang_up_after_setup(words, step, where)
        elif verb == "serial-hang-up-count":
            if len(words) != 2:
                raise ValueError("usage: usb-serial-hang-up-count <check> <n>")
            seen = self.hang_up_setups
            ok = seen is not None and seen == int(words[1])
            self.tally.add(f"{where}:{words[0]}", ok, f"the host saw {seen} set-ups in its hang-up run, the guest counted "
                           f"{words[1]} opens", step, host=True)
        elif verb == "serial-expect":
            if len(words) != 3:
                raise ValueError("usage: usb-serial-expect <check> <text> <timeout_s>")
            text = codecs.decode(words[1], "unicode_escape").encode("latin-1")
            ok, why = port.expect(text, float(words[2]), self.guest_gone)
            self.tally.add(f"{where}:{words[0]}", ok, f"ttyUSB0 sent {words[1]}" if ok else why, step, host=True)
        elif verb in ("serial-send", "serial-play"):
            if len(words) != 1:
                raise ValueError(f"usage: usb-{verb} <file>")
            path = self.files.get(words[0])
            if path is None:
                raise ValueError(f"no --file named {words[0]} (have: {', '.join(sorted(self.files)) or 'none'})")
            with open(path, "rb") as f:
                data = f.read()
            if verb == "serial-send":
                if not port.send(data, 0, self.guest_gone):
                    self.tally.add(f"{where}:usb-serial-send", False, f"guest stopped while {words[0]} was being sent", step, host=True)
                return

            # In the background, so that unplug and plug requests run while it plays.
            def play():
                ok, count, late_max_ms = port.play(data, self.guest_gone)
                detail = (f"{count} lines of {words[0]} played on the USB adapter, {port.dropped} dropped while "
                          f"unplugged, at most {late_max_ms:.1f} ms behind their timestamps")
                self.tally.add(f"{where}:usb-serial-play", ok, detail if ok else f"guest stopped while {words[0]} was played", step, host=True)
            t = threading.Thread(target=play, daemon=True)
            t.start()
            self.background.append(t)
        else:
            raise ValueError(f"unknown host request 'usb-{verb}'")

    # The slcan source's set-up (protocol.md: close, 250 kbit/s, open); each one is an open.
    SLCAN_SETUP = b"C\rS8\rO\r"
    SETUP_TIMEOUT_S = 60.0

    def hang_up_after_setup(self, words, step, where):
        """An adapter that opens and hangs up at once, for the reopen backoff: every set-up
        rimud writes is answered by a real unplug (the guest's ftdi_sio sees the device go,
        rimud's read fails) and a plug-in shortly after, for a span of host time that starts
        at the first set-up. The set-ups are counted: how often the guest reopened."""
        if len(words) not in (4, 5, 6):
            raise ValueError("usage: usb-serial-hang-up-after-setup <check> <seconds> <min> <max> "
                             "[<hang_up_after_s> [<plug_after_s>]]")
        check, span_s, low, high = words[0], float(words[1]), int(words[2]), int(words[3])
        # By default the guest's open has completed when the adapter goes (unplugged the
        # moment the set-up arrived, the open failed half-way: tcgetattr EIO, a failure).
        hang_up_after_s = float(words[4]) if len(words) >= 5 else 0.3
        plug_after_s = float(words[5]) if len(words) == 6 else 0.2
        port, gone = self.usb_serial, self.guest_gone
        self.hang_up_setups = None
        with port.changed:  # a run starts fresh: set-ups received before it are not counted
            port.cursor = len(port.received)
        ok, why = port.expect(self.SLCAN_SETUP, self.SETUP_TIMEOUT_S, gone)
        if not ok:
            self.tally.add(f"{where}:{check}", False, f"no first set-up: {why}", step, host=True)
            return
        start = time.monotonic()
        setups, monitor_errors = 0, []
        while ok:
            setups += 1
            time.sleep(hang_up_after_s)
            out = self.unplug_adapter()
            if out:
                monitor_errors.append(f"{self.UNPLUG}: {out}")
            time.sleep(plug_after_s)
            out = self.plug_adapter()
            if out:
                monitor_errors.append(f"{self.PLUG}: {out}")
            left = span_s - (time.monotonic() - start)
            ok = left > 0 and port.expect(self.SLCAN_SETUP, left, gone)[0]
        span_end = time.monotonic()
        stayed, why = port.expect(self.SLCAN_SETUP, self.SETUP_TIMEOUT_S, gone)
        self.hang_up_setups = setups
        per_minute = setups * 60.0 / span_s
        detail = (f"{setups} set-ups in {span_s:g} s ({per_minute:.1f} a minute), each hung up {hang_up_after_s:g} s "
                  f"after it (device_del, device_add {plug_after_s:g} s later); allowed {low}..{high}; ")
        detail += (f"then plugged in to stay: the next set-up {time.monotonic() - span_end:.1f} s after the span"
                   if stayed else f"then plugged in to stay: no set-up ({why})")
        if monitor_errors:
            detail += "; monitor: " + "; ".join(monitor_errors[:3])
        passed = low <= setups <= high and stayed and not monitor_errors
        self.tally.add(f"{where}:{check}", passed, detail, step, host=True)


class ConsoleReader:
    """Follows console.log as QEMU writes it and acts on the protocol lines."""

    def __init__(self, path, tally, requests, boot_time):
        self.path, self.tally, self.requests, self.boot_time = path, tally, requests, boot_time
        self.partial = b""
        self.offset = 0

    def poll(self):
        try:
            with open(self.path, "rb") as f:
                f.seek(self.offset)
                chunk = f.read()
        except FileNotFoundError:
            return
        self.offset += len(chunk)
        data = self.partial + chunk
        *lines, self.partial = data.split(b"\n")
        for raw in lines:
            self.line(raw.decode("utf-8", "replace").strip("\r").strip())

    def flush(self):
        self.poll()
        if self.partial:
            self.line(self.partial.decode("utf-8", "replace").strip())
            self.partial = b""

    def line(self, text):
        text = TERMINAL_ESCAPE_RE.sub("", text)
        t = self.tally
        if t.first_line_s is None and "GUEST-BEGIN" in text:
            t.first_line_s = time.monotonic() - self.boot_time
        if m := RESULT_RE.match(text):
            t.add(m.group(1), m.group(2) == "PASS", m.group(3), t.current_step)
        elif m := STEP_BEGIN_RE.match(text):
            t.current_step = m.group(1)
            t.began[m.group(1)] = time.monotonic() - self.boot_time
        elif m := STEP_END_RE.match(text):
            t.ended[m.group(1)] = int(m.group(2))
            t.current_step = None
        elif m := HOST_RE.match(text):
            self.requests.submit(m.group(1), m.group(2), t.current_step)
        elif text == "GUEST-DONE":
            t.done = True
            t.done_s = time.monotonic() - self.boot_time


ARTIFACT_DISK_BYTES = 64 << 20
# A slow SD card's worth: 8 requests a second, 2 MB/s. Every fdatasync (data, then ext4's
# journal commit with its flushes) then takes a few hundred ms, as on a card doing its
# garbage collection. (At 25 requests a second a sync took 40-70 ms of an -icount guest's
# time on a loaded host, whose guest time runs slower than the throttle's real time.)
SLOW_DISK_THROTTLE = ",throttling.iops-total=8,throttling.bps-total=2097152"


def unpack_artifacts(disk, out_dir, tally):
    """The tar the guest's init wrote onto the artifact disk, unpacked into out_dir (emptied
    first, so nothing of an earlier run passes for this one's)."""
    if os.path.isdir(out_dir):
        shutil.rmtree(out_dir)
    os.makedirs(out_dir)
    try:
        with tarfile.open(disk, "r:") as tar:
            members = [m for m in tar.getmembers() if m.isfile()]
            for m in tar.getmembers():
                if m.name.startswith("/") or ".." in m.name.split("/"):
                    raise tarfile.TarError(f"unsafe member name {m.name!r}")
            if hasattr(tarfile, "data_filter"):
                tar.extractall(out_dir, filter="data")
            else:
                tar.extractall(out_dir)
    except (tarfile.TarError, OSError) as e:
        tally.add("host:artifacts", False, f"no artifacts from the guest on {disk}: {e}")
        return
    if not members:
        tally.add("host:artifacts", False, f"the guest left no artifacts (empty tar on {disk})")
        return
    tally.add("host:artifacts", True, f"{len(members)} files in {out_dir}")


def step_checks(tally, steps):
    """Fails for every step that did not run, finish or report, so silence is never a pass."""
    for step in steps:
        own = [r for r in tally.results if r.step == step and not r.host]
        if step not in tally.began:
            tally.add(f"{step}:ran", False, "never started (the guest stopped before it)", step)
        elif step not in tally.ended:
            tally.add(f"{step}:finished", False, "started but never ended (guest crashed or timed out in it)", step)
        elif tally.ended[step] == 137:
            tally.add(f"{step}:timeout", False, "killed by the step timeout (rimud.step_timeout)", step)
        elif tally.ended[step] != 0 and not any(not r.passed for r in own):
            tally.add(f"{step}:exit", False, f"exited rc={tally.ended[step]} without a failed check", step)
        elif not own:
            tally.add(f"{step}:results", False, "printed no RESULT line", step)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--name", required=True, help="test name for the closing line")
    ap.add_argument("--kernel", required=True)
    ap.add_argument("--initrd", required=True)
    ap.add_argument("--work-dir", required=True, help="console log, ttyS1 record, QEMU log")
    ap.add_argument("--steps", required=True, help="the steps directory the guest was built with")
    ap.add_argument("--file", action="append", default=[], help="a file serial-send may name (by basename)")
    ap.add_argument("--timeout", type=float, default=240.0, help="whole run, seconds")
    ap.add_argument("--step-timeout", type=float, default=120.0, help="one step, seconds")
    ap.add_argument("--memory", default="512M")
    ap.add_argument("--qemu", default="qemu-system-x86_64")
    ap.add_argument("--artifacts", help="give the guest a disk for its artifacts; unpack them here")
    ap.add_argument("--usb-serial", action="store_true",
                    help="give the guest a hot-pluggable USB serial adapter (FTDI, /dev/ttyUSB0) on an xHCI controller")
    ap.add_argument("--slow-disk", type=int, metavar="MIB",
                    help="give the guest an ext4 disk of MIB MiB that QEMU throttles (a slow SD card)")
    ap.add_argument("--smp", type=int, default=1, help="the guest's vCPUs")
    ap.add_argument("--icount", metavar="SPEC", help="QEMU -icount SPEC (guest time from instructions executed)")
    ap.add_argument("--persistent-disk", type=int, metavar="MIB",
                    help="give the guest an ext4 disk of MIB MiB that survives a HOST power-cut")
    args = ap.parse_args()

    tally = Tally()
    steps = sorted(f[:-3] for f in os.listdir(args.steps) if f.endswith(".sh"))
    os.makedirs(args.work_dir, exist_ok=True)
    console_path = os.path.join(args.work_dir, "console.log")
    qemu_log_path = os.path.join(args.work_dir, "qemu.log")
    for p in (console_path,):
        if os.path.exists(p):
            os.unlink(p)

    def report_and_exit():
        passed = sum(1 for r in tally.results if r.passed)
        failed = len(tally.results) - passed
        for r in tally.results:
            print(r.line())
        print(f"guest console log: {console_path}")
        if failed and os.path.exists(console_path):
            print(f"--- last lines of {console_path}")
            with open(console_path, "rb") as f:
                tail = f.read().decode("utf-8", "replace").replace("\r", "").splitlines()[-60:]
            print("\n".join(tail))
            print("---")
        print(f"{args.name}: {passed} passed, {failed} failed")
        sys.exit(0 if failed == 0 and passed > 0 else 1)

    qemu = shutil.which(args.qemu)
    if qemu is None:
        tally.add("host:qemu", False, f"{args.qemu} not found (apt-get install qemu-system-x86)")
        report_and_exit()
    for path in (args.kernel, args.initrd):
        if not os.path.isfile(path):
            tally.add("host:guest-image", False, f"missing {path} (run build-guest.sh)")
            report_and_exit()
    files = {os.path.basename(p): p for p in args.file}

    serial = SerialPeer(os.path.join(args.work_dir, "ttyS1"), os.path.join(args.work_dir, "ttyS1-out.bin"))
    corrupt = os.environ.get("RIMUD_SYSTEM_CORRUPT_EXPECTED", "0") not in ("", "0")
    append = (f"console=ttyS0 loglevel=3 panic=-1 rdinit=/init "
              f"rimud.step_timeout={int(args.step_timeout)} rimud.corrupt_expected={1 if corrupt else 0}")
    # -append and the console (the first -serial: ttyS0) are set per boot, below.
    command_head = [qemu, "-machine", "pc", "-accel", "tcg", "-m", args.memory, "-smp", str(args.smp),
                    "-nodefaults", "-no-user-config", "-nographic", "-no-reboot", "-rtc", "base=utc",
                    "-kernel", args.kernel, "-initrd", args.initrd]
    if args.icount:
        command_head += ["-icount", args.icount]
    command = ["-serial", f"pipe:{os.path.join(args.work_dir, 'ttyS1')}"]
    artifact_disk = os.path.join(args.work_dir, "artifacts.img")
    if args.artifacts:
        # A raw disk without a file system: the guest writes one tar stream onto it.
        with open(artifact_disk, "wb") as f:
            f.truncate(ARTIFACT_DISK_BYTES)
        command += ["-drive", f"file={artifact_disk},format=raw,if=virtio,cache=unsafe"]
    disks = 1 if args.artifacts else 0
    for size_mib, name, throttle, param in ((args.persistent_disk, "persistent.img", "", "disk"),
                                            (args.slow_disk, "slow.img", SLOW_DISK_THROTTLE, "slow_disk")):
        if not size_mib:
            continue
        # What the guest wrote to the disk survives QEMU's death (it is in the host's page
        # cache); what it had not written yet is lost with the guest's RAM: a power cut.
        # cache=unsafe: the guest's flushes complete once QEMU has written (the guest's view
        # of durability), without the host's own fdatasync, whose time on a busy host would
        # be counted against the guest's flush interval.
        disk = os.path.join(args.work_dir, name)
        with open(disk, "wb") as f:
            f.truncate(size_mib << 20)
        mkfs = shutil.which("mkfs.ext4") or shutil.which("mkfs.ext4", path="/usr/sbin:/sbin") or "mkfs.ext4"
        made = subprocess.run([mkfs, "-q", "-F", "-L", name[:-4], disk], capture_output=True, text=True)
        if made.returncode != 0:
            tally.add("host:disk", False, f"mkfs.ext4 {disk}: {made.stderr.strip()}")
            report_and_exit()
        command += ["-drive", f"file={disk},format=raw,if=virtio,cache=unsafe{throttle}"]
        append += f" rimud.{param}=/dev/vd{'abcdefgh'[disks]}"
        disks += 1
    usb_serial = monitor = None
    if args.usb_serial:
        # QEMU's usb-serial is an FTDI FT232 (the guest's ftdi_sio); the monitor socket lets
        # the host take it away and give it back (device_del / device_add) mid-run.
        usb_base = os.path.join(args.work_dir, "ttyUSB0")
        usb_serial = SerialPeer(usb_base, os.path.join(args.work_dir, "ttyUSB0-out.bin"))
        monitor_path = os.path.join(args.work_dir, "monitor.sock")
        if os.path.exists(monitor_path):
            os.unlink(monitor_path)
        monitor = Monitor(monitor_path)
        command += ["-device", "qemu-xhci,id=xhci", "-chardev", f"pipe,id=usbserial,path={usb_base}",
                    "-device", USB_SERIAL_DEVICE, "-monitor", f"unix:{monitor_path},server=on,wait=off"]
    started = time.monotonic()
    state = {"process": None, "cut": None}
    guest_gone = lambda: state["process"] is None or state["process"].poll() is not None
    requests = HostRequests(serial, files, tally, guest_gone, usb_serial, monitor)
    if args.persistent_disk:
        def power_cut(step, note):
            state["cut"] = (step, note, time.monotonic())
            state["process"].kill()  # SIGKILL: no shutdown, nothing flushed
        requests.power_cut = power_cut
    pump = threading.Thread(target=serial.pump, daemon=True)
    worker = threading.Thread(target=requests.run, daemon=True)
    pump.start()
    worker.start()
    if usb_serial is not None:
        usb_pump = threading.Thread(target=usb_serial.pump, daemon=True)
        usb_pump.start()

    timed_out = False
    boot = 1
    boot_append = ""
    while True:
        boot_time = time.monotonic()
        boot_console = console_path if boot == 1 else os.path.join(args.work_dir, f"console-boot{boot}.log")
        if os.path.exists(boot_console):
            os.unlink(boot_console)
        boot_command = (command_head + ["-append", append + boot_append, "-serial", f"file:{boot_console}"] +
                        command)
        with open(os.path.join(args.work_dir, "qemu-command.txt"), "a" if boot > 1 else "w") as f:
            f.write(" ".join(boot_command) + "\n")
        with open(qemu_log_path, "ab" if boot > 1 else "wb") as qemu_log:
            process = subprocess.Popen(boot_command, stdin=subprocess.DEVNULL, stdout=qemu_log, stderr=subprocess.STDOUT)
        state["process"] = process
        console = ConsoleReader(boot_console, tally, requests, boot_time)
        while process.poll() is None:
            console.poll()
            if time.monotonic() - started > args.timeout:
                timed_out = True
                process.terminate()
                try:
                    process.wait(5)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
                break
            time.sleep(0.05)
        console.flush()
        cut = state["cut"]
        if timed_out or cut is None:
            break
        # The step that asked for the cut ends with it; the next boot starts after it.
        step, note, at = cut
        state["cut"] = None
        tally.ended[step] = 0
        tally.current_step = None
        tally.add(f"host:{step}:power-cut", True,
                  f"QEMU killed {time.monotonic() - at:.2f} s after the request, {at - boot_time:.1f} s into boot {boot} "
                  f"(no shutdown); boot {boot + 1} on the same disks", step, host=True)
        boot += 1
        boot_append = f" rimud.boot={boot} rimud.after_step={step}" + (f" rimud.note={note}" if note else "")
        print(f"system-test: {args.name}: power cut in step {step}; booting again ({boot})")
    elapsed_s = time.monotonic() - started
    requests.finish()
    worker.join(10)
    for t in requests.background:
        t.join(5)
    serial.close(pump)
    if usb_serial is not None:
        usb_serial.close(usb_pump)
        monitor.close()

    if timed_out:
        tally.add("host:timeout", False, f"guest still running after {args.timeout:.0f} s; killed")
    elif process.returncode != 0:
        with open(qemu_log_path, "rb") as f:
            qemu_says = f.read().decode("utf-8", "replace").strip().replace("\n", " | ")[-300:]
        tally.add("host:qemu", False, f"qemu exited {process.returncode}: {qemu_says}")
    if args.artifacts:
        unpack_artifacts(artifact_disk, args.artifacts, tally)
    if not tally.done:
        tally.add("guest:done", False, "the guest never printed GUEST-DONE (crash, panic or timeout)")
    step_checks(tally, steps)
    boot_s = f"{tally.first_line_s:.1f}" if tally.first_line_s is not None else "?"
    print(f"system-test: {args.name}: guest ran {elapsed_s:.1f} s (init started {boot_s} s after QEMU)")
    for step in steps:
        if step in tally.began:
            print(f"system-test:   step {step} started at {tally.began[step]:.1f} s")
    report_and_exit()


if __name__ == "__main__":
    main()
