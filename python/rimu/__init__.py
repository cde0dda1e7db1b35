"""rimu: a client for rimud's health socket (docs/protocol.md), standard library only.

    import rimu
    with rimu.connect("/run/rimud/rimud.sock") as rimud:
        health = rimud.health()
        print(health.epoch, health.in_state("faulty"))
        for health in rimud.watch():
            ...

The objects are dataclasses (rimu.messages, built by rimu.decoding); each field's meaning is in the JSON Schema of its
class (/usr/share/rimud/schema). Errors are RimuError subclasses (rimu.errors).
"""

from .client import DEFAULT_SOCKET, KNOWN_PROTO_MAJORS, Client, connect
from .errors import ConnectError, ProtocolError, ReplyTimeout, RimuError, ServerError, UnsupportedProtocol
from .decoding import decode, parse_time
from .messages import (
    DETECTORS,
    FDI_CAPABILITIES,
    HEALTH_REASONS,
    ISOLATION_CLASSES,
    SENSOR_STATES,
    SETUP_WARNING_CODES,
    BusSource,
    BusSummary,
    Config,
    FaultSummary,
    Health,
    ResetResult,
    SensorHealth,
    SetupCheck,
    SetupNode,
    SetupParity,
    SetupWarning,
    Stats,
    UnknownId,
    Version,
    WatchSettings,
)

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_SOCKET",
    "DETECTORS",
    "FDI_CAPABILITIES",
    "HEALTH_REASONS",
    "ISOLATION_CLASSES",
    "KNOWN_PROTO_MAJORS",
    "SENSOR_STATES",
    "SETUP_WARNING_CODES",
    "BusSource",
    "BusSummary",
    "Client",
    "Config",
    "ConnectError",
    "FaultSummary",
    "Health",
    "ProtocolError",
    "ReplyTimeout",
    "ResetResult",
    "RimuError",
    "SensorHealth",
    "ServerError",
    "SetupCheck",
    "SetupNode",
    "SetupParity",
    "SetupWarning",
    "Stats",
    "UnknownId",
    "UnsupportedProtocol",
    "Version",
    "WatchSettings",
    "connect",
    "decode",
    "parse_time",
]
