#!/usr/bin/env bash
# What one secure RTPS message's cryptography costs here (bench/crypto_cost.cpp: the OpenSSL
# calls Fast DDS 2.9's AES-GCM-GMAC plugin makes per message, beside the same encryption with
# the cipher fetched once). No DDS participant: runs anywhere.
#   bench/crypto_cost.sh [MESSAGES] [BYTES]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
g++ -O2 -std=c++17 -Wall -Wextra "$root/bench/crypto_cost.cpp" -lcrypto -o "$work/crypto_cost"
echo "# $(date -u +%FT%TZ), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), $(openssl version 2>/dev/null || echo 'openssl ?')"
"$work/crypto_cost" "$@"
