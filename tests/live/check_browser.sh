#!/usr/bin/env bash
# The live view test needs headless Chromium and its WebDriver (Debian chromium,
# chromium-driver). scripts/test.sh installs them (scripts/deps.sh --tests); a test installs
# nothing, so this only checks, and says what to run when they are missing.
set -euo pipefail
if command -v chromium >/dev/null && command -v chromedriver >/dev/null; then
  echo "chromium and chromedriver are here: $(chromium --version 2>/dev/null | head -n 1)"
  exit 0
fi
echo "chromium or chromedriver is missing: run scripts/deps.sh --tests (scripts/test.sh does)" >&2
exit 1
