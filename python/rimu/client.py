"""A connection to rimud's health socket (docs/protocol.md): connect, take the VERSION
greeting, send requests, read the objects that come back.

Every read has a deadline, so a stuck or hostile peer ends in an exception, never a hang
(watch() waits for pushes without one unless given a timeout, like ``rimuctl watch``). A
line from the peer is bounded (MAX_LINE_BYTES) and must be one JSON object with a string
``class``; anything else is a ProtocolError naming the peer.
"""

from __future__ import annotations

import collections
import errno as errno_codes
import json
import os
import socket
import time
from collections.abc import Iterator
from typing import Any, Union

from . import messages
from .decoding import decode
from .errors import ConnectError, ProtocolError, ReplyTimeout, ServerError, UnsupportedProtocol

DEFAULT_SOCKET = "/run/rimud/rimud.sock"
DEFAULT_TIMEOUT_S = 5.0

# The protocol majors this client can read (protocol.md, "On connect"): a minor only adds
# fields, which decoding ignores; a new major may change what a field means.
KNOWN_PROTO_MAJORS = (1,)

# The longest line accepted from the peer: far above any HEALTH or STATS object, low enough
# that something that is not rimud cannot make the client eat memory (rimuctl's bound).
MAX_LINE_BYTES = 16 * 1024 * 1024

# HEALTH objects pushed to a watcher while the caller waits for another reply are kept for
# watch() to yield; past this many the oldest go (a caller that never iterates its watch).
MAX_QUEUED_PUSHES = 10_000

_READ_CHUNK = 65536

Address = Union[str, "os.PathLike[str]", tuple[str, int]]


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


def _connect_hint(code: int | None, unix: bool) -> str:
    if code == errno_codes.ENOENT:
        return " (is rimud running? is the socket path right?)"
    if code == errno_codes.ECONNREFUSED:
        if unix:
            return " (the socket file exists but nothing listens: rimud is not running)"
        return " (nothing listens there: rimud is not running or has no TCP listener)"
    if code in (errno_codes.EACCES, errno_codes.EPERM):
        return " (ask for membership in the socket's group, e.g. rimud, or use sudo)"
    return ""


