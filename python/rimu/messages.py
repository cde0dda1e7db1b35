"""The objects of docs/protocol.md as dataclasses, one per message class and nested object.

Each field's meaning is stated once, in the JSON Schema of its class (schema/*.schema.json,
installed as /usr/share/rimud/schema); the names here are the protocol's. rimu.decoding builds
them from parsed JSON, checking every field they declare. A field a newer rimud adds (a
protocol minor) is not declared here and stays readable in the top-level object's ``raw``.

String values that come from a fixed set (sensor state, reason, detector, ...) stay plain
strings: the set is schema/enums.schema.json's, and a client that compares against a few of
them keeps working when a later protocol minor adds one.
"""

from __future__ import annotations

import datetime
from dataclasses import dataclass, field
from typing import Any

from .decoding import parse_time


def _raw() -> Any:
    """The whole object as received: fields this client does not know stay readable."""
    return field(default_factory=dict, repr=False, compare=False)


@dataclass(frozen=True)
class Version:
    release: str
    proto_major: int
    proto_minor: int


@dataclass(frozen=True)
class SensorHealth:
    id: int
    state: str
    reason: str
    since: str | None
    fault_estimate: float
    bias_estimate: float
    confidence: float
    in_use: bool
    isolations: int


@dataclass(frozen=True)
class FaultSummary:
    capability: str
    not_isolable: bool
    last_class: str
    isolated_now: list[int]
    isolations: int


@dataclass(frozen=True)
class BusSource:
    name: str
    state: str
    level: str
    error: str


@dataclass(frozen=True)
class BusSummary:
    state: str
    sources: list[BusSource]


@dataclass(frozen=True)
class Health:
    """A HEALTH object. `method`, `fault` and `bus` are None only from a rimud playing back a
    health journal that has not reached its first recorded object yet."""

    time: str | None
    epoch: int
    sensors: list[SensorHealth]
    method: str | None = None
    fault: FaultSummary | None = None
    specific_force: list[float] | None = None
    specific_force_sigma: list[float] | None = None
    bus: BusSummary | None = None
    raw: dict[str, Any] = _raw()

    @property
    def timestamp(self) -> datetime.datetime | None:
        return parse_time(self.time)

    def sensor(self, sensor_id: int) -> SensorHealth:
        """The sensor with this 1-based id; KeyError if there is none."""
        for s in self.sensors:
            if s.id == sensor_id:
                return s
        raise KeyError(f"no sensor {sensor_id} in HEALTH (ids {[s.id for s in self.sensors]})")

    def in_state(self, state: str) -> list[int]:
        """The ids of the sensors in `state` (``"faulty"``, ``"suspect"``, ...)."""
        return [s.id for s in self.sensors if s.state == state]


@dataclass(frozen=True)
class Drops:
    kernel: int
    malformed: int
    truncated: int
    lost_samples: int
    history_overruns: int
    unknown_source: int
    unknown_node_samples: int


@dataclass(frozen=True)
class NodeClock:
    valid: bool
    settled: bool
    offset_ns: int
    drift_ppm: float


@dataclass(frozen=True)
class NodeStats:
    id: int
    samples: int
    lost: int
    duplicates: int
    out_of_order: int
    reboots: int
    sequence_errors: int
    invalid_samples: int
    flagged_samples: int
    clock_steps: int
    history_overruns: int
    late: int
    fresh_epochs: int
    missing_epochs: int
    stale_epochs: int
    invalid_epochs: int
    foreign_samples: int
    clock: NodeClock


@dataclass(frozen=True)
class LatencySummary:
    count: int
    mean_us: float
    p50_us: float
    p99_us: float
    max_us: float


@dataclass(frozen=True)
class Latencies:
    alignment_wait: LatencySummary
    receipt_to_push: LatencySummary


@dataclass(frozen=True)
class ServerCounters:
    clients: int
    max_clients: int
    accepted: int
    refused_full: int
    dropped_slow: int
    oversized_requests: int
    timed_out_requests: int
    malformed_requests: int
    resets_refused: int


@dataclass(frozen=True)
class Stats:
    """A STATS object. The pipeline's counters are None when rimud plays back a health
    journal (it has no pipeline then; `replay` holds the journal's counts). `frames`,
    `sources`, `replay` and `recorder` stay plain JSON: nested counters whose detail is for
    people (schema/stats.schema.json describes every one)."""

    time: str | None = None
    epochs: int | None = None
    health_changes: int | None = None
    epochs_skipped: int | None = None
    grid_resyncs: int | None = None
    missing: int | None = None
    frames: dict[str, Any] | None = None
    drops: Drops | None = None
    sources: list[dict[str, Any]] | None = None
    bus: BusSummary | None = None
    nodes: list[NodeStats] | None = None
    latency: Latencies | None = None
    server: ServerCounters | None = None
    replay: dict[str, Any] | None = None
    recorder: dict[str, Any] | None = None
    raw: dict[str, Any] = _raw()


@dataclass(frozen=True)
class Config:
    """A CONFIG object: `origin` (the file, or the journal being played back) and the
    effective configuration's tables by name (docs/configuration.md), e.g.
    ``config.settings["fdi"]["detector"]``. `journal` is True when rimud plays back a health
    journal and has no configuration of its own."""

    origin: str
    journal: bool = False
    raw: dict[str, Any] = _raw()

    @property
    def settings(self) -> dict[str, Any]:
        return {k: v for k, v in self.raw.items() if k not in ("class", "origin", "journal")}


@dataclass(frozen=True)
class WatchSettings:
    enable: bool
    epochs: int


@dataclass(frozen=True)
class ResetResult:
    sensor: int
    message: str
