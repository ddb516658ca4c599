#!/usr/bin/env bash
# Seed-claims validation of the DEM cells (docs/gravel_py.md §4–5).
#
#   validation/seed_claims/run.sh [--quick | --full | --fine | --paper] [--no-wall-zone] [--seeds 1,2,3] [-o OUT]
#
#   --quick (default)  reduced-fidelity cells (grains x4, half symmetry for the sweeps, faster
#                      push): every claim checked for its trend, < 15 min on one free core.
#   --full             paper fidelity (true grain sizes, full cells, I = 1e-3, depths 1–5 m):
#                      hours to days on 2 cores; run in the background with nice.
#   --paper            the fidelity/cost set at the seed's fidelity (reference: full_126_H1, ~1.9e5
#                      grains; half symmetry, grains x1.5 and x2, 0.1 m segment; I = 2.5e-3): hours.
#   --fine             the fidelity/cost set only, at grains x2 (reference: full cell, I = 1e-3;
#                      half symmetry, grains x3 and x4, 0.1 m segment, I = 2.5e-3): ~25 min.
#   --no-wall-zone     the pile-segment cells measured over the whole segment at the heights asked
#                      (the earlier reading; results/<mode>_no_wall_zone/). Default: on the window
#                      clear of the flat walls' loose layers (make_cases.py says how).
#   --seeds            packing seeds of the depth cells (default 1,2,3; quick and full mode)
#   -o OUT             the run's folder (default validation/seed_claims/results/<mode>[_no_wall_zone])
#
# Needs a built `dembeam` (DEMBEAM=path, else build*/app/dembeam). Writes OUT (not committed):
# the case files, one dembeam output folder per case, and report.md (claims table +
# fidelity/cost table).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
mode=quick
extra=()
suffix=""
out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) mode=quick ;;
    --full) mode=full ;;
    --fine) mode=fine ;;
    --paper) mode=paper ;;
    --no-wall-zone) extra+=(--no-wall-zone); suffix=_no_wall_zone ;;
    --seeds) extra+=(--seeds "$2"); shift ;;
    -o) [ $# -ge 2 ] || { echo "-o needs a folder" >&2; exit 2; }; out="$2"; shift ;;
    -h|--help) sed -n 2,24p "$0"; exit 0 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
if [[ -z "${DEMBEAM:-}" ]]; then
  for c in "$root"/build/app/dembeam "$root"/build-*/app/dembeam; do
    [[ -x "$c" ]] && DEMBEAM="$c" && break
  done
fi
[[ -x "${DEMBEAM:-}" ]] || { echo "no dembeam binary: build it or set DEMBEAM" >&2; exit 2; }
[[ -n "$out" ]] || out="$here/results/$mode$suffix"
mkdir -p "$out/cases"
python3 "$here/make_cases.py" "$mode" "$out/cases" "${extra[@]}"
start=$(date +%s)
run_all() {
for c in "$out"/cases/*.toml; do
  name="$(basename "$c" .toml)"
  kind="$(sed -n 's/^kind = "\(.*\)"/\1/p' "$c" | head -1)"
  cmd=py-cell; [[ "$kind" == triaxial ]] && cmd=triaxial
  nocache=(); [[ "$cmd" == py-cell ]] && nocache=(--no-cache)  # timed runs: never served from the cell cache
  if [[ -f "$out/$name/summary.json" ]] && grep -q '"status": "complete"' "$out/$name/summary.json"; then
    echo "== $name: done before"; continue
  fi
  echo "== $name ($cmd)"
  t0=$(date +%s)
  args=(-o "$out/$name"); [[ -d "$out/$name" ]] && args=(--resume "$out/$name")
  # the run's CPU time (user + system) into <name>.cpu, added up over resumed runs
  TIMEFORMAT="%U %S"
  { time nice -n 10 "$DEMBEAM" "$cmd" "$c" "${args[@]}" -q --no-plots "${nocache[@]}" 2>> "$out/$name.log" \
      || echo "   $name: exit $?"; } 2>> "$out/$name.cpu"
  echo "   $(( $(date +%s) - t0 )) s wall, $(awk '{s += $1 + $2} END {printf "%.1f", s}' "$out/$name.cpu") s CPU"
done
}
run_all
# calibration round trip: targets from tri_126 (make_calibration_case.py explains)
if [[ -f "$out/tri_126/summary.json" && ! -f "$out/cases/cal_126.toml" ]]; then
  python3 "$here/make_calibration_case.py" "$out" && run_all
fi
echo "total $(( $(date +%s) - start )) s"
python3 "$here/report.py" "$mode" "$out"
echo "report: $out/report.md"
