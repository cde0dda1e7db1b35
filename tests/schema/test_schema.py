"""schema/ against what a real rimud emits, with Debian's python3-jsonschema
(Draft202012Validator): every reply class on the socket (a replay's, a journal playback's, the
live daemon's with its recorder), a WATCH stream, the replay's stdout; and the other way round:
the same real objects with one field added, removed or mistyped must fail, which is what makes
a field added to the code but not to the schema fail this test.

The scenarios' replay outputs are validated by the CTest schema.scenario_outputs
(validate_lines.py over what daemon.replay.<scenario> saved).
"""

from __future__ import annotations

import copy
import json
import os
import shutil
import tempfile
import unittest
from typing import Any

from jsonschema import Draft202012Validator

import rimu
from rimu_schema import MessageValidator
from rimud_process import LiveRimud, Rimud, free_tcp_port

VALIDATOR = MessageValidator()
CLASSES = ["VERSION", "HEALTH", "STATS", "CONFIG", "WATCH", "RESET", "ERROR"]


def collect_from_held_replay() -> list[dict[str, Any]]:
    """One of every reply class from a held replay of the sample log, plus its stdout."""
    objects: list[dict[str, Any]] = []
    with Rimud.replay() as rimud:
        rimud.wait_listening()
        rimud.wait_stderr("rimud: replayed")
        with rimu.connect(rimud.socket, timeout=10) as c:
            objects.append(c.request("?VERSION;", "VERSION"))
            objects.append(c.request("?HEALTH;", "HEALTH"))
            objects.append(c.request("?STATS;", "STATS"))
            objects.append(c.request("?CONFIG;", "CONFIG"))
            objects.append(c.request("?WATCH;", "WATCH"))
            objects.append(c.request('?WATCH={"enable":true,"epochs":5};', "WATCH"))
            objects.append(c.next_object(10))  # the current HEALTH, pushed on enable
            objects.append(c.request('?WATCH={"enable":false};', "WATCH"))
            for bad in ("?BOGUS;", '?WATCH={"epochs":-1};', '?RESET={"sensor":99};', "?RESET;"):
                c.send(bad)
                objects.append(c.next_object(10))
            if os.geteuid() == 0:
                objects.append(c.request('?RESET={"sensor":3};', "RESET"))
        rimud.stop()
        objects += [json.loads(line) for line in rimud.stdout().splitlines() if line.strip()]
    return objects


class RealObjectsPass(unittest.TestCase):
    @classmethod
    def setUpClass(cls) -> None:
        cls.replay_objects = collect_from_held_replay()

    def assert_valid(self, objects: list[dict[str, Any]]) -> None:
        for obj in objects:
            with self.subTest(cls=obj.get("class")):
                self.assertEqual(VALIDATOR.errors(obj), [], json.dumps(obj)[:300])

    def test_every_reply_class_of_a_replay(self) -> None:
        self.assertEqual(sorted({o["class"] for o in self.replay_objects}),
                         sorted(set(CLASSES) - ({"RESET"} if os.geteuid() != 0 else set())))
        self.assert_valid(self.replay_objects)

    def test_a_watch_stream(self) -> None:
        pushed = []
        with Rimud.replay(speed="2", hold=False) as rimud:
            rimud.wait_listening()
            with rimu.connect(rimud.socket, timeout=10) as c:
                c.request('?WATCH={"enable":true,"epochs":1};', "WATCH")
                while len(pushed) < 100:
                    pushed.append(c.next_object(10))
            rimud.stop()
        self.assertEqual({o["class"] for o in pushed}, {"HEALTH"})
        self.assert_valid(pushed)

    def test_a_journal_playback(self) -> None:
        journal = [o for o in self.replay_objects if o["class"] == "HEALTH"]
        directory = tempfile.mkdtemp(prefix="rimu-schema-journal-")
        self.addCleanup(shutil.rmtree, directory, True)
        objects = []
        for name, lines in (("health.jsonl", [json.dumps(o) for o in journal]),
                            ("nothing-yet.jsonl", ['{"class":"STATS"}'])):  # a journal with no HEALTH
            path = os.path.join(directory, name)
            with open(path, "w", encoding="utf-8") as f:
                f.write("\n".join(lines) + "\n")
            with Rimud(["--replay", path, "--speed", "max", "--socket", "{socket}", "--hold"],
                       directory=tempfile.mkdtemp(prefix="rimu-schema-played-")) as played:
                played.wait_listening()
                played.wait_stderr("rimud: replayed journal")
                with rimu.connect(played.socket, timeout=10) as c:
                    for request, cls in (("?HEALTH;", "HEALTH"), ("?STATS;", "STATS"), ("?CONFIG;", "CONFIG")):
                        objects.append(c.request(request, cls))
                    c.send('?RESET={"sensor":1};')
                    objects.append(c.next_object(10))
                played.stop()
                objects += [json.loads(line) for line in played.stdout().splitlines() if line.strip()]
        placeholder = [o for o in objects if o["class"] == "HEALTH" and o["epoch"] == 0]
        self.assertTrue(placeholder, "the journal with no HEALTH answered ?HEALTH with its placeholder")
        self.assertTrue(any(o["class"] == "CONFIG" and o.get("journal") for o in objects))
        self.assert_valid(objects)

    def test_the_live_daemon_with_its_recorder(self) -> None:
        rimud = LiveRimud(free_tcp_port(), extra_config='[recorder]\nenabled = true\n'
                          'frames_path = "{dir}/frames.log"\njournal_path = "{dir}/health.jsonl"\n')
        with rimud:
            rimud.open_bus()
            rimud.wait_listening()
            with rimu.connect(rimud.socket, timeout=10) as c:
                objects = [c.version.__dict__ | {"class": "VERSION"}]
                for request, cls in (("?HEALTH;", "HEALTH"), ("?STATS;", "STATS"), ("?CONFIG;", "CONFIG")):
                    objects.append(c.request(request, cls))
            rimud.stop()
        stats = objects[2]
        self.assertIn("recorder", stats)
        self.assertIn("state", stats["sources"][0], "a live source's counters")
        self.assertEqual(objects[3]["source"][0]["kind"], "virtual")
        self.assert_valid(objects)


