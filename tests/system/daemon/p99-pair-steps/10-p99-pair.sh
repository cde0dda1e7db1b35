#!/bin/sh
# scripts/p99-pair.sh's guest step: the rounds listed in $SYSTEM_FILES/p99-pair-rounds (one
# word a line: `null`, both rimuds on tmpfs; `slow-a` or `slow-b`, that one on the throttled
# disk, the other on tmpfs), each one pair_round (p99-pair-lib.sh) with its figures and checks.
# Alternating which rimud is the slow one cancels whatever favours the first started.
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
  tag="r$n-$kind"
  mkdir -p "/mnt/fast/$tag.a" "/mnt/fast/$tag.b" "/mnt/slow/$tag"
  case "$kind" in
    null) a="/mnt/fast/$tag.a" b="/mnt/fast/$tag.b" ;;
    slow-a) a="/mnt/slow/$tag" b="/mnt/fast/$tag.b" ;;
    slow-b) a="/mnt/fast/$tag.a" b="/mnt/slow/$tag" ;;
    *) fail "$tag" "unknown round kind $kind (null, slow-a, slow-b)"; continue ;;
  esac
  pair_round "$tag" "$a" "$b" || continue
  pair_figures "$tag"
  pair_checks "$tag"
  rm -rf "/mnt/fast/$tag.a" "/mnt/fast/$tag.b" "/mnt/slow/$tag"
done
