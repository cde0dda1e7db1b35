"""The rimu Python client against a real rimud (replay with --socket, and the live daemon on a
FIFO bus for the loopback TCP listener), and against scripted peers for what rimud never sends
(garbage, a future protocol major, silence): each must end in an exception, never a hang.

    RIMUD_BINARY=... RIMU_SAMPLE_LOG=... PYTHONPATH=python python3 -m unittest discover tests/python
"""

from __future__ import annotations

import dataclasses
import errno
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rimu
import rimu.client
from rimud_process import Rimud, LiveRimud, free_tcp_port

RIMUD_VERSION = os.environ.get("RIMUD_VERSION", "")
EXAMPLES = os.path.join(os.environ.get("RIMU_PYTHON_DIR", ""), "examples")
SCHEMA_DIR = os.environ.get("RIMU_SCHEMA_DIR", "")
SAMPLE_LOG_PATH = os.environ.get("RIMU_SAMPLE_LOG", "")

# The sample log (daemon/samples/sample.toml): node 3 takes a bias step at 4 s and is isolated.
FAULTY_SENSOR = 3
SENSORS = 7


class HeldReplayRig(unittest.TestCase):
    """One `rimud --replay sample.log --speed max --socket S --hold` per class: the log is
    done, the socket serves its final state."""

    @classmethod
    def setUpClass(cls) -> None:
        cls.rimud = Rimud.replay()
        cls.rimud.wait_listening()
        cls.rimud.wait_stderr("rimud: replayed")

    @classmethod
    def tearDownClass(cls) -> None:
        cls.rimud.close()

    def connect(self) -> rimu.Client:
        client = rimu.connect(self.rimud.socket, timeout=10)
        self.addCleanup(client.close)
        return client


