#!/usr/bin/env bash
# The seed's pile (0.25 m, 5 m, gravel 126; cases/seed_pile_126) with DEM pile-segment cells
# (the hybrid, Scheme A, over several packing seeds) against the fitted equations (at the nominal
# porosity and at the cells' consolidated porosity) and API sand (φ = 40°, 45°): head
# load–deflection, deflection and moment profiles, p–y curves at the cell depths, differences.
#
#   validation/fitted_vs_dem/run.sh [--quick|--full] [--seeds 1,2,3] [-o OUT]
#
#   --quick (default)  8 kN in 8 steps, cells at 0.75/1.5/2.5 m, grains ×5 (~400 grains/cell)  (~1 min)
#   --full             10 kN in 10 steps, cells at 0.5/1/1.5/2/2.5/3/4 m, grains ×3          (see README)
#   --seeds            packing seeds of the hybrid (default 1,2,3)
#   OUT                default results/validation/fitted_vs_dem
#
# Binary (validation/find_dembeam.sh): $DEMBEAM, else build-val/ or build/; built into build/ (-j2) when missing.
# The hybrid cases are written by validation/hybrid_case.py and run by `dembeam run`.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
mode=quick
seeds=1,2,3
out="$root/results/validation/fitted_vs_dem"
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) mode=quick ;;
    --full) mode=full ;;
    -o) out="$2"; shift ;;
    --seeds) seeds="$2"; shift ;;
    -h|--help) sed -n 2,15p "$0"; exit 0 ;;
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
t0=$(date +%s)
if [ -d "$out" ] && [ -n "$(ls -A "$out")" ] && [ ! -e "$out/.dembeam_validation" ]; then
  echo "run.sh: $out exists, is not empty and is not an earlier validation run; choose another -o" >&2; exit 2
fi
rm -rf "$out"; mkdir -p "$out"; touch "$out/.dembeam_validation"
mkdir -p "$out/cases" "$out/runs" "$out/py"
echo "fitted_vs_dem ($mode) -> $out"
# 1. the hybrid, one run per packing seed (each writes its own fitted-spring reference run at the
#    cells' consolidated porosity into hybrid/s<seed>/fitted)
th=$(date +%s)
for sd in ${seeds//,/ }; do
  "$PY" "$here/../hybrid_case.py" "$out/cases/hybrid/s$sd" H_N=$H steps=$steps depths=$depths mult=$mult seed=$sd > /dev/null
  set +e; nice -n 10 "$DB" run "$out/cases/hybrid/s$sd/case.toml" -o "$out/hybrid/s$sd" -q --no-plots --no-cache > "$out/hybrid_s$sd.log" 2>&1; rc=$?; set -e
  [ $rc -eq 0 ] || [ $rc -eq 4 ] || { echo "run.sh: hybrid (seed $sd) exit $rc (see $out/hybrid_s$sd.log)"; exit 1; }
done
echo "  hybrid (seeds $seeds): $(( $(date +%s) - th )) s"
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
"$PY" "$here/report.py" "$out" "mult=$mult"
echo "fitted_vs_dem ($mode) done in $(( $(date +%s) - t0 )) s: $out/REPORT.md"
