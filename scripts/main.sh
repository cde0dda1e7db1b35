#!/usr/bin/env bash
# The main job: build, then run rimud on the bundled sample log (seven cone nodes at 100 Hz,
# a bias fault on node 4): the health timeline as JSON Lines, one HEALTH object per change
# and a final one. No configuration needed: the embedded defaults are protocol.md's.
set -euo pipefail
cd "$(dirname "$0")/.."
# Only what building rimud needs, and only rimud and what it links: the tests' packages and
# targets are scripts/test.sh's.
bash scripts/install-deps.sh --build
bash scripts/build.sh daemon
exec build/daemon/rimud --replay daemon/samples/sample.log
