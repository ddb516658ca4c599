#!/usr/bin/env bash
# Configure and build dembeam. Usage: scripts/build.sh [BUILD_DIR] [extra cmake args...]
# Default BUILD_DIR: build (Release). Uses all cores.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dir="${1:-$here/build}"; shift || true
mkdir -p "$dir"
cmake -S "$here" -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" > "$dir/configure.log" 2>&1 || {
  cat "$dir/configure.log"; exit 1; }
cmake --build "$dir" -j"$(nproc)"
