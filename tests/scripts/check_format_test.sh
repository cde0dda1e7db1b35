#!/usr/bin/env bash
# scripts/check-format.sh, which runs its clang-formats in parallel batches, on a git tree of
# its own: 70 formatted files and two that are not, in different batches. Both must be named
# with their difference and counted, the run must fail, and once they are formatted it passes.
#
#   check_format_test.sh CHECK_SCRIPT CLANG_FORMAT_FILE WORK_DIR
set -uo pipefail
check=$1 style=$2 work=$3
rm -rf "$work"
mkdir -p "$work/scripts" "$work/src"
cp "$check" "$work/scripts/check-format.sh"
cp "$style" "$work/.clang-format"
for i in $(seq -w 1 70); do
  printf 'int formatted_%s() { return %d; }\n' "$i" "$((10#$i))" >"$work/src/f$i.cpp"
done
printf 'int   badly_first( ) {return 1;}\n' >"$work/src/a_first.cpp"
printf 'int   badly_last( ) {return 2;}\n' >"$work/src/z_last.hpp"
clang-format -i "$work"/src/f*.cpp
git -C "$work" init -q && git -C "$work" add . || exit 1
fail=0
bash "$work/scripts/check-format.sh" >"$work/bad.log" 2>&1
rc=$?
[[ $rc == 1 ]] || { echo "check_format_test: exit $rc with two files unformatted, not 1" >&2; fail=1; }
for f in src/a_first.cpp src/z_last.hpp; do
  grep -q "^check-format: $f is not formatted" "$work/bad.log" ||
    { echo "check_format_test: $f is not named" >&2; fail=1; }
done
grep -q '^+int badly_first() { return 1; }$' "$work/bad.log" ||
  { echo "check_format_test: a_first.cpp's difference is not shown" >&2; fail=1; }
grep -q '^check-format: 2 of 72 files need formatting$' "$work/bad.log" ||
  { echo "check_format_test: the count is not '2 of 72'" >&2; fail=1; }
clang-format -i "$work/src/a_first.cpp" "$work/src/z_last.hpp"
bash "$work/scripts/check-format.sh" >"$work/good.log" 2>&1
rc=$?
[[ $rc == 0 ]] && grep -q '^check-format: all 72 C++ files formatted$' "$work/good.log" ||
  { echo "check_format_test: a formatted tree gave exit $rc:" >&2; cat "$work/good.log" >&2; fail=1; }
((fail)) && { echo "--- the unformatted tree's report:" >&2; cat "$work/bad.log" >&2; }
exit $fail
