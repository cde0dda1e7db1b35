#!/usr/bin/env bash
# A generated document must be what its generator makes of the tree now: GENERATOR's output
# (a temporary file) against the committed DOC, failing with the difference. So a number in
# a generated part cannot go stale: change the code, and the doc must be regenerated with it.
#
#   generated_doc_check.sh DOC REGENERATE-HINT -- GENERATOR...
set -euo pipefail
doc=$1 hint=$2
[[ $3 == -- ]] || { echo "generated_doc_check.sh: usage: DOC HINT -- GENERATOR..." >&2; exit 2; }
shift 3
fresh=$(mktemp)
trap 'rm -f "$fresh"' EXIT
"$@" >"$fresh"
if ! diff -u "$doc" "$fresh"; then
  echo "generated_doc_check.sh: $doc is stale (the diff above: - committed, + generated now); regenerate it: $hint" >&2
  exit 1
fi
echo "generated_doc_check.sh: $doc is what its generator makes ($(wc -l <"$doc") lines)"
