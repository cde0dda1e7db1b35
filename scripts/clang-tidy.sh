#!/usr/bin/env bash
# clang-tidy (the checks of .clang-tidy) over our own translation units and headers; exits 1
# if it warns about anything, 2 if clang-tidy itself fails on a file (it could not parse it).
#   scripts/clang-tidy.sh [DIR...]   the folders to check (default: every one of ours)
# Configures build-tidy/ with clang++ (configure only, nothing is built: clang-tidy reads its
# compile_commands.json) and runs JOBS clang-tidy processes at once (default: nproc). Each
# finding is printed once, however many translation units include its header, then a count
# per check. CPU-heavy, as every file is parsed with Eigen, Asio and Beast: the 107 translation
# units outside tests/ took 743 s of CPU, 31.5 min wall on a loaded 2-core machine (about 6 min
# on an idle one).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=$root/build-tidy
jobs=${JOBS:-$(nproc)}
if (($#)); then dirs=("$@"); else dirs=(daemon drivers fdi replay tools tests bench); fi
present=()
for d in "${dirs[@]}"; do
  [[ -d $d ]] || { [[ $# -eq 0 ]] && continue; echo "clang-tidy.sh: no folder '$d' in $root" >&2; exit 2; }
  present+=("$d")
done
command -v clang-tidy >/dev/null || { echo "clang-tidy.sh: clang-tidy is not installed (scripts/install-deps.sh)" >&2; exit 2; }

# Configure only, nothing is built: so no precompiled header either (the test files would
# reuse one nothing has made; each file is read with its own includes instead).
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON -DCMAKE_DISABLE_PRECOMPILE_HEADERS=ON >/dev/null

ours=$(IFS='|'; echo "${present[*]}")
header_filter="^$root/($ours)/"
mapfile -t files < <(python3 -c '
import json, re, sys
pattern = re.compile(sys.argv[2])
for f in sorted({e["file"] for e in json.load(open(sys.argv[1]))}):
    if pattern.match(f):
        print(f)' "$build/compile_commands.json" "$header_filter")
((${#files[@]})) || { echo "clang-tidy.sh: no translation units under ${present[*]}" >&2; exit 2; }

logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
echo "clang-tidy: ${#files[@]} translation units under ${present[*]}, $jobs at a time" >&2
# One log per file, so that parallel runs do not interleave; a file clang-tidy fails on
# (not a warning: it could not run) gets a .failed marker naming it.
printf '%s\0' "${files[@]}" | xargs -0 -P "$jobs" -n 1 sh -c '
  log="$2/$(printf %s "$3" | md5sum | cut -c1-16).log"
  clang-tidy -p "$0" --quiet --header-filter="$1" "$3" >"$log" 2>&1 || echo "$3" >"$log.failed"
' "$build" "$header_filter" "$logs"

# A finding is its "file:line:col: warning: message [check]" line; the same header line seen
# from several translation units is one finding.
findings=$(cat "$logs"/*.log | grep -E '^/.*: (warning|error): .*\[[a-z0-9.,-]+\]$' | sort -u || true)
failed=$(cat "$logs"/*.failed 2>/dev/null || true)
if [[ -n $findings ]]; then
  # The finding lines with the code and notes that follow them, once each.
  cat "$logs"/*.log | awk -v keep="$(printf '%s\n' "$findings")" '
    BEGIN { n = split(keep, k, "\n"); for (i = 1; i <= n; i++) want[k[i]] = 1 }
    /^\/.*: (warning|error): / { show = ($0 in want) && !($0 in seen); seen[$0] = 1 }
    /^[0-9]+ warnings? (and [0-9]+ errors? )?generated\.$/ || /^Suppressed / || /^Use -header-filter/ { next }
    show { print }'
  echo "--- findings per check:"
  printf '%s\n' "$findings" | sed -E 's/.*\[([^]]+)\]$/\1/' | sort | uniq -c | sort -rn
fi
count=$(printf '%s' "$findings" | grep -c . || true)
echo "clang-tidy: $count findings in ${#files[@]} translation units" >&2
if [[ -n $failed ]]; then
  printf 'clang-tidy could not check %s\n' $failed >&2
  exit 2
fi
((count == 0))
