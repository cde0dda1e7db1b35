#!/usr/bin/env bash
# check_includes.sh must fail on a room that includes one it may not, naming file:line, and
# pass the same tree without it.
set -euo pipefail
check=${1:?usage: check_includes_test.sh CHECK_SCRIPT}
tree=$(mktemp -d)
trap 'rm -rf "$tree"' EXIT
mkdir -p "$tree"/fdi "$tree"/drivers "$tree"/replay "$tree"/daemon "$tree"/tools/rimuctl
printf '#include "fdi/geometry.hpp"\n' >"$tree"/fdi/geometry.cpp
printf '#include "drivers/frame.hpp"\n#include <vector>\n' >"$tree"/replay/log.cpp
printf '#include "replay/log.hpp"\n#include "nlohmann/json.hpp"\n' >"$tree"/daemon/main.cpp
printf '#include "daemon/server/protocol.hpp"\n' >"$tree"/tools/rimuctl/main.cpp
printf '#include "daemon/protocol/health_protocol.hpp"\n' >"$tree"/tools/rimuctl/connection.cpp
if ! out=$(bash "$check" "$tree" 2>&1); then
  echo "FAIL: a tree that keeps the rules was refused:"; echo "$out"; exit 1
fi

printf '// the sample\n#include "tools/rimuctl/health_report.hpp"\n' >"$tree"/daemon/app.cpp
printf '#include "daemon/app/live_daemon.hpp"\n' >"$tree"/tools/rimuctl/report.cpp
if out=$(bash "$check" "$tree" 2>&1); then
  echo "FAIL: daemon/ including tools/ passed"; exit 1
fi
for expected in 'daemon/app.cpp:2: daemon/ includes "tools/rimuctl/health_report.hpp"' \
                'tools/rimuctl/report.cpp:1: tools/ includes "daemon/app/live_daemon.hpp"'; do
  if ! grep -qF "$expected" <<<"$out"; then
    echo "FAIL: the report does not name '$expected':"; echo "$out"; exit 1
  fi
done
echo "ok"
