"""What can go wrong talking to rimud, one exception class per thing a caller acts on.

Every exception is a RimuError. Its message names the socket (or address) and what was wrong,
in words an operator can act on: the same split rimuctl makes between "rimud said no" (exit 1)
and "rimud could not be reached or is not rimud" (exit 2).
"""

from __future__ import annotations

from typing import Any


class RimuError(Exception):
    """Base class of every error this package raises."""


class ConnectError(RimuError):
    """The socket could not be reached: no such file, nothing listening, permission denied."""

    def __init__(self, message: str, errno: int | None = None) -> None:
        super().__init__(message)
        self.errno = errno


class ProtocolError(RimuError):
    """The peer broke docs/protocol.md: a line that is not a JSON object, a field of the wrong
    type, a missing VERSION greeting, a closed connection, or no reply in time. The peer is
    not rimud, or not one this client can talk to."""


class ReplyTimeout(ProtocolError):
    """No complete reply within the timeout (rimud busy or stuck)."""


class UnsupportedProtocol(ProtocolError):
    """rimud greeted with a proto_major this client does not know (protocol.md, "On connect":
    a major changes when a field changes meaning or disappears)."""

    def __init__(self, message: str, proto_major: int, proto_minor: int) -> None:
        super().__init__(message)
        self.proto_major = proto_major
        self.proto_minor = proto_minor


class ServerError(RimuError):
    """rimud answered a request with an ERROR object; `message` is the server's text and
    `request` the request line that got it."""

    def __init__(self, request: str, message: str, reply: dict[str, Any]) -> None:
        super().__init__(f"rimud answered {request} with ERROR: {message}")
        self.request = request
        self.message = message
        self.reply = reply
