#!/bin/sh
# runtime-packages.sh BINARY...: the Debian packages (one a line, sorted) that hold the shared
# libraries the binaries load, as ldd resolves them here. Used by docker/Dockerfile to install
# in the runtime image exactly the libraries that the build stage linked against.
set -eu
for lib in $(ldd "$@" | awk '$2 == "=>" && $3 ~ /^\// { print $3 }' | sort -u); do
  real=$(readlink -f "$lib")
  # dpkg knows a file by the path its package ships it at: /lib/... or /usr/lib/... (merged
  # /usr), and the soname link or the file it points to.
  pkg=""
  for p in "$lib" "$real" "/usr$lib" "/usr$real" "${lib#/usr}" "${real#/usr}"; do
    pkg=$(dpkg-query -S "$p" 2>/dev/null | sed -n '1s/:.*//p') && [ -n "$pkg" ] && break
  done
  if [ -z "$pkg" ]; then
    echo "runtime-packages.sh: no Debian package holds $lib" >&2
    exit 1
  fi
  echo "$pkg"
done | sort -u
