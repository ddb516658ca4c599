#!/usr/bin/env bash
# The seed's pile (0.25 m, 5 m, gravel 126; cases/seed_pile_126) with DEM pile-segment cells
# (the hybrid, Scheme A, over several packing seeds) against the fitted equations (at the nominal
# porosity and at the cells' consolidated porosity) and API sand (φ = 40°, 45°): head
# load–deflection, deflection and moment profiles, p–y curves at the cell depths, differences.
#
#   validation/fitted_vs_dem/run.sh [--quick|--full] [--seeds 1,2,3] [--no-wall-zone] [-o OUT]
#
#   --quick (default)  8 kN in 8 steps, cells at 0.75/1.5/2.5 m, grains ×5, segment 0.3125 m  (~2 min)
#   --full             10 kN in 10 steps, cells at 0.5/1/1.5/2/2.5/3/4 m, grains ×3, 0.1875 m (see README)
#   --seeds            packing seeds of the hybrid (default 1,2,3)
#   --no-wall-zone     the cells measured over the whole segment, segment auto (max(0.1 m, 1.53 d_max)):
#                      the earlier reading (default: a wall zone of one mean grain diameter s d at each
#                      flat wall, the segment 4.4 mean grain diameters high, 0.0625 m × s)
#   OUT                default results/validation/fitted_vs_dem
#
# Binary (validation/find_dembeam.sh): $DEMBEAM, else build-val/ or build/; built into build/ (-j2) when missing.
# The hybrid cases are written by validation/hybrid_case.py and run by `dembeam run`.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
mode=quick
seeds=1,2,3
wall_zone=1
out="$root/results/validation/fitted_vs_dem"
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) mode=quick ;;
    --full) mode=full ;;
    -o) out="$2"; shift ;;
    --seeds) seeds="$2"; shift ;;
    --no-wall-zone) wall_zone=0 ;;
    -h|--help) sed -n 2,18p "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
. "$root/validation/find_dembeam.sh"
find_dembeam "$root"
PY=python3
for c in python3 /usr/bin/python3; do
  if command -v "$c" >/dev/null 2>&1 && "$c" -c "import matplotlib" >/dev/null 2>&1; then PY="$c"; break; fi
done

if [ "$mode" = full ]; then
  H=10000; steps=10; depths=0.5,1,1.5,2,2.5,3,4; mult=3
else
  H=8000; steps=8; depths=0.75,1.5,2.5; mult=5
fi
# the cells' window: one mean grain diameter of gravel 126 (14.25 mm) x mult left out at each flat
# wall, the segment 4.4 mean grain diameters high (validation/coarse_graining, the wall-zone recipe)
if [ "$wall_zone" = 1 ]; then
  cellk="height_m=$("$PY" -c "print(round(0.0625 * $mult, 6))") wall_zone_m=$("$PY" -c "print(round(0.01425 * $mult, 6))")"
else
  cellk="height_m=auto wall_zone_m=0"
fi
t0=$(date +%s)
if [ -d "$out" ] && [ -n "$(ls -A "$out")" ] && [ ! -e "$out/.dembeam_validation" ]; then
  echo "run.sh: $out exists, is not empty and is not an earlier validation run; choose another -o" >&2; exit 2
fi
rm -rf "$out"; mkdir -p "$out"; touch "$out/.dembeam_validation"
mkdir -p "$out/cases" "$out/runs" "$out/py" "$out/hybrid"
echo "fitted_vs_dem ($mode) -> $out"
# 1. the hybrid, one run per packing seed (each writes its own fitted-spring reference run at the
#    cells' consolidated porosity into hybrid/s<seed>/fitted)
th=$(date +%s)
for sd in ${seeds//,/ }; do
  "$PY" "$here/../hybrid_case.py" "$out/cases/hybrid/s$sd" H_N=$H steps=$steps depths=$depths mult=$mult seed=$sd $cellk > /dev/null
  set +e
  TIMEFORMAT="%U %S"  # the run's CPU time (user, system; its threads and children) into cpu_s<seed>.txt
  { time nice -n 10 "$DB" run "$out/cases/hybrid/s$sd/case.toml" -o "$out/hybrid/s$sd" -q --no-plots --no-cache \
      > "$out/hybrid_s$sd.log" 2>&1; rc=$?; } 2> "$out/hybrid/cpu_s$sd.txt"
  set -e
  [ $rc -eq 0 ] || [ $rc -eq 4 ] || { echo "run.sh: hybrid (seed $sd) exit $rc (see $out/hybrid_s$sd.log)"; exit 1; }
done
echo "  hybrid (seeds $seeds): $(( $(date +%s) - th )) s"
for sd in ${seeds//,/ }; do
  echo "  seed $sd: CPU $(awk '{printf "%.1f", $1 + $2}' "$out/hybrid/cpu_s$sd.txt") s (user + system)"
done
# 2. API sand pile runs on the same load path, and the p–y curves at the cell depths
"$PY" "$here/make_cases.py" "$out/cases" "$H" "$steps"
for n in fitted api40 api45; do
  set +e; nice -n 10 "$DB" run "$out/cases/$n.toml" -o "$out/runs/$n" -q --no-plots > "$out/runs/$n.log" 2>&1; rc=$?; set -e
  [ $rc -eq 0 ] || [ $rc -eq 4 ] || { cat "$out/runs/$n.log"; exit 1; }
done
nice -n 10 "$DB" py-curves "$out/cases/fitted.toml" --depths "$depths" --y-max 0.2 --points 201 -q --label fitted -o "$out/py/fitted"
for phi in 40 45; do
  nice -n 10 "$DB" py-curves "$out/cases/fitted.toml" --depths "$depths" --y-max 0.2 --points 201 -q \
    --model api_sand --friction-angle $phi --label api$phi -o "$out/py/api$phi"
done
# the fitted p–y curves at each seed's packing porosity: the band's other edge (consolidated: the
# hybrid's own cell_curves.csv p_fitted_N_m)
for sd in ${seeds//,/ }; do
  np=$("$PY" -c "import json,sys; print(json.load(open(sys.argv[1]))['dem_packing']['porosity'])" "$out/hybrid/s$sd/hybrid_summary.json")
  "$PY" "$here/make_cases.py" --porosity "$np" "$out/cases/fitted_np_s$sd.toml"
  nice -n 10 "$DB" py-curves "$out/cases/fitted_np_s$sd.toml" --depths "$depths" --y-max 0.2 --points 201 -q \
    --label fitted_np -o "$out/py/fitted_np_s$sd"
done
"$PY" "$here/report.py" "$out" "mult=$mult" $cellk
echo "fitted_vs_dem ($mode) done in $(( $(date +%s) - t0 )) s: $out/REPORT.md"
