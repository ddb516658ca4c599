#!/usr/bin/env bash
# DEM p–y curves of the Chiou field gravel at 1, 2, 4 m (scaled model cell, quick fidelity) and
# their comparison with the fitted equations and API sand (README.md in this folder).
#
#   validation/chiou2012/dem/run_dem.sh [-o OUT]     (DEMBEAM=path; else build*/app/dembeam)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
out="$root/results/validation/chiou2012_dem"
while [ $# -gt 0 ]; do
  case "$1" in
    -o) out="$2"; shift ;;
    -h|--help) sed -n 2,6p "$0"; exit 0 ;;
    *) echo "run_dem.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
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
  nice -n 10 "$DEMBEAM" py-cell "$here/case_quick.toml" --resume "$out" -q --no-plots
else
  nice -n 10 "$DEMBEAM" py-cell "$here/case_quick.toml" -o "$out" -q --no-plots
fi
"$PY" "$here/dem_report.py" "$out" "$out"
echo "total $(( $(date +%s) - t0 )) s; table $out/dem_table.md"
