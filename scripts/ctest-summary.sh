#!/usr/bin/env bash
# Reads the output of one ctest run and prints what scripts/test.sh's closing summary needs
# (the tail of a CI log is often all that comes back, and ctest's own list of failures is
# hundreds of lines above it):
#   not-passed NAME (STATUS)   every test in ctest's "The following tests FAILED:" and
#                              "did not run:" lists (Failed, Timeout, Not Run, Skipped, ...)
#   slowest SECONDS NAME       the COUNT tests that took longest, longest first
#   said NAME: LINE            what each test that did not pass printed (--output-on-failure)
#                              that says why: its lines naming a failure (a system test's
#                              "RESULT step:check FAIL", gtest's "Failure" and "[  FAILED  ]",
#                              an error or a timeout), at most 8, or else its last 4 lines
#
#   ctest-summary.sh LOG [COUNT]
set -euo pipefail
(($# >= 1 && $# <= 2)) || { echo "usage: ctest-summary.sh LOG [COUNT]" >&2; exit 2; }
log=$1 count=${2:-3}
[[ -r $log ]] || { echo "ctest-summary: cannot read $log" >&2; exit 2; }

# ctest lists each one as "<TAB>  12 - name (Status)", right after the heading.
awk '/^The following tests (FAILED|did not run):$/ { in_list = 1; next }
     in_list && match($0, /^[[:space:]]+[0-9]+ - /) { print "not-passed " substr($0, RLENGTH + 1); next }
     { in_list = 0 }' "$log"

# ctest prints a failed test's output right under its result line, up to the next test's
# Start or result line (or the closing "N% tests passed").
awk 'function flush(   i) {
       if (name == "") return
       if (said == 0) for (i = (seen > 4 ? seen - 3 : 1); i <= seen; i++) print "said " name ": " last[i % 4]
       name = ""; said = 0; seen = 0
     }
     BEGIN { telling = "RESULT [^ ]+ FAIL|Failure$|\\[  FAILED  \\]|[Ee]rror|[Tt]imeout|[Tt]imed out|Assertion|Sanitizer" }
     /^ *Start +[0-9]+: / || /^[0-9]+% tests passed/ { flush(); next }
     match($0, /^ *[0-9]+\/[0-9]+ Test +#[0-9]+: /) {
       flush()
       if ($0 !~ /Passed +[0-9.]+ sec$/) { rest = substr($0, RLENGTH + 1); name = substr(rest, 1, index(rest, " ") - 1) }
       next
     }
     name != "" && NF {
       last[++seen % 4] = $0
       if ($0 ~ telling && said < 8) { print "said " name ": " $0; said++ }
     }
     END { flush() }' "$log"

# A result line: "12/791 Test #34: name ......***Failed   1.23 sec".
awk 'match($0, /^ *[0-9]+\/[0-9]+ Test +#[0-9]+: /) && $NF == "sec" {
       rest = substr($0, RLENGTH + 1)
       print $(NF - 1), substr(rest, 1, index(rest, " ") - 1)
     }' "$log" | sort -k1,1gr | head -n "$count" | sed 's/^/slowest /'
