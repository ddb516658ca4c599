#!/usr/bin/env bash
# DEM p–y curves of the Chiou field gravel at 1, 2, 4 m (scaled model cell, quick fidelity) and
# their comparison with the fitted equations and API sand (README.md in this folder).
#
#   validation/chiou2012/dem/run_dem.sh [-o OUT] [--material]   (DEMBEAM=path; else build*/app/dembeam)
#   --material: the calibrated gravel-like material (case_gravel42.toml) instead of the spheres
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
out=""
case_file="$here/case_quick.toml"
title="grains ×3 of 532, quick"
while [ $# -gt 0 ]; do
  case "$1" in
    -o) out="$2"; shift ;;
    --material) case_file="$here/case_gravel42.toml"; title="grains ×3, gravel 42 material, quick" ;;
    -h|--help) sed -n 2,7p "$0"; exit 0 ;;
    *) echo "run_dem.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
if [[ -z "$out" ]]; then
  out="$root/results/validation/chiou2012_dem"
  [[ "$case_file" == *gravel42* ]] && out="${out}_gravel42"
fi
if [[ -z "${DEMBEAM:-}" ]]; then
  for c in "$root"/build/app/dembeam "$root"/build-*/app/dembeam; do
    [[ -x "$c" ]] && DEMBEAM="$c" && break
  done
fi
[[ -x "${DEMBEAM:-}" ]] || { echo "no dembeam binary: build it or set DEMBEAM" >&2; exit 2; }
PY=python3
for c in python3 /usr/bin/python3; do
  if command -v "$c" >/dev/null 2>&1 && "$c" -c "import matplotlib" >/dev/null 2>&1; then PY="$c"; break; fi
done
t0=$(date +%s)
if [[ -f "$out/summary.json" ]] && grep -q '"status": "complete"' "$out/summary.json"; then
  echo "cells done before: $out"
elif [[ -d "$out" ]]; then
  nice -n 10 "$DEMBEAM" py-cell "$case_file" --resume "$out" -q --no-plots --no-cache
else
  nice -n 10 "$DEMBEAM" py-cell "$case_file" -o "$out" -q --no-plots --no-cache
fi
"$PY" "$here/dem_report.py" "$out" "$out" --title "$title"
echo "total $(( $(date +%s) - t0 )) s; table $out/dem_table.md"
