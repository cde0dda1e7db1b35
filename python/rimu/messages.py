"""The objects of docs/protocol.md as dataclasses, one per message class and nested object.

Each field's meaning is stated once, in the JSON Schema of its class (schema/*.schema.json,
installed as /usr/share/rimud/schema); the names here are the protocol's. rimu.decoding builds
them from parsed JSON, checking every field they declare. A field a newer rimud adds (a
protocol minor) is not declared here and stays readable in the top-level object's ``raw``.

String values that come from a fixed set (sensor state, reason, detector, ...) stay plain
strings: the set is schema/enums.schema.json's (the ones this client knows are below, e.g.
SENSOR_STATES), and a client that compares against a few of them keeps working when a later
protocol minor adds one.

Fields protocol 1.1 added have defaults (what a 1.0 rimud meant by their absence), so this
client still reads a 1.0 rimud: SensorHealth.fault_sigma 0.0 and onset None, Health.detector
None and warnings [], Stats.setup None.
"""

from __future__ import annotations

import datetime
from dataclasses import dataclass, field
from typing import Any

from .decoding import parse_time


# The fixed sets of schema/enums.schema.json as of protocol 1.1 (tests/python checks them
# against the schema). A newer rimud may send others: compare, do not assume exhaustiveness.
SENSOR_STATES = ("ok", "suspect", "faulty", "stale", "invalid", "settling")
HEALTH_REASONS = (
    "none",
    "parity_single",
    "parity_double",
    "flat_line",
    "no_data",
    "no_measurement",
    "node_saturated",
    "node_self_test_failed",
    "node_over_temperature",
    "non_finite",
    "bias_drift",
    "not_judged",
    "clock_settling",
    "dynamics",
)
DETECTORS = ("epsa", "modified-epsa", "sequential")
ISOLATION_CLASSES = ("none", "fault1", "fault2", "fault3", "sequential_single", "sequential_pair", "bias_drift",
                     "flat_line")
FDI_CAPABILITIES = ("single_and_double", "single_only", "detection_only", "none", "settling")
SETUP_WARNING_CODES = ("config_unit", "unknown_node_ids", "node_not_configured", "node_never_heard",
                       "sample_rate_mismatch", "parity_too_large", "parity_too_small")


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
    """One sensor's health. `state` ``settling`` (reason ``not_judged`` or ``clock_settling``)
    means no verdict yet, at a start or after a ?RESET: not healthy, not blamed (`judged`)."""

    id: int
    state: str
    reason: str
    since: str | None
    fault_estimate: float
    bias_estimate: float
    confidence: float
    in_use: bool
    isolations: int
    fault_sigma: float = 0.0
    onset: str | None = None

    @property
    def judged(self) -> bool:
        """Whether the engine has a verdict on it (any state but ``settling``)."""
        return self.state != "settling"

    @property
    def since_time(self) -> datetime.datetime | None:
        return parse_time(self.since)

    @property
    def onset_time(self) -> datetime.datetime | None:
        """The estimated start of the fault, at or before `since`; None when not estimated."""
        return parse_time(self.onset)


@dataclass(frozen=True)
class FaultSummary:
    capability: str
    not_isolable: bool
    last_class: str
    isolated_now: list[int]
    isolations: int


@dataclass(frozen=True)
class SetupWarning:
    """A setup that does not match the data (docs/daemon.md, "Setup check"): `key` the
    configuration key to look at and `suggestion` its likely value, None when there is none."""

    code: str
    message: str
    key: str | None
    suggestion: str | None
    nodes: list[int]
    since: str | None

    @property
    def since_time(self) -> datetime.datetime | None:
        return parse_time(self.since)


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
    """A HEALTH object. `detector`, `method`, `fault` and `bus` are None only from a rimud
    playing back a health journal that has not reached its first recorded object yet
    (`detector` also from a 1.0 rimud, whose `method` held the detector's name)."""

    time: str | None
    epoch: int
    sensors: list[SensorHealth]
    detector: str | None = None
    method: str | None = None
    fault: FaultSummary | None = None
    specific_force: list[float] | None = None
    specific_force_sigma: list[float] | None = None
    bus: BusSummary | None = None
    warnings: list[SetupWarning] = field(default_factory=list)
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

    def warning(self, code: str) -> SetupWarning | None:
        """The setup warning with this code in force, or None."""
        return next((w for w in self.warnings if w.code == code), None)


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
    # Absent from an older rimud's STATS.
    max_clients_per_user: int | None = None
    admin_reserve: int | None = None
    refused_per_user: int | None = None
    closed_idle: int | None = None


@dataclass(frozen=True)
class SetupNode:
    """A configured node as the setup check saw it: `rate_hz` None until measured."""

    id: int
    can_id: str
    frames: int
    rate_hz: float | None


@dataclass(frozen=True)
class UnknownId:
    """A CAN ID no configured node has; `looks_like_node` when its frames have the sample layout."""

    can_id: str
    frames: int
    looks_like_node: bool
    rate_hz: float | None


@dataclass(frozen=True)
class SetupParity:
    """The healthy-start parity check: `median_ratio` None until its window closes."""

    epochs: int
    median_ratio: float | None


@dataclass(frozen=True)
class SetupCheck:
    """STATS `setup`: the setup check's warnings (as HEALTH's) and what it measured."""

    warnings: list[SetupWarning]
    nodes: list[SetupNode]
    unknown_ids: list[UnknownId]
    parity: SetupParity


@dataclass(frozen=True)
class Stats:
    """A STATS object. The pipeline's counters are None when rimud plays back a health
    journal (it has no pipeline then; `replay` holds the journal's counts). `frames`,
    `sources`, `replay`, `recorder` and `log` stay plain JSON: nested counters whose detail is for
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
    setup: SetupCheck | None = None
    log: dict[str, Any] | None = None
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
