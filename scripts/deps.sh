#!/usr/bin/env bash
# Installs, with apt-get, whatever flockmap needs to build and run that is not yet here;
# with --tests also what only the tests need (headless Chromium for the live view test;
# nftables, iptables and libnetfilter-queue for scripts/link-emu, the lossy-link tests'
# emulator; Eclipse Cyclone DDS, whose idlc and libddsc build the C example tool the interop
# test runs; clang and its libFuzzer for the fuzz targets) and what scripts/images.sh needs to
# build the container images the container test runs; with --containers only the latter
# (podman, runc, ...; docker/README.md).
# Debian bookworm; run as root (or with sudo available). Tests themselves install nothing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libcpp-httplib-dev
  catch2 libcairo2-dev
  libfastrtps-dev fastddsgen fastdds-tools
  iproute2 util-linux procps python3
  openssl libssl-dev  # --secure: scripts/make-certs.sh, and the certificate checks (secure_files.cpp)
  # The ROS 2 message types of `flockmap-monitor --ros2` (ros2/README.md): `rosidl translate
  # --to idl` turns the .msg files into IDL at build time; it needs empy and catkin_pkg.
  # python3-yaml too: Debian's rosidl-tools imports it without depending on it (a fresh
  # bookworm image failed there: "No module named 'yaml'").
  rosidl-tools python3-rosidl python3-empy python3-catkin-pkg python3-yaml
)
if [[ ${1:-} == --tests ]]; then
  packages+=(chromium chromium-driver nftables iptables libnetfilter-queue-dev cyclonedds-dev
             cyclonedds-tools clang-14 libclang-rt-14-dev)
fi
# Container images and the compose swarm without a Docker engine: podman with runc (crun fails
# on this machine's cgroups), netavark/aardvark-dns/iptables for compose networks,
# fuse-overlayfs, mmdebstrap for the debian:bookworm base image, docker-compose (1.29, against
# `podman system service`).
if [[ ${1:-} == --tests || ${1:-} == --containers ]]; then
  packages+=(podman runc netavark aardvark-dns iptables fuse-overlayfs mmdebstrap docker-compose)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "flockmap: installing ${missing[*]}" >&2
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
