#!/usr/bin/env bash
# Chiou et al. (2012) caisson validation: p–y curves at 1, 2, 4 m (fitted gravel equations,
# K low/high, D = 4 m at 4 m, API sand 40°/45°) checked against docs/gravel_py.md's tables; the seed's
# §4.2 statements checked against the fitted curves; the caisson's head load–deflection and
# profiles per spring set; one sensitivity run per named assumption (tornado); measured/ scored.
#
#   validation/chiou2012/run.sh [--quick|--full] [-o OUT]
#
#   --quick (default)  20 load steps, the named assumptions only            (~1–2 min)
#   --full             40 load steps, + reading variants (β = μ = 1, Eq 7/8 continuity, constants
#                      as stresses), K ×0.5, mesh 60/240, 401-point curves   (~2–4 min)
#   OUT                default results/validation/chiou2012 (under the repository root)
#
# The dembeam binary (validation/find_dembeam.sh): $DEMBEAM, else build-val/app/dembeam, else build/app/dembeam; when none
# has the py-curves subcommand, the repository is configured and built into build/ (-j2).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
mode=quick
out="$root/results/validation/chiou2012"
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) mode=quick ;;
    --full) mode=full ;;
    -o) out="$2"; shift ;;
    -h|--help) sed -n 2,16p "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done

. "$root/validation/find_dembeam.sh"
find_dembeam "$root"
# python: stdlib for the tables; the first of python3, /usr/bin/python3 with matplotlib for plots
PY=python3
for c in python3 /usr/bin/python3; do
  if command -v "$c" >/dev/null 2>&1 && "$c" -c "import matplotlib" >/dev/null 2>&1; then PY="$c"; break; fi
done

t0=$(date +%s)
if [ -d "$out" ] && [ -n "$(ls -A "$out")" ] && [ ! -e "$out/.dembeam_validation" ]; then
  echo "run.sh: $out exists, is not empty and is not an earlier validation run; choose another -o" >&2; exit 2
fi
rm -rf "$out"; mkdir -p "$out"; touch "$out/.dembeam_validation"
mkdir -p "$out/py" "$out/runs"
echo "chiou2012 validation ($mode) with $DB -> $out"
full_flag=""; points=101
[ "$mode" = full ] && full_flag="--full" && points=401
"$PY" "$here/cases.py" "$out" $full_flag

# 1. p–y curves (py-curves reads the same case files the pile runs use)
pyc() { local name="$1"; shift; nice -n 10 "$DB" py-curves "$@" --points "$points" --y-max 0.1 -q \
          --label "$name" -o "$out/py/$name" 2> "$out/py/$name.log" || { cat "$out/py/$name.log"; exit 1; }; }
base="$out/cases/fitted.toml"
pyc fitted       "$base" --depths 1,2,4
pyc fitted_Khigh "$out/cases/fitted_Khigh.toml" --depths 1,2,4
pyc fitted_D4    "$base" --depths 4 --diameter 4
pyc api40        "$base" --depths 1,2,4 --model api_sand --friction-angle 40
pyc api45        "$base" --depths 1,2,4 --model api_sand --friction-angle 45

# 2. pile runs: every case of the manifest (exit 4 = stopped at the caisson's capacity: expected)
tail -n +2 "$out/manifest.csv" | cut -d, -f1 | while read -r name; do
  set +e
  nice -n 10 "$DB" run "$out/cases/$name.toml" -o "$out/runs/$name" -q --no-plots > "$out/runs/$name.log" 2>&1
  rc=$?
  set -e
  case $rc in
    0|4) printf '  %-18s exit %d\n' "$name" "$rc" ;;
    *) echo "run.sh: dembeam run $name failed (exit $rc):"; cat "$out/runs/$name.log"; exit 1 ;;
  esac
done

# 3. DEM cells of the field gravel: status note (see README.md, "DEM cells")
cp "$here/dem_status.md" "$out/dem_status.md"

# 4. score the measured data (header-only today), test the scoring, write the report
"$PY" "$here/test_score.py" > "$out/test_score.log" 2>&1 || { cat "$out/test_score.log"; exit 1; }
echo "  scoring tests: $(tail -1 "$out/test_score.log")"
"$PY" "$here/score.py" "$here/measured" "$out"
"$PY" "$here/report.py" "$out"
echo "chiou2012 validation ($mode) done in $(( $(date +%s) - t0 )) s: $out/REPORT.md"
