#!/usr/bin/env bash
# Builds flockmap's container image localhost/flockmap:latest (docker/Dockerfile) with podman,
# reusing what is there: the debian:bookworm base image is made once (mmdebstrap, then podman
# import), and the image is built again only when what it is built from has changed (its label
# flockmap.source holds a hash of those files). scripts/test.sh calls it before ctest.
#
#   scripts/images.sh           install podman & co. if missing (scripts/deps.sh --containers),
#                               make the base image if missing, build the image if out of date
#   scripts/images.sh --check   only say whether the image is there and up to date (exit 1 if
#                               not); installs and builds nothing (the container test uses it)
#   scripts/images.sh --hash    print the hash of the image's sources
#
# podman's configuration is docker/containers.conf (CONTAINERS_CONF), nothing under /etc; the
# images live in podman's usual store (/var/lib/containers/storage as root). Builds reach the
# package mirror through the host's network (--network=host): no container of a build starts a
# DDS participant.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
image=${FLOCKMAP_IMAGE:-localhost/flockmap:latest}
base=docker.io/library/debian:bookworm
export CONTAINERS_CONF=${CONTAINERS_CONF:-$root/docker/containers.conf}

# The hash of every file docker/Dockerfile copies from the repository, and of the Dockerfile.
source_hash() {
  local -a paths
  mapfile -t paths < <(awk '$1 == "COPY" && $2 !~ /^--/ { for (i = 2; i < NF; i++) print $i }' \
    "$root/docker/Dockerfile")
  (cd "$root" && find docker/Dockerfile "${paths[@]}" -type f -print0 | LC_ALL=C sort -z |
    xargs -0 sha256sum) | sha256sum | cut -c1-16
}

image_hash() {  # the flockmap.source label of the image, empty if there is no image
  podman image inspect --format '{{index .Labels "flockmap.source"}}' "$image" 2>/dev/null || true
}

case ${1:-} in
  --hash)
    source_hash
    exit 0
    ;;
  --check)
    if ! command -v podman >/dev/null; then
      echo "images.sh: podman is not installed; run scripts/deps.sh --containers, then scripts/images.sh" >&2
      exit 1
    fi
    want=$(source_hash)
    have=$(image_hash)
    if [[ -z $have ]]; then
      echo "images.sh: no image $image; build it with scripts/images.sh (scripts/test.sh does)" >&2
      exit 1
    elif [[ $have != "$want" ]]; then
      echo "images.sh: $image is out of date (built from sources $have, they are $want now); rebuild it with scripts/images.sh" >&2
      exit 1
    fi
    echo "images.sh: $image is up to date (sources $want)"
    exit 0
    ;;
  "") ;;
  *)
    echo "usage: scripts/images.sh [--check | --hash]" >&2
    exit 2
    ;;
esac

"$root/scripts/deps.sh" --containers
t0=$SECONDS
want=$(source_hash)
if [[ $(image_hash) == "$want" ]]; then
  echo "images.sh: $image is up to date (sources $want)"
  exit 0
fi

if ! podman image exists "$base"; then
  # The base image from Debian's mirror, as the host's apt sees it (no registry needed).
  echo "images.sh: making the base image $base (mmdebstrap --variant=minbase bookworm)" >&2
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/flockmap-base.XXXXXX")
  trap 'rm -rf "$tmp"' EXIT
  sources=/etc/apt/sources.list.d/debian.sources
  [[ -f $sources ]] || sources=/etc/apt/sources.list
  mmdebstrap --quiet --variant=minbase bookworm "$tmp/base.tar" "$sources"
  podman import --quiet "$tmp/base.tar" "$base" >/dev/null
  rm -rf "$tmp"
  trap - EXIT
fi

echo "images.sh: building $image (sources $want)" >&2
podman build --network=host --pull=never --label "flockmap.source=$want" \
  -f "$root/docker/Dockerfile" -t "$image" "$root"
echo "images.sh: built $image in $((SECONDS - t0)) s"
