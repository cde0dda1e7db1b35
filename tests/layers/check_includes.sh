#!/usr/bin/env bash
# Which room may include which (README.md, "Layout"): a quoted #include "room/..." is checked
# against the including file's own room. Prints every offending file:line and exits 1.
#
#   bash tests/layers/check_includes.sh SOURCE_DIR
set -euo pipefail
root=${1:?usage: check_includes.sh SOURCE_DIR}
cd "$root"

# room -> the rooms its files may include (itself included).
declare -A allowed=(
  [fdi]="fdi"
  [drivers]="drivers"
  [replay]="replay drivers"
  [daemon]="daemon replay drivers fdi"
  [tools]="tools replay drivers fdi"
)
# What of the daemon a tool may share: the health socket's protocol constants (daemon/protocol/,
# or a protocol header of daemon/server/), and the strict TOML reader (daemon/config/strict_toml.*,
# which links nothing of the daemon) rimu-sim reads its scenarios through.
tools_may_include_from_daemon='^daemon/(protocol/[a-z_]+|server/protocol[a-z_]*|config/strict_toml)\.hpp$'
# The health journal replay/ plays back is a recording of the daemon's HEALTH objects: replay/
# may name the protocol's constants (daemon/protocol/, a header of constants that links nothing).
replay_may_include_from_daemon='^daemon/protocol/[a-z_]+\.hpp$'

status=0
for room in "${!allowed[@]}"; do
  [[ -d $room ]] || continue
  while IFS= read -r hit; do
    file=${hit%%:*}
    rest=${hit#*:}
    line=${rest%%:*}
    text=${rest#*:}
    target=$(sed -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"([^"]*)".*/\1/' <<<"$text")
    [[ $target == */* ]] || continue
    target_room=${target%%/*}
    [[ -d $target_room ]] || continue   # a library's header ("nlohmann/json.hpp"), not a room
    ok=0
    for r in ${allowed[$room]}; do
      [[ $target_room == "$r" ]] && ok=1
    done
    if [[ $room == tools && $target_room == daemon && $target =~ $tools_may_include_from_daemon ]]; then
      ok=1
    fi
    if [[ $room == replay && $target_room == daemon && $target =~ $replay_may_include_from_daemon ]]; then
      ok=1
    fi
    if ((ok == 0)); then
      echo "$file:$line: $room/ includes \"$target\"; $room/ may include only: ${allowed[$room]}"
      status=1
    fi
  done < <(grep -rnE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' --include='*.cpp' --include='*.hpp' \
             --include='*.h' --include='*.cc' "$room" || true)
done
exit $status
