#!/usr/bin/env bash
# Quick start 1/2: install what is missing, build (Release), run the default case: the seed's
# 0.25 m pile with DEM cells of gravel 126 at quick fidelity (cases/hybrid_seed_126), compared
# with the fitted gravel equations.
# Results: results/<case name>/ (summary.json, CSV tables, plots/*.png).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/install_deps.sh"
"$here/scripts/build.sh" "$here/build"
case_file="${1:-$here/cases/hybrid_seed_126/case.toml}"
cd "$here"
./build/app/dembeam run "$case_file" --force