class HeldReplay(HeldReplayRig):
    def test_version_is_negotiated_from_the_greeting(self) -> None:
        c = self.connect()
        self.assertIsInstance(c.version, rimu.Version)
        self.assertEqual(c.version.proto_major, 1)
        self.assertIn(c.version.proto_major, rimu.KNOWN_PROTO_MAJORS)
        self.assertGreaterEqual(c.version.proto_minor, 0)
        self.assertEqual(c.version.release, RIMUD_VERSION, "rimud's release")
        self.assertEqual(rimu.__version__, RIMUD_VERSION, "the client is released with rimud")

    def test_health_is_typed_and_shows_the_isolated_sensor(self) -> None:
        h = self.connect().health()
        self.assertIsInstance(h, rimu.Health)
        self.assertGreater(h.epoch, 1000)  # 12 s at 100 Hz
        self.assertEqual([s.id for s in h.sensors], list(range(1, SENSORS + 1)))
        self.assertTrue(all(isinstance(s, rimu.SensorHealth) for s in h.sensors))
        self.assertEqual(h.in_state("faulty"), [FAULTY_SENSOR])
        faulty = h.sensor(FAULTY_SENSOR)
        self.assertEqual(faulty.reason, "parity_single")
        self.assertGreater(abs(faulty.fault_estimate), 0.04)  # the 0.08 m/s^2 step
        self.assertIsNotNone(faulty.since)
        self.assertIsInstance(h.fault, rimu.FaultSummary)
        self.assertGreaterEqual(h.fault.isolations, 1)
        self.assertIsInstance(h.bus, rimu.BusSummary)
        self.assertEqual(len(h.specific_force), 3)
        self.assertEqual(h.timestamp.year, 2023)  # the log's 1700000000 s
        with self.assertRaises(KeyError):
            h.sensor(SENSORS + 1)

    def test_health_carries_the_protocol_1_1_fields(self) -> None:
        c = self.connect()
        self.assertEqual((c.version.proto_major, c.version.proto_minor), (1, 1))
        h = c.health()
        self.assertIn(h.detector, rimu.DETECTORS)
        self.assertEqual(h.detector, c.config().settings["fdi"]["detector"])
        self.assertEqual(h.warnings, [], "the sample's own configuration matches its data")
        self.assertIn(h.fault.last_class, ("sequential_single", "fault1"))
        for s in h.sensors:
            self.assertIn(s.state, rimu.SENSOR_STATES)
            self.assertIn(s.reason, rimu.HEALTH_REASONS)
            self.assertTrue(s.judged, "12 s in, every sensor has a verdict")
        faulty = h.sensor(FAULTY_SENSOR)
        self.assertGreater(faulty.fault_sigma, 0.0)
        # rimu-sim's truth (daemon/samples/sample.truth.json): a 0.08 m/s^2 step at 4 s.
        self.assertLess(abs(faulty.fault_estimate - 0.08), 3 * faulty.fault_sigma + 0.005)
        self.assertIsNotNone(faulty.onset)
        self.assertLessEqual(faulty.onset_time, faulty.since_time, "onset at or before the isolation")
        self.assertEqual(faulty.onset_time.year, 2023)
        healthy = h.sensor(1)
        self.assertEqual((healthy.fault_estimate, healthy.fault_sigma, healthy.onset), (0.0, 0.0, None))

    def test_stats_setup_is_typed(self) -> None:
        setup = self.connect().stats().setup
        self.assertIsInstance(setup, rimu.SetupCheck)
        self.assertEqual(setup.warnings, [])
        self.assertEqual([n.id for n in setup.nodes], list(range(1, SENSORS + 1)))
        self.assertEqual(setup.nodes[2].can_id, "0x103", "node 3 on base 0x100, in hex")
        self.assertAlmostEqual(setup.nodes[0].rate_hz, 100.0, delta=1.0)
        self.assertGreater(setup.nodes[0].frames, 1000)
        self.assertEqual(setup.unknown_ids, [])
        self.assertIsInstance(setup.parity, rimu.SetupParity)
        self.assertGreaterEqual(setup.parity.epochs, 100)
        self.assertIsInstance(setup.parity.median_ratio, float)

    def test_stats_are_typed(self) -> None:
        s = self.connect().stats()
        self.assertIsInstance(s, rimu.Stats)
        self.assertGreater(s.epochs, 1000)
        self.assertEqual([n.id for n in s.nodes], list(range(1, SENSORS + 1)))
        self.assertGreater(s.nodes[0].samples, 1000)
        self.assertIsInstance(s.nodes[0].clock.drift_ppm, float)
        self.assertIsInstance(s.nodes[0].clock.offset_ns, int)  # whole nanoseconds, not rounded to a float
        self.assertGreaterEqual(s.server.clients, 1)
        self.assertEqual(s.drops.malformed, 0)
        self.assertGreater(s.latency.alignment_wait.count, 0)
        self.assertTrue(s.replay["finished"])
        self.assertGreater(s.replay["frames"], 0)

    def test_config_is_the_effective_configuration(self) -> None:
        cfg = self.connect().config()
        self.assertIsInstance(cfg, rimu.Config)
        self.assertFalse(cfg.journal)
        self.assertEqual(cfg.settings["imu"]["node_count"], SENSORS)
        self.assertIn(cfg.settings["fdi"]["detector"], ("epsa", "modified-epsa", "sequential"))

    def test_watch_settings_start_off(self) -> None:
        self.assertEqual(self.connect().watch_settings(), rimu.WatchSettings(enable=False, epochs=0))

    def test_server_error_is_an_exception_naming_the_error(self) -> None:
        c = self.connect()
        with self.assertRaises(rimu.ServerError) as caught:
            c.request("?BOGUS;", "BOGUS")
        self.assertEqual(caught.exception.request, "?BOGUS;")
        self.assertEqual(caught.exception.reply["class"], "ERROR")
        self.assertIn("BOGUS", caught.exception.message)
        self.assertIn("ERROR", str(caught.exception))
        with self.assertRaises(rimu.ServerError) as caught:
            c.reset(SENSORS + 2)
        self.assertIn(f"sensor {SENSORS + 2}", caught.exception.message)
        # The connection stays usable after an ERROR (protocol.md, ERROR).
        self.assertEqual(c.health().epoch, c.stats().epochs)

    def test_watch_after_the_end_yields_the_current_state_then_times_out(self) -> None:
        c = self.connect()
        watch = c.watch(timeout=0.5)
        first = next(watch)
        self.assertIsInstance(first, rimu.Health)
        self.assertEqual(first.epoch, c.health().epoch, "a held replay's state does not move")
        with self.assertRaises(rimu.ReplyTimeout):
            next(watch)
        self.assertEqual(c.watch_settings().enable, False, "leaving the watch stops the pushes")


    def test_example_scripts_run(self) -> None:
        def run(script: str, *args: str) -> subprocess.CompletedProcess:
            return subprocess.run([sys.executable, os.path.join(EXAMPLES, script), *args], capture_output=True,
                                  text=True, timeout=60)

        once = run("health_once.py", self.rimud.socket)
        self.assertEqual(once.returncode, 0, once.stderr)
        self.assertIn(f"sensor {FAULTY_SENSOR}: faulty", once.stdout)
        watch = run("watch_faults.py", "--socket", self.rimud.socket, "--exit-on-fault")
        self.assertEqual(watch.returncode, 1, watch.stderr)
        self.assertIn(f"sensor {FAULTY_SENSOR}: - -> faulty (parity_single)", watch.stdout)
        absent = run("health_once.py", self.rimud.socket + ".absent")
        self.assertEqual(absent.returncode, 2)
        self.assertIn("is rimud running?", absent.stderr)
        bad = run("reset_sensor.py", str(SENSORS + 1), self.rimud.socket)
        self.assertEqual(bad.returncode, 1)
        self.assertIn(f"sensor {SENSORS + 1} does not exist", bad.stderr)


