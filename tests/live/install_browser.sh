#!/usr/bin/env bash
# Installs headless Chromium and its WebDriver (Debian chromium, chromium-driver) with apt-get
# when they are missing, for the live view test. Outside the test's network namespace: it
# needs the package mirror. Never downloads a browser any other way.
set -euo pipefail
if command -v chromium >/dev/null && command -v chromedriver >/dev/null; then
  echo "chromium and chromedriver are here: $(chromium --version 2>/dev/null | head -n 1)"
  exit 0
fi
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
echo "installing chromium and chromium-driver with apt-get"
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends chromium chromium-driver
command -v chromium >/dev/null && command -v chromedriver >/dev/null
