#!/bin/sh
# scripts/p99-pair.sh's guest step: the rounds listed in $SYSTEM_FILES/p99-pair-rounds (one
# word a line, a kind of pair_kind_round in p99-pair-lib.sh: null, slow-a, slow-b, waits-a,
# waits-b), each one pair_round with its figures and checks. Alternating which rimud is the
# slow one cancels whatever favours the first started.
. "$SYSTEM_STEP_LIB"
. "$SYSTEM_FILES/daemon-lib.sh"
. "$SYSTEM_FILES/p99-pair-lib.sh"

mkdir -p /mnt/fast /mnt/slow
mount -t tmpfs tmpfs /mnt/fast
if ! out="$(mount -t ext4 "$SYSTEM_SLOW_DISK" /mnt/slow 2>&1)"; then
  fail mount "mount -t ext4 $SYSTEM_SLOW_DISK /mnt/slow: $out"
  exit 1
fi
n=0
for kind in $(cat "$SYSTEM_FILES/p99-pair-rounds"); do
  n=$((n + 1))
  pair_kind_round "$n" "$kind" || continue
  case "$kind" in waits-*) ;; *) pair_checks "$PAIR_TAG" ;; esac
done