class ResetOnAHeldReplay(HeldReplayRig):
    """?RESET changes the state the other tests read: a rimud of its own."""

    def test_reset_clears_the_latched_fault_or_is_refused(self) -> None:
        c = self.connect()
        if os.geteuid() == 0:
            # Root may reset (protocol.md "?RESET authorisation").
            result = c.reset(FAULTY_SENSOR)
            self.assertEqual(result.sensor, FAULTY_SENSOR)
            self.assertTrue(result.message.startswith(f"sensor {FAULTY_SENSOR} reset: faulty -> settling"),
                            result.message)
            # The held replay runs no further epoch: released, and not judged since.
            released = c.health().sensor(FAULTY_SENSOR)
            self.assertEqual((released.state, released.reason), ("settling", "not_judged"))
            self.assertEqual(released.confidence, 0.0, "no verdict, so no belief in one")
            self.assertFalse(released.in_use)
            self.assertFalse(released.judged)
            self.assertEqual((released.fault_estimate, released.fault_sigma, released.onset), (0.0, 0.0, None))
            self.assertEqual(released.isolations, 1)
            with self.assertRaises(rimu.ServerError) as caught:
                c.reset(FAULTY_SENSOR)
            self.assertIn("has no latched fault", caught.exception.message)
        else:
            with self.assertRaises(rimu.ServerError) as caught:
                c.reset(FAULTY_SENSOR)
            self.assertIn(f"uid {os.geteuid()} is not root", caught.exception.message)
        with self.assertRaises(TypeError):
            c.reset("3")  # type: ignore[arg-type]