class AChangedFieldFails(unittest.TestCase):
    """Real objects, one change each: the schema must refuse every one, naming the field."""

    @classmethod
    def setUpClass(cls) -> None:
        objects = collect_from_held_replay()
        cls.real = {}
        for o in objects:
            cls.real.setdefault(o["class"], o)

    def assert_refused(self, obj: dict[str, Any], text: str) -> None:
        errors = VALIDATOR.errors(obj)
        self.assertTrue(errors, f"accepted: {json.dumps(obj)[:200]}")
        self.assertTrue(any(text in e for e in errors), errors)

    def test_a_new_top_level_field_fails_in_every_class(self) -> None:
        for cls, obj in self.real.items():
            with self.subTest(cls=cls):
                changed = copy.deepcopy(obj)
                changed["added_in_code"] = 1
                self.assert_refused(changed, "'added_in_code' was unexpected")

    def test_a_new_nested_field_fails(self) -> None:
        paths = {
            "HEALTH": lambda o: o["sensors"][0],
            "STATS": lambda o: o["nodes"][0]["clock"],
            "CONFIG": lambda o: o["fdi"]["sequential"],
        }
        for cls, inner in paths.items():
            with self.subTest(cls=cls):
                changed = copy.deepcopy(self.real[cls])
                inner(changed)["added_in_code"] = 1
                self.assert_refused(changed, "'added_in_code' was unexpected")
        health = copy.deepcopy(self.real["HEALTH"])
        health["bus"]["sources"][0]["added_in_code"] = True
        self.assert_refused(health, "bus/sources/0: Additional properties")

    def test_a_removed_field_fails(self) -> None:
        health = copy.deepcopy(self.real["HEALTH"])
        del health["sensors"][2]["confidence"]
        self.assert_refused(health, "sensors/2: 'confidence' is a required property")
        stats = copy.deepcopy(self.real["STATS"])
        del stats["drops"]["kernel"]
        self.assert_refused(stats, "drops: 'kernel' is a required property")

    def test_a_wrong_type_or_value_fails(self) -> None:
        health = copy.deepcopy(self.real["HEALTH"])
        health["sensors"][0]["state"] = "broken"
        self.assert_refused(health, "sensors/0/state: 'broken' is not one of")
        health = copy.deepcopy(self.real["HEALTH"])
        health["sensors"][0]["confidence"] = 1.5
        self.assert_refused(health, "sensors/0/confidence: 1.5 is greater than the maximum of 1")
        health = copy.deepcopy(self.real["HEALTH"])
        health["time"] = "yesterday"
        self.assert_refused(health, "time:")
        version = copy.deepcopy(self.real["VERSION"])
        version["proto_major"] = 2
        self.assert_refused(version, "proto_major: 1 was expected")
        self.assert_refused({"class": "GOSSIP"}, "class: 'GOSSIP' is not one of")


class TheSchemasThemselves(unittest.TestCase):
    def test_each_file_is_a_valid_draft_2020_12_schema(self) -> None:
        for name, schema in VALIDATOR.schemas.items():
            with self.subTest(name=name):
                self.assertEqual(schema["$schema"], "https://json-schema.org/draft/2020-12/schema")
                Draft202012Validator.check_schema(schema)
                self.assertTrue(schema["$id"].endswith("/" + name))

    def test_one_file_per_message_class(self) -> None:
        for cls in CLASSES:
            self.assertIn(f"{cls.lower()}.schema.json", VALIDATOR.schemas)
        self.assertEqual(VALIDATOR.schemas["enums.schema.json"]["$defs"]["message_class"]["enum"], CLASSES)

    def test_every_object_forbids_additional_properties_and_every_field_is_described(self) -> None:
        def walk(node: Any, where: str) -> None:
            if isinstance(node, dict):
                if "properties" in node:
                    self.assertIs(node.get("additionalProperties"), False, f"{where} allows additional properties")
                    for key, sub in node["properties"].items():
                        if key != "class":  # a bare $ref is described where it points
                            self.assertTrue("description" in sub or "$ref" in sub, f"{where}/{key} has no description")
                for key, sub in node.items():
                    if key != "if":  # a condition on an object, not an object's definition
                        walk(sub, f"{where}/{key}")
            elif isinstance(node, list):
                for i, sub in enumerate(node):
                    walk(sub, f"{where}[{i}]")

        for name, schema in VALIDATOR.schemas.items():
            if name != "message.schema.json":  # the dispatcher: its one property is `class`
                walk(schema, name)

    def test_enums_are_defined_once(self) -> None:
        # Every "enum" list lives in enums.schema.json; the others refer to it (issue 18 will
        # change the states and confidences: one place to edit).
        for name, schema in VALIDATOR.schemas.items():
            if name != "enums.schema.json":
                self.assertNotIn('"enum"', json.dumps(schema), f"{name} spells out an enum of its own")


if __name__ == "__main__":
    unittest.main()
