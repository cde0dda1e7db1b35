"""python/ builds offline into a wheel through its pyproject.toml's standard setuptools
backend (what Debian's pybuild does for python3-rimu), and the wheel is the whole package:
imported from the unpacked wheel alone, it reports rimud's version."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import unittest
import zipfile

PYTHON_DIR = os.environ.get("RIMU_PYTHON_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "python"))
RIMUD_VERSION = os.environ.get("RIMUD_VERSION", "")


class Packaging(unittest.TestCase):
    def test_wheel_builds_offline_and_imports(self) -> None:
        work = tempfile.mkdtemp(prefix="rimu-py-wheel-")
        self.addCleanup(shutil.rmtree, work, True)
        # A copy: the backend writes build/ and rimu.egg-info/ next to pyproject.toml.
        source = os.path.join(work, "source")
        shutil.copytree(PYTHON_DIR, source, ignore=shutil.ignore_patterns("__pycache__", "build", "*.egg-info"))
        out = os.path.join(work, "dist")
        build = subprocess.run(
            [sys.executable, "-c", "import sys; from setuptools import build_meta; print(build_meta.build_wheel(sys.argv[1]))",
             out],
            cwd=source, capture_output=True, text=True, timeout=120,
            env={**os.environ, "PIP_NO_INDEX": "1"})
        self.assertEqual(build.returncode, 0, build.stderr)
        wheel = os.path.join(out, build.stdout.strip().splitlines()[-1])
        self.assertEqual(os.path.basename(wheel), f"rimu-{RIMUD_VERSION}-py3-none-any.whl")
        with zipfile.ZipFile(wheel) as z:
            names = set(z.namelist())
            for module in ("__init__", "client", "decoding", "errors", "messages"):
                self.assertIn(f"rimu/{module}.py", names)
            self.assertIn("rimu/py.typed", names)
            metadata = z.read(f"rimu-{RIMUD_VERSION}.dist-info/METADATA").decode()
            z.extractall(os.path.join(work, "unpacked"))
        self.assertIn("Requires-Python: >=3.11", metadata)
        self.assertNotIn("Requires-Dist", metadata, "standard library only")
        unpacked = os.path.join(work, "unpacked")
        # -E -s: no PYTHONPATH, no user site; only the unpacked wheel provides rimu.
        check = subprocess.run([sys.executable, "-E", "-s", "-c",
                                "import sys; sys.path.insert(0, sys.argv[1]); import rimu; "
                                "print(rimu.__version__, rimu.__file__)", unpacked],
                               capture_output=True, text=True, timeout=60)
        self.assertEqual(check.returncode, 0, check.stderr)
        version, path = check.stdout.split()
        self.assertEqual(version, RIMUD_VERSION)
        self.assertTrue(path.startswith(unpacked), path)


if __name__ == "__main__":
    unittest.main()
