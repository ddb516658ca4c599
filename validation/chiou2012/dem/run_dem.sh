#!/usr/bin/env bash
# DEM p–y curves of the Chiou field gravel at 1, 2, 4 m (scaled model cell, quick fidelity) over
# several packing seeds, and their comparison with the fitted equations (at each cell's
# consolidated porosity, with the band to its packing porosity) and API sand (README.md here).
#
#   validation/chiou2012/dem/run_dem.sh [-o OUT] [--material] [--seeds 1,2,3] [--no-wall-zone]
#   --material: the calibrated gravel-like material (case_gravel42.toml) instead of the spheres
#   --seeds: packing seeds (default 1,2,3), one py-cell run each into OUT/s<seed>
#   --no-wall-zone: the cells measured over the whole 0.2 m segment (the earlier reading)
# DEMBEAM=path, else build*/app/dembeam. Each run: CPU time (user + system) in OUT/cpu_s<seed>.txt, warnings in OUT/s<seed>.log.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
out=""
case_file="$here/case_quick.toml"
title="grains ×3 of 532, quick"
seeds=1,2,3
wz=()
while [ $# -gt 0 ]; do
  case "$1" in
    -o) out="$2"; shift ;;
    --material) case_file="$here/case_gravel42.toml"; title="grains ×3, gravel 42 material, quick" ;;
    --seeds) seeds="$2"; shift ;;
    --no-wall-zone) wz=(--no-wall-zone) ;;
    -h|--help) sed -n 2,10p "$0"; exit 0 ;;
    *) echo "run_dem.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
if [[ -z "$out" ]]; then
  out="$root/results/validation/chiou2012_dem"
  [[ "$case_file" == *gravel42* ]] && out="${out}_gravel42"
  [[ ${#wz[@]} -gt 0 ]] && out="${out}_no_wall_zone"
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
mkdir -p "$out"
"$PY" "$here/make_cases.py" "$case_file" "$out/cases" "$seeds" "${wz[@]}"
dirs=()
TIMEFORMAT="%U %S"
for sd in ${seeds//,/ }; do
  d="$out/s$sd"
  dirs+=("$d")
  if [[ -f "$d/summary.json" ]] && grep -q '"status": "complete"' "$d/summary.json"; then
    echo "seed $sd: done before ($d)"; continue
  fi
  if [[ -d "$d" ]]; then
    { time nice -n 10 "$DEMBEAM" py-cell "$out/cases/s$sd.toml" --resume "$d" -q --no-plots --no-cache 2> "$out/s$sd.log"; } 2> "$out/cpu_s$sd.txt"
  else
    { time nice -n 10 "$DEMBEAM" py-cell "$out/cases/s$sd.toml" -o "$d" -q --no-plots --no-cache 2> "$out/s$sd.log"; } 2> "$out/cpu_s$sd.txt"
  fi
  echo "seed $sd: CPU $(awk '{printf "%.1f", $1 + $2}' "$out/cpu_s$sd.txt") s (user + system)"
done
"$PY" "$here/dem_report.py" "${dirs[@]}" --report "$out" --title "$title" --dembeam "$DEMBEAM"
echo "total $(( $(date +%s) - t0 )) s; table $out/dem_table.md"
