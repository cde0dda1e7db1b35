"""A real rimud for the Python tests: `rimud --replay LOG --socket S --hold` (the replay's
socket) or a live `rimud --config C` whose virtual source is a FIFO the test feeds.

Environment (set by tests/python/CMakeLists.txt): RIMUD_BINARY, RIMU_SAMPLE_LOG.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time

RIMUD = os.environ.get("RIMUD_BINARY", "rimud")
SAMPLE_LOG = os.environ.get("RIMU_SAMPLE_LOG", "")

# Start-up on a loaded 2-core machine under the sanitizers can take seconds.
START_TIMEOUT_S = 30.0
POLL_S = 0.02


class Rimud:
    """rimud as a child process with a private directory; stdout and stderr go to files (a
    replay's health lines would otherwise fill a pipe nobody reads)."""

    def __init__(self, args: list[str], socket_name: str = "rimud.sock", directory: str | None = None) -> None:
        self.dir = directory or tempfile.mkdtemp(prefix="rimu-py-")
        self.socket = os.path.join(self.dir, socket_name)
        self._out = open(os.path.join(self.dir, "stdout"), "w+b")
        self._err = open(os.path.join(self.dir, "stderr"), "w+b")
        argv = [RIMUD] + [a.replace("{socket}", self.socket).replace("{dir}", self.dir) for a in args]
        self.process = subprocess.Popen(argv, stdout=self._out, stderr=self._err, stdin=subprocess.DEVNULL)

    @classmethod
    def replay(cls, log: str = SAMPLE_LOG, speed: str = "max", hold: bool = True) -> "Rimud":
        args = ["--replay", log, "--speed", speed, "--socket", "{socket}"]
        return cls(args + (["--hold"] if hold else []))

    def wait_listening(self) -> None:
        """Returns once the socket accepts a connection (the file appears by rename, already
        listening: protocol.md "Transport"); fails naming rimud's stderr if it exits first."""
        deadline = time.monotonic() + START_TIMEOUT_S
        while True:
            if self.process.poll() is not None:
                raise RuntimeError(f"rimud exited with {self.process.returncode} before listening:\n{self.stderr()}")
            probe = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            try:
                probe.connect(self.socket)
                return
            except OSError as e:
                if e.errno not in (errno.ENOENT, errno.ECONNREFUSED) or time.monotonic() > deadline:
                    raise RuntimeError(f"rimud's socket {self.socket} not listening: {e}\n{self.stderr()}") from None
            finally:
                probe.close()
            time.sleep(POLL_S)

    def wait_stderr(self, text: str, timeout_s: float = START_TIMEOUT_S) -> None:
        deadline = time.monotonic() + timeout_s
        while text not in self.stderr():
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"rimud did not say {text!r}:\n{self.stderr()}")
            time.sleep(POLL_S)

    def stdout(self) -> str:
        self._out.flush()
        with open(self._out.name, encoding="utf-8", errors="replace") as f:
            return f.read()

    def stderr(self) -> str:
        with open(self._err.name, encoding="utf-8", errors="replace") as f:
            return f.read()

    def stop(self, sig: int = signal.SIGTERM) -> int:
        if self.process.poll() is None:
            self.process.send_signal(sig)
        return self.process.wait(timeout=30)

    def close(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait(timeout=30)
        self._out.close()
        self._err.close()
        shutil.rmtree(self.dir, ignore_errors=True)

    def __enter__(self) -> "Rimud":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def free_tcp_port() -> int:
    """A loopback port nothing listens on now (the kernel's choice); rimud binds it moments
    later. A collision in between fails the test with rimud's bind error, not silently."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class LiveRimud(Rimud):
    """The live daemon on a FIFO virtual source, with the Unix socket and a loopback TCP
    listener, and `extra_config` (TOML, "{dir}" its directory); open_bus() opens its bus
    for writing."""

    def __init__(self, tcp_port: int, extra_config: str = "") -> None:
        directory = tempfile.mkdtemp(prefix="rimu-py-live-")
        self.fifo = os.path.join(directory, "bus.fifo")
        os.mkfifo(self.fifo, 0o600)
        config = os.path.join(directory, "rimud.toml")
        with open(config, "w", encoding="utf-8") as f:
            f.write(
                f'[[source]]\nkind = "virtual"\npath = "{self.fifo}"\nname = "vbus0"\n'
                f'[socket]\npath = "{directory}/rimud.sock"\ntcp_port = {tcp_port}\n'
                + extra_config.replace("{dir}", directory)
            )
        super().__init__(["--config", config], directory=directory)
        self.tcp_port = tcp_port
        self._writer: int | None = None

    def open_bus(self) -> None:
        """Opens the writing end of rimud's bus (rimud sees a source with no traffic yet)."""
        deadline = time.monotonic() + START_TIMEOUT_S
        while self._writer is None:
            try:  # ENXIO: rimud has not opened its end yet (fifo(7))
                self._writer = os.open(self.fifo, os.O_WRONLY | os.O_NONBLOCK | os.O_CLOEXEC)
            except OSError as e:
                if e.errno != errno.ENXIO or self.process.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(f"rimud did not open its bus {self.fifo}: {e}\n{self.stderr()}") from None
                time.sleep(POLL_S)

    def close(self) -> None:
        if self._writer is not None:
            os.close(self._writer)
            self._writer = None
        super().close()
