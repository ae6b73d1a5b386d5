#!/usr/bin/env bash
# DdsBus's constructor against a peer that already publishes: listeners run while it is still
# creating readers and writers (bus_construct_race.cpp says what it checks; under
# ThreadSanitizer, that nothing in the constructor races with them).
# usage (inside scripts/netns-run):
#   bus_construct_race.sh BIN_DIR SOURCE_DIR DOMAIN PROGRAM OVERLAPS MAX_ROUNDS
source "$(dirname "$0")/lib.sh"
domain=$3 program=$4 overlaps=$5 max_rounds=$6

"$program" "$domain" "$overlaps" "$max_rounds"
rc=$?
check "$overlaps constructions overlapped the listeners, in at most $max_rounds (exit $rc)" \
  test $rc -eq 0
finish
