#!/usr/bin/env bash
# Installs, with apt-get, whatever flockmap needs to build and run that is not yet here;
# with --tests also what only the tests need (headless Chromium for the live view test).
# Debian bookworm; run as root (or with sudo available). Tests themselves install nothing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libcpp-httplib-dev
  catch2 libcairo2-dev
  libfastrtps-dev fastddsgen fastdds-tools
  iproute2 util-linux procps python3
  openssl libssl-dev  # --secure: scripts/make-certs.sh, and the certificate checks (secure_files.cpp)
)
if [[ ${1:-} == --tests ]]; then
  packages+=(chromium chromium-driver)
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
