#!/usr/bin/env bash
# Renders a manual page as man(1) does on an 80-column terminal and fails on any warning of
# groff's (man --warnings: a bad request, a line it cannot break or adjust, a missing font),
# on an empty rendering, and on a NAME section whatis(1) cannot read (lexgrog; lintian's
# bad-whatis-entry).
#
#   render_man.sh PAGE
set -euo pipefail
page=$1
[[ -f $page ]] || { echo "render_man: no such page: $page" >&2; exit 1; }
export MANWIDTH=80 LC_ALL=C.UTF-8 MAN_KEEP_FORMATTING=
warnings=$(mktemp)
trap 'rm -f "$warnings"' EXIT
rendered=$(man --warnings -l "$page" 2>"$warnings")
if [[ -s $warnings ]]; then
  echo "render_man: $page: man --warnings printed:" >&2
  cat "$warnings" >&2
  exit 1
fi
lines=$(wc -l <<<"$rendered")
((lines > 10)) || { echo "render_man: $page rendered to $lines lines" >&2; exit 1; }
grep -q '^NAME$' <<<"$rendered" || { echo "render_man: $page has no NAME section" >&2; exit 1; }
whatis=$(lexgrog "$page") || { echo "render_man: lexgrog cannot read $page's NAME section" >&2; exit 1; }
echo "$page: $lines lines at 80 columns, no warnings; $whatis"