class Client:
    """One connection to rimud.

    `address` is the Unix socket's path (default /run/rimud/rimud.sock) or a ``(host, port)``
    pair for rimud's loopback TCP listener. `timeout` bounds the connect, the greeting and
    every reply, in seconds. Use it as a context manager, or call close().

        with rimu.Client() as rimud:
            print(rimud.health().in_state("faulty"))
    """

    def __init__(self, address: Address = DEFAULT_SOCKET, timeout: float = DEFAULT_TIMEOUT_S) -> None:
        self.timeout = timeout
        self._buffer = bytearray()
        self._pushed: collections.deque[dict[str, Any]] = collections.deque(maxlen=MAX_QUEUED_PUSHES)
        self._watching = False
        if isinstance(address, tuple):
            host, port = address
            self.peer = f"{host}:{port}"
            try:
                self._socket = socket.create_connection((host, port), timeout=timeout)
            except socket.timeout:
                raise ConnectError(f"cannot connect to rimud at {self.peer}: no answer within {timeout} s") from None
            except OSError as e:
                raise ConnectError(
                    f"cannot connect to rimud at {self.peer}: {e.strerror or e}{_connect_hint(e.errno, False)}",
                    e.errno,
                ) from None
        else:
            self.peer = os.fspath(address)
            sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            sock.settimeout(timeout)
            try:
                sock.connect(self.peer)
            except socket.timeout:
                sock.close()
                raise ConnectError(
                    f"cannot connect to rimud at {self.peer}: no answer within {timeout} s (rimud busy or stuck?)"
                ) from None
            except OSError as e:
                sock.close()
                raise ConnectError(
                    f"cannot connect to rimud at {self.peer}: {e.strerror or e}{_connect_hint(e.errno, True)}",
                    e.errno,
                ) from None
            self._socket = sock
        try:
            self.version = self._negotiate()
        except BaseException:
            self.close()
            raise

    # -- the protocol's requests -------------------------------------------------------------

    def health(self) -> messages.Health:
        """``?HEALTH;``: the state after the latest epoch."""
        return decode(messages.Health, self.request("?HEALTH;", "HEALTH"))

    def stats(self) -> messages.Stats:
        """``?STATS;``: the daemon's counters."""
        return decode(messages.Stats, self.request("?STATS;", "STATS"))

    def config(self) -> messages.Config:
        """``?CONFIG;``: the effective configuration."""
        return decode(messages.Config, self.request("?CONFIG;", "CONFIG"))

    def reset(self, sensor: int) -> messages.ResetResult:
        """``?RESET={"sensor":N};``: clears sensor N's (1-based) latched fault. rimud refuses
        (ServerError) a peer that is not root or in an admin group, a sensor that does not
        exist, and one with nothing to reset."""
        if isinstance(sensor, bool) or not isinstance(sensor, int):
            raise TypeError(f"reset: sensor must be an integer (1-based), not {sensor!r}")
        return decode(messages.ResetResult, self.request(f'?RESET={{"sensor":{sensor}}};', "RESET"))

    def watch_settings(self) -> messages.WatchSettings:
        """``?WATCH;``: this connection's watch settings, unchanged."""
        return decode(messages.WatchSettings, self.request("?WATCH;", "WATCH"))

    def watch(self, epochs: int = 0, timeout: float | None = None) -> Iterator[messages.Health]:
        """HEALTH objects as rimud pushes them: the current one first, then one on every health
        change and, with `epochs` N > 0, one every Nth epoch. Waits for each without limit
        unless `timeout` (seconds) is given (then ReplyTimeout). Leaving the loop stops the
        pushes (``?WATCH={"enable":false}``).

            for health in rimud.watch():
                if health.in_state("faulty"): ...
        """
        if isinstance(epochs, bool) or not isinstance(epochs, int) or not 0 <= epochs <= 0xFFFFFFFF:
            raise ValueError(f"watch: epochs must be an integer from 0 to 4294967295, not {epochs!r}")
        self.request(f'?WATCH={{"enable":true,"epochs":{epochs}}};', "WATCH")
        self._watching = True
        try:
            while True:
                if self._pushed:
                    obj = self._pushed.popleft()
                else:
                    obj = self.next_object(timeout)
                    cls = obj["class"]
                    if cls == "ERROR":
                        raise ServerError("?WATCH", str(obj.get("message", obj)), obj)
                    if cls != "HEALTH":
                        raise ProtocolError(f"rimud at {self.peer} pushed a {cls} object to a watcher: {obj}")
                yield decode(messages.Health, obj)
        finally:
            self._watching = False
            self._pushed.clear()
            self._stop_watching()

    # -- the line protocol underneath --------------------------------------------------------

    def request(self, line: str, expected_class: str) -> dict[str, Any]:
        """Sends one request line (a newline is added) and returns the reply of class
        `expected_class` as parsed JSON; an ERROR reply raises ServerError. HEALTH objects
        pushed meanwhile to a watch are kept for it."""
        self.send(line)
        while True:
            obj = self.next_object(self.timeout)
            cls = obj["class"]
            if cls == expected_class:
                return obj
            if cls == "ERROR":
                raise ServerError(line, str(obj.get("message", obj)), obj)
            if cls == "HEALTH":
                if self._watching:
                    self._pushed.append(obj)
                continue  # pushed to a watcher (this one or a left one), not our answer
            raise ProtocolError(f"rimud at {self.peer} answered {line} with class '{cls}', expected {expected_class}")

    def send(self, line: str) -> None:
        if "\n" in line or "\r" in line:
            raise ValueError("a request is one line: no newline inside")
        try:
            self._socket.sendall(line.encode("utf-8") + b"\n")
        except OSError as e:
            raise ProtocolError(f"sending to rimud at {self.peer} failed: {e.strerror or e}") from None

    def next_object(self, timeout: float | None) -> dict[str, Any]:
        """The next object from the peer, waiting at most `timeout` seconds (None: no limit)."""
        line = self._read_line(timeout)
        try:
            text = line.decode("utf-8")
        except UnicodeDecodeError as e:
            raise ProtocolError(f"rimud at {self.peer} sent a line that is not UTF-8 ({e})") from None
        try:
            obj = json.loads(text, parse_constant=_reject_constant)
        except ValueError as e:
            raise ProtocolError(f"rimud at {self.peer} sent a line that is not JSON ({e}): {text[:80]!r}") from None
        except RecursionError:  # json's decoder recurses per nesting level
            raise ProtocolError(f"rimud at {self.peer} sent a line nested too deeply to be a protocol object") from None
        if not isinstance(obj, dict):
            raise ProtocolError(f"rimud at {self.peer} sent a line that is JSON but not an object: {text[:80]}")
        if not isinstance(obj.get("class"), str):
            raise ProtocolError(f"rimud at {self.peer} sent an object without a string 'class': {text[:80]}")
        return obj

    def close(self) -> None:
        self._socket.close()

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- internals ---------------------------------------------------------------------------

    def _negotiate(self) -> messages.Version:
        greeting = self.next_object(self.timeout)
        if greeting["class"] == "ERROR":  # e.g. "too many clients (256 connected)", then closed
            raise ServerError("the connection", str(greeting.get("message", greeting)), greeting)
        if greeting["class"] != "VERSION":
            raise ProtocolError(f"{self.peer} did not greet with a VERSION object (is it rimud?): {greeting}")
        version = decode(messages.Version, greeting)
        if version.proto_major not in KNOWN_PROTO_MAJORS:
            known = ", ".join(str(m) for m in KNOWN_PROTO_MAJORS)
            raise UnsupportedProtocol(
                f"rimud at {self.peer} (release {version.release}) speaks protocol "
                f"{version.proto_major}.{version.proto_minor}; this client knows protocol major {known} "
                f"only: use the rimu package of that rimud release",
                version.proto_major,
                version.proto_minor,
            )
        return version

    def _read_line(self, timeout: float | None) -> bytes:
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            end = self._buffer.find(b"\n")
            if end >= 0:
                line = bytes(self._buffer[:end])
                del self._buffer[: end + 1]
                return line
            if len(self._buffer) > MAX_LINE_BYTES:
                raise ProtocolError(f"rimud at {self.peer} sent a line longer than {MAX_LINE_BYTES} bytes")
            if deadline is None:
                self._socket.settimeout(None)
            else:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise ReplyTimeout(f"no reply from rimud at {self.peer} within {timeout} s")
                self._socket.settimeout(remaining)
            try:
                chunk = self._socket.recv(_READ_CHUNK)
            except socket.timeout:
                raise ReplyTimeout(f"no reply from rimud at {self.peer} within {timeout} s") from None
            except OSError as e:
                raise ProtocolError(f"reading from rimud at {self.peer} failed: {e.strerror or e}") from None
            if not chunk:
                what = "in the middle of a line" if self._buffer else ""
                raise ProtocolError(f"rimud at {self.peer} closed the connection {what}".rstrip())
            self._buffer += chunk

    def _stop_watching(self) -> None:
        # Pushes already in flight come before the WATCH reply; request() skips them.
        try:
            self.request('?WATCH={"enable":false};', "WATCH")
        except (ProtocolError, ServerError):
            pass  # the connection is gone or broken; the caller sees that on its next request


def connect(address: Address = DEFAULT_SOCKET, timeout: float = DEFAULT_TIMEOUT_S) -> Client:
    """Client(address, timeout): a connection to rimud, its VERSION greeting checked."""
    return Client(address, timeout)
