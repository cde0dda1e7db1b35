#!/usr/bin/env bash
# Checks that every C++ file in the tree is formatted as .clang-format says (clang-format 14,
# Debian's clang-format package). Prints each file that is not, with the first lines of the
# difference, and exits 1; `scripts/check-format.sh --fix` formats them in place instead.
set -euo pipefail
cd "$(dirname "$0")/.."
fix=0
case "${1:-}" in
  "") ;;
  --fix) fix=1 ;;
  *) echo "check-format: unknown argument '$1' (none, or --fix)" >&2; exit 2 ;;
esac
command -v clang-format >/dev/null || { echo "check-format: clang-format is not installed (run scripts/install-deps.sh)" >&2; exit 1; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
if ((fix)); then
  clang-format -i "${files[@]}"
  exit 0
fi
# One clang-format per file, as many at a time as there are cores (the CI's first phase, its
# wall halved on two; docs/performance.md, "CI time"). Each batch reports into its own file,
# so the reports do not interleave.
reports=$(mktemp -d)
trap 'rm -rf "$reports"' EXIT
export reports
printf '%s\0' "${files[@]}" | xargs -0 -n 32 -P "$(nproc)" bash -c '
  for f; do
    if ! diff_text="$(clang-format "$f" | diff -u "$f" - )"; then
      echo "check-format: $f is not formatted as .clang-format says (scripts/check-format.sh --fix):"
      head -20 <<<"$diff_text"
    fi
  done >"$(mktemp -p "$reports")"; exit 0' check-format
cat "$reports"/* 2>/dev/null || true
bad=$(cat "$reports"/* 2>/dev/null | grep -c '^check-format: .* is not formatted as' || true)
if ((bad)); then
  echo "check-format: $bad of ${#files[@]} files need formatting"
  exit 1
fi
echo "check-format: all ${#files[@]} C++ files formatted"
