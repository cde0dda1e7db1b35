"""The rimu Python client against a real rimud (replay with --socket, and the live daemon on a
FIFO bus for the loopback TCP listener), and against scripted peers for what rimud never sends
(garbage, a future protocol major, silence): each must end in an exception, never a hang.

    RIMUD_BINARY=... RIMU_SAMPLE_LOG=... PYTHONPATH=python python3 -m unittest discover tests/python
"""

from __future__ import annotations

import errno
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
            self.assertEqual(result, rimu.ResetResult(FAULTY_SENSOR, f"sensor {FAULTY_SENSOR} reset: faulty -> ok"))
            self.assertNotEqual(c.health().sensor(FAULTY_SENSOR).state, "faulty")
            with self.assertRaises(rimu.ServerError) as caught:
                c.reset(FAULTY_SENSOR)
            self.assertIn("has no latched fault", caught.exception.message)
        else:
            with self.assertRaises(rimu.ServerError) as caught:
                c.reset(FAULTY_SENSOR)
            self.assertIn(f"uid {os.geteuid()} is not root", caught.exception.message)
        with self.assertRaises(TypeError):
            c.reset("3")  # type: ignore[arg-type]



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
                self.assertEqual(c.stats().sources[0]["name"], "vbus0")
                self.assertEqual(c.config().settings["socket"]["tcp_port"], port)
                # TCP peers have no credentials and are always refused (protocol.md).
                with self.assertRaises(rimu.ServerError) as caught:
                    c.reset(1)
                self.assertIn("?RESET refused", caught.exception.message)
            self.assertEqual(rimud.stop(), 0, rimud.stderr())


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