class MisconfiguredReplay(unittest.TestCase):
    """The sample's 7 nodes replayed with `imu.node_count = 6`: node 7's frames are heard on an
    ID no configured node has, and HEALTH and STATS say so as SetupWarning objects."""

    def test_setup_warnings_are_typed_in_health_and_stats(self) -> None:
        directory = tempfile.mkdtemp(prefix="rimu-py-setup-")
        config = os.path.join(directory, "six.toml")
        with open(config, "w", encoding="utf-8") as f:
            f.write("[imu]\nnode_count = 6\n")
        with Rimud(["--replay", SAMPLE_LOG_PATH, "--speed", "max", "--socket", "{socket}", "--hold", "--config", config],
                   directory=directory) as rimud:
            rimud.wait_listening()
            rimud.wait_stderr("rimud: replayed")
            with rimu.connect(rimud.socket, timeout=10) as c:
                h = c.health()
                setup = c.stats().setup
        self.assertEqual(len(h.sensors), 6)
        self.assertTrue(h.warnings, "a seventh node on the bus is worth a warning")
        for w in h.warnings:
            self.assertIsInstance(w, rimu.SetupWarning)
            self.assertIn(w.code, rimu.SETUP_WARNING_CODES)
            self.assertTrue(w.message)
            self.assertIsNotNone(w.since_time, "raised from the data, not at load")
        heard = h.warning("node_not_configured")
        self.assertIsNotNone(heard, [w.code for w in h.warnings])
        self.assertEqual(heard.nodes, [7])
        self.assertEqual(heard.key, "imu.node_count")
        self.assertEqual(heard.suggestion, "7")
        self.assertEqual(setup.warnings, h.warnings, "STATS carries HEALTH's warnings")
        self.assertIn("0x107", [u.can_id for u in setup.unknown_ids])
        seventh = next(u for u in setup.unknown_ids if u.can_id == "0x107")
        self.assertTrue(seventh.looks_like_node)
        self.assertAlmostEqual(seventh.rate_hz, 100.0, delta=1.0)


class ResetOnAPacedReplay(unittest.TestCase):
    """?RESET while epochs run: the released sensor is settling/not_judged until an epoch has
    judged it, then what that epoch says (the sample's bias persists, so it is isolated again)."""

    def test_released_sensor_is_settling_until_its_next_epoch_judges_it(self) -> None:
        if os.geteuid() != 0:
            self.skipTest("?RESET needs root or an admin group (ResetOnAHeldReplay covers the refusal)")
        with Rimud.replay(speed="1", hold=True) as rimud:
            rimud.wait_listening()
            with rimu.connect(rimud.socket, timeout=10) as c:
                for h in c.watch(timeout=20):  # changes only: until the isolation
                    if h.sensor(FAULTY_SENSOR).state == "faulty":
                        break
                result = c.reset(FAULTY_SENSOR)
                self.assertIn("faulty -> settling", result.message)
                after = self._states_after_reset(c)
        settling = [(e, s) for e, s in after if s.state == "settling"]
        judged = [(e, s) for e, s in after if s.judged]
        self.assertTrue(judged, f"never judged again after the reset: {after}")
        first_judged_epoch = judged[0][0]
        for epoch, s in settling:
            self.assertLess(epoch, first_judged_epoch, "settling only until the first verdict")
            self.assertEqual((s.reason, s.confidence, s.in_use), ("not_judged", 0.0, False))
        self.assertIn(judged[0][1].state, ("ok", "suspect", "faulty"))

    @staticmethod
    def _states_after_reset(c: rimu.Client) -> list[tuple[int, rimu.SensorHealth]]:
        """Sensor FAULTY_SENSOR in the pushes after a reset, epoch by epoch, until it is judged
        and one more epoch has passed."""
        seen: list[tuple[int, rimu.SensorHealth]] = []
        for h in c.watch(epochs=1, timeout=20):
            s = h.sensor(FAULTY_SENSOR)
            seen.append((h.epoch, s))
            if s.judged and seen[0][0] < h.epoch:
                break
        return seen


