#!/usr/bin/env bash
# The main job: build, then run rimud's FDI on the bundled reproduction of the seed paper.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh release
exec build/replay/mc/rimu-mc table2 --paper
