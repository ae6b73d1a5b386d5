#!/usr/bin/env bash
# build_floor.sh OUT: builds the floor program (floor.cpp, its IDL compiled by fastddsgen into
# a temporary folder, never committed) into the file OUT.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
gen=$(mktemp -d)
trap 'rm -rf "$gen"' EXIT
fastddsgen -replace -d "$gen" "$here/floor.idl" >/dev/null
g++ -O2 -std=c++17 -Wall -Wextra -I"$gen" "$here/floor.cpp" "$gen/floor.cxx" \
  "$gen/floorPubSubTypes.cxx" -o "$1" -lfastrtps -lfastcdr -pthread