class PacedReplay(unittest.TestCase):
    """watch() on a replay paced as recorded: pushes arrive while the log plays."""

    def test_watch_streams_epochs_and_changes(self) -> None:
        with Rimud.replay(speed="1", hold=False) as rimud:
            rimud.wait_listening()
            with rimu.connect(rimud.socket, timeout=10) as c:
                seen = []
                for h in c.watch(epochs=10, timeout=10):
                    seen.append(h)
                    if len(seen) == 12:
                        break
                # Interleaved with the pushes, requests still get their replies.
                self.assertGreater(c.stats().epochs, 0)
                self.assertFalse(c.watch_settings().enable)
            rimud.stop()
        epochs = [h.epoch for h in seen]
        self.assertEqual(epochs, sorted(epochs), "pushes come in epoch order")
        later = epochs[1:]  # the first is the state at the moment of ?WATCH
        self.assertGreater(len(set(e // 10 for e in later)), 5, f"pushed every 10th epoch: {epochs}")
        for h in seen[1:]:
            self.assertEqual(len(h.sensors), SENSORS)


class LiveDaemonOverTcp(unittest.TestCase):
    """The live daemon's loopback TCP listener: the same client over (host, port)."""

    def test_tcp_client_and_refused_reset(self) -> None:
        port = free_tcp_port()
        with LiveRimud(port) as rimud:
            rimud.open_bus()
            rimud.wait_listening()
            with rimu.connect(("127.0.0.1", port), timeout=10) as c:
                self.assertEqual(c.peer, f"127.0.0.1:{port}")
                self.assertEqual(c.version.proto_major, 1)
                h = c.health()
                self.assertEqual(len(h.sensors), SENSORS)
                # No frame yet: nothing judged, and said so (not `ok` 1.0).
                self.assertEqual({(s.state, s.reason) for s in h.sensors}, {("settling", "not_judged")})
                self.assertEqual({s.confidence for s in h.sensors}, {0.0})
                self.assertEqual(h.fault.capability, "settling")
                self.assertIsInstance(c.stats().setup, rimu.SetupCheck)
                self.assertEqual(c.stats().sources[0]["name"], "vbus0")
                self.assertEqual(c.config().settings["socket"]["tcp_port"], port)
                # TCP peers have no credentials and are always refused (protocol.md).
                with self.assertRaises(rimu.ServerError) as caught:
                    c.reset(1)
                self.assertIn("?RESET refused", caught.exception.message)
            self.assertEqual(rimud.stop(), 0, rimud.stderr())


def _schema(name: str) -> dict:
    with open(os.path.join(SCHEMA_DIR, name), encoding="utf-8") as f:
        return json.load(f)


def _declared(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)} - {"raw"}


class DataclassesAgainstTheSchema(unittest.TestCase):
    """Every field the schema gives HEALTH, its sensors, its fault summary, a setup warning and
    STATS' setup check is declared (so parsed and type-checked), and the client's fixed sets are
    the schema's: a field or state rimud adds without the client fails here, not in a user's code."""

    def test_health_objects_declare_every_schema_field(self) -> None:
        health = _schema("health.schema.json")["$defs"]
        common = _schema("common.schema.json")["$defs"]
        setup = _schema("stats.schema.json")["$defs"]["stats"]["properties"]["setup"]
        for cls, properties in (
            (rimu.Health, set(health["health"]["properties"]) - {"class"}),
            (rimu.SensorHealth, set(health["sensor"]["properties"])),
            (rimu.FaultSummary, set(health["health"]["properties"]["fault"]["properties"])),
            (rimu.SetupWarning, set(common["setup_warning"]["properties"])),
            (rimu.SetupCheck, set(setup["properties"])),
            (rimu.SetupNode, set(setup["properties"]["nodes"]["items"]["properties"])),
            (rimu.UnknownId, set(setup["properties"]["unknown_ids"]["items"]["properties"])),
            (rimu.SetupParity, set(setup["properties"]["parity"]["properties"])),
        ):
            with self.subTest(cls=cls.__name__):
                self.assertEqual(_declared(cls), properties)

    def test_stats_declares_every_schema_field(self) -> None:
        stats = _schema("stats.schema.json")["$defs"]
        self.assertEqual(_declared(rimu.Stats), set(stats["stats"]["properties"]) - {"class"})
        self.assertEqual(_declared(rimu.messages.ServerCounters), set(stats["server"]["properties"]))

    def test_fixed_sets_are_the_schemas(self) -> None:
        enums = _schema("enums.schema.json")["$defs"]
        for name, values in (
            ("sensor_state", rimu.SENSOR_STATES),
            ("health_reason", rimu.HEALTH_REASONS),
            ("detector", rimu.DETECTORS),
            ("isolation_class", rimu.ISOLATION_CLASSES),
            ("fdi_capability", rimu.FDI_CAPABILITIES),
            ("setup_warning_code", rimu.SETUP_WARNING_CODES),
        ):
            with self.subTest(enum=name):
                self.assertEqual(list(values), enums[name]["enum"])


class ConnectionFailures(unittest.TestCase):
    def test_no_socket_file(self) -> None:
        path = os.path.join(tempfile.mkdtemp(prefix="rimu-py-"), "absent.sock")
        with self.assertRaises(rimu.ConnectError) as caught:
            rimu.connect(path, timeout=2)
        self.assertEqual(caught.exception.errno, errno.ENOENT)
        self.assertIn(path, str(caught.exception))
        self.assertIn("is rimud running?", str(caught.exception))

    def test_connection_refused_by_a_killed_rimud(self) -> None:
        # SIGKILL leaves the socket file behind with nothing listening: ECONNREFUSED.
        with Rimud.replay() as rimud:
            rimud.wait_listening()
            self.assertEqual(rimud.stop(signal.SIGKILL), -signal.SIGKILL)
            self.assertTrue(os.path.exists(rimud.socket))
            with self.assertRaises(rimu.ConnectError) as caught:
                rimu.connect(rimud.socket, timeout=2)
            self.assertEqual(caught.exception.errno, errno.ECONNREFUSED)
            self.assertIn("nothing listens", str(caught.exception))

    def test_tcp_connection_refused(self) -> None:
        port = free_tcp_port()
        with self.assertRaises(rimu.ConnectError) as caught:
            rimu.connect(("127.0.0.1", port), timeout=2)
        self.assertEqual(caught.exception.errno, errno.ECONNREFUSED)
        self.assertIn(f"127.0.0.1:{port}", str(caught.exception))


class ScriptedPeer:
    """A Unix socket server that is not rimud: it accepts one client, sends `script` (bytes),
    then keeps the connection open until the test ends (or closes it, with close=True)."""

    def __init__(self, script: bytes, close: bool = False) -> None:
        self.dir = tempfile.mkdtemp(prefix="rimu-py-peer-")
        self.path = os.path.join(self.dir, "peer.sock")
        self.server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.server.bind(self.path)
        self.server.listen(1)
        self.done = threading.Event()
        self.received = bytearray()
        self.thread = threading.Thread(target=self._serve, args=(script, close), daemon=True)
        self.thread.start()

    def _serve(self, script: bytes, close: bool) -> None:
        conn, _ = self.server.accept()
        with conn:
            conn.sendall(script)
            if close:
                return
            conn.settimeout(0.05)
            while not self.done.is_set():
                try:
                    data = conn.recv(4096)
                    if not data:
                        return
                    self.received += data
                except socket.timeout:
                    continue

    def __enter__(self) -> "ScriptedPeer":
        return self

    def __exit__(self, *exc: object) -> None:
        self.done.set()
        self.thread.join(timeout=5)
        self.server.close()


VERSION_1 = b'{"class":"VERSION","release":"0.1.0","proto_major":1,"proto_minor":0}\n'


class GarbageFromThePeer(unittest.TestCase):
    """Every bad line is a ProtocolError naming what was wrong, within the timeout."""

    def assert_connect_fails(self, script: bytes, error: type, text: str, close: bool = False) -> rimu.RimuError:
        with ScriptedPeer(script, close) as peer:
            started = time.monotonic()
            with self.assertRaises(error) as caught:
                rimu.connect(peer.path, timeout=1)
            self.assertLess(time.monotonic() - started, 5, "an exception, not a hang")
        self.assertIn(text, str(caught.exception))
        return caught.exception

    def assert_health_fails(self, reply: bytes, error: type, text: str) -> None:
        with ScriptedPeer(VERSION_1 + reply) as peer:
            with rimu.connect(peer.path, timeout=1) as c:
                with self.assertRaises(error) as caught:
                    c.health()
        self.assertIn(text, str(caught.exception))

    def test_not_json(self) -> None:
        self.assert_connect_fails(b"SSH-2.0-OpenSSH_9.2\n", rimu.ProtocolError, "not JSON")

    def test_json_but_not_an_object(self) -> None:
        self.assert_connect_fails(b"[1,2]\n", rimu.ProtocolError, "JSON but not an object")

    def test_deep_nesting(self) -> None:
        self.assert_connect_fails(b"[" * 100_000 + b"\n", rimu.ProtocolError, "nested too deeply")

    def test_no_class(self) -> None:
        self.assert_connect_fails(b'{"release":"0.1.0"}\n', rimu.ProtocolError, "without a string 'class'")

    def test_no_version_greeting(self) -> None:
        self.assert_connect_fails(b'{"class":"HEALTH"}\n', rimu.ProtocolError, "did not greet with a VERSION")

    def test_unknown_protocol_major_is_refused(self) -> None:
        e = self.assert_connect_fails(
            b'{"class":"VERSION","release":"9.0.0","proto_major":2,"proto_minor":1}\n',
            rimu.UnsupportedProtocol,
            "speaks protocol 2.1; this client knows protocol major 1 only",
        )
        self.assertEqual((e.proto_major, e.proto_minor), (2, 1))

    def test_newer_minor_is_accepted_and_unknown_fields_ignored(self) -> None:
        greeting = b'{"class":"VERSION","release":"0.2.0","proto_major":1,"proto_minor":7,"new":1}\n'
        with ScriptedPeer(greeting) as peer:
            with rimu.connect(peer.path, timeout=1) as c:
                self.assertEqual(c.version, rimu.Version("0.2.0", 1, 7))

    def test_a_1_0_rimud_still_decodes_with_the_defaults_of_absence(self) -> None:
        sensor = (b'{"id":1,"state":"ok","reason":"none","since":null,"fault_estimate":0.5,"bias_estimate":0,'
                  b'"confidence":1,"in_use":true,"isolations":0}')
        health = b'{"class":"HEALTH","time":null,"epoch":3,"method":"sequential","sensors":[' + sensor + b"]}\n"
        with ScriptedPeer(VERSION_1 + health) as peer:
            with rimu.connect(peer.path, timeout=1) as c:
                h = c.health()
        s = h.sensor(1)
        self.assertEqual((s.fault_sigma, s.onset, s.onset_time), (0.0, None, None))
        self.assertEqual((h.detector, h.method, h.warnings), (None, "sequential", []))

    def test_unknown_fields_of_a_newer_minor_are_tolerated_at_every_level(self) -> None:
        sensor = (b'{"id":1,"state":"settling","reason":"not_judged","since":null,"fault_estimate":0,'
                  b'"fault_sigma":0,"onset":null,"bias_estimate":0,"confidence":0,"in_use":false,"isolations":0,'
                  b'"temperature_c":41.5}')
        warning = (b'{"code":"a_future_code","message":"m","key":null,"suggestion":null,"nodes":[],'
                   b'"since":null,"severity":"low"}')
        health = (b'{"class":"HEALTH","time":null,"epoch":0,"detector":"sequential","method":"epsa","sensors":['
                  + sensor + b'],"warnings":[' + warning + b'],"new_top_level":{"x":1}}\n')
        greeting = b'{"class":"VERSION","release":"0.3.0","proto_major":1,"proto_minor":9}\n'
        with ScriptedPeer(greeting + health) as peer:
            with rimu.connect(peer.path, timeout=1) as c:
                h = c.health()
        self.assertFalse(h.sensor(1).judged)
        self.assertEqual(h.warnings[0].code, "a_future_code", "a code this client does not know stays a string")
        self.assertEqual(h.raw["new_top_level"], {"x": 1})
        self.assertEqual(h.raw["sensors"][0]["temperature_c"], 41.5)

    def test_wrongly_typed_1_1_field_is_named(self) -> None:
        sensor = (b'{"id":1,"state":"ok","reason":"none","since":null,"fault_estimate":0,"fault_sigma":"small",'
                  b'"bias_estimate":0,"confidence":1,"in_use":true,"isolations":0}')
        self.assert_health_fails(b'{"class":"HEALTH","time":null,"epoch":0,"sensors":[' + sensor + b"]}\n",
                                 rimu.ProtocolError, "HEALTH.sensors[0].fault_sigma is 'small', expected a number")
        self.assert_health_fails(b'{"class":"HEALTH","time":null,"epoch":0,"sensors":[],"warnings":[{"code":1}]}\n',
                                 rimu.ProtocolError, "HEALTH.warnings[0].code is 1, expected a string")

    def test_wrongly_typed_version_field(self) -> None:
        self.assert_connect_fails(
            b'{"class":"VERSION","release":"0.1.0","proto_major":"1","proto_minor":0}\n',
            rimu.ProtocolError,
            "VERSION.proto_major is '1', expected an integer",
        )

    def test_error_instead_of_a_greeting(self) -> None:
        e = self.assert_connect_fails(
            b'{"class":"ERROR","message":"too many clients (256 connected)"}\n',
            rimu.ServerError,
            "too many clients",
            close=True,
        )
        self.assertEqual(e.message, "too many clients (256 connected)")

    def test_silence_times_out(self) -> None:
        self.assert_connect_fails(b"", rimu.ReplyTimeout, "within 1 s")

    def test_closed_in_the_middle_of_a_line(self) -> None:
        self.assert_connect_fails(b'{"class":"VERS', rimu.ProtocolError, "closed the connection in the middle", True)

    def test_not_utf8(self) -> None:
        self.assert_connect_fails(b'{"class":"VERSION\xff"}\n', rimu.ProtocolError, "not UTF-8")

    def test_nan_is_not_json(self) -> None:
        self.assert_health_fails(b'{"class":"HEALTH","time":null,"epoch":NaN,"sensors":[]}\n', rimu.ProtocolError,
                                 "not JSON")

    def test_wrongly_typed_health_field_is_named(self) -> None:
        sensor = (b'{"id":1,"state":"ok","reason":"none","since":null,"fault_estimate":0,"bias_estimate":0,'
                  b'"confidence":"high","in_use":true,"isolations":0}')
        self.assert_health_fails(b'{"class":"HEALTH","time":null,"epoch":0,"sensors":[' + sensor + b"]}\n",
                                 rimu.ProtocolError, "HEALTH.sensors[0].confidence is 'high', expected a number")

    def test_bool_is_not_an_integer(self) -> None:
        self.assert_health_fails(b'{"class":"HEALTH","time":null,"epoch":true,"sensors":[]}\n', rimu.ProtocolError,
                                 "HEALTH.epoch is True, expected an integer")

    def test_missing_field_is_named(self) -> None:
        self.assert_health_fails(b'{"class":"HEALTH","time":null,"sensors":[]}\n', rimu.ProtocolError,
                                 "HEALTH has no 'epoch'")

    def test_reply_of_another_class(self) -> None:
        self.assert_health_fails(b'{"class":"STATS"}\n', rimu.ProtocolError, "answered ?HEALTH; with class 'STATS'")

    def test_silence_after_the_greeting_times_out(self) -> None:
        started = time.monotonic()
        self.assert_health_fails(b"", rimu.ReplyTimeout, "no reply from rimud")
        self.assertLess(time.monotonic() - started, 5)

    def test_endless_line_is_bounded(self) -> None:
        saved = rimu.client.MAX_LINE_BYTES
        rimu.client.MAX_LINE_BYTES = 4096
        try:
            self.assert_health_fails(b"x" * 100_000, rimu.ProtocolError, "line longer than 4096 bytes")
        finally:
            rimu.client.MAX_LINE_BYTES = saved


if __name__ == "__main__":
    unittest.main()
