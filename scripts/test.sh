#!/usr/bin/env bash
# Quick start 2/2: install what is missing, build (Release), run the whole test suite.
# Usage: scripts/test.sh [BUILD_DIR] [extra cmake args...]   (ctest -L unit: the CI suite)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/install_deps.sh"
dir="${1:-$here/build}"; shift || true
"$here/scripts/build.sh" "$dir" "$@"
cd "$dir"
ctest --output-on-failure -j"$(nproc)" --timeout 900
