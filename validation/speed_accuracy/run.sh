#!/usr/bin/env bash
# Speed–accuracy chart of the seed's pile: hybrid runs (`dembeam run`) per fidelity-knob setting
# (grain-size multiplier, half symmetry, segment height, number of cells, adaptive placement, push
# rate, coupling tolerance), each over several packing seeds, plus the fitted-equation beam (the
# cheapest point); errors of the mean head deflection at a working load (4 kN) and a large load
# (8 kN) relative to the mean of the finest point, with their standard errors.
#
#   validation/speed_accuracy/run.sh [--quick|--full|--wall-zone [--reference-mult S]] [--seeds 1,2,3] [--resume]
#                                    [--points A,B] [-o OUT]
#
#   --quick (default)  reference grains ×3, 14 variants                   (see README for the time)
#   --full             reference grains ×1.5, + ×3, ×2.5, ×2, 5 cells, adaptive ≤ 5
#   --wall-zone        cells measured clear of the walls' loose layers (wall_zone_m = one grain):
#                      reference grains ×1 (0.125 m, 8.8 grains high), grains ×1.5–×3 at 4.4 and
#                      8.8 grains high, each as measured and read by Eq 3 (size_correction = eq3)
#   --reference-mult S with --wall-zone: the reference grains ×S (8.8 grains high), not ×1
#   --seeds            packing seeds of every point (default 1,2,3)
#   --resume           keep the complete runs of an earlier sweep into OUT
#   --points A,B       run only these points (and the reference); with --resume, sweeps combine
#   OUT                default results/validation/speed_accuracy
# Writes OUT/speed_accuracy.csv, OUT/speed_accuracy.png, OUT/REPORT.md. The committed
# validation/speed_accuracy/speed_accuracy.csv redraws the chart: python3 plot.py speed_accuracy.csv OUT
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
mode=quick
seeds=1,2,3
resume=""
points=""
refmult=""
out="$root/results/validation/speed_accuracy"
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) mode=quick ;;
    --full) mode=full ;;
    --wall-zone) mode=wall-zone ;;
    -o) out="$2"; shift ;;
    --seeds) seeds="$2"; shift ;;
    --resume) resume=--resume ;;
    --points) points="--points $2"; shift ;;
    --reference-mult) refmult="--reference-mult $2"; shift ;;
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
t0=$(date +%s)
if [ -d "$out" ] && [ -n "$(ls -A "$out")" ] && [ ! -e "$out/.dembeam_validation" ]; then
  echo "run.sh: $out exists, is not empty and is not an earlier validation run; choose another -o" >&2; exit 2
fi
[ -n "$resume" ] || rm -rf "$out"
mkdir -p "$out"; touch "$out/.dembeam_validation"
echo "speed_accuracy ($mode) -> $out"
"$PY" "$here/sweep.py" "$out" "$DB" "--$mode" --seeds "$seeds" $resume $points $refmult
"$PY" "$here/plot.py" "$out/speed_accuracy.csv" "$out" > /dev/null
echo "speed_accuracy ($mode) done in $(( $(date +%s) - t0 )) s: $out/REPORT.md, $out/speed_accuracy.png"
