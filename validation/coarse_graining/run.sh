#!/usr/bin/env bash
# Coarse-graining convergence of the pile-segment cell: K and p_u at 1.5 m for grain
# multipliers s = 4, 3, 2, 1.5, 1 under both stiffness laws (kn ∝ s, the default; kn constant),
# three packing seeds each, at one target porosity, with the hybrid's cell geometry in half
# symmetry. Writes OUT/convergence.csv (one row per run), OUT/convergence_table.csv (mean ± sd
# per s and law, ratio to s = 1), OUT/convergence.png, OUT/REPORT.md.
#
#   validation/coarse_graining/run.sh [--quick] [--multipliers LIST] [--seeds LIST] [--laws LIST] [-j JOBS] [-o OUT]
#
#   --quick           s = 4, 3, 2 only (no s = 1.5, 1; minutes instead of hours)
#   --multipliers L   grain multipliers, comma-separated (default 4,3,2,1.5,1)
#   --seeds L         packing seeds, comma-separated (default 1,2,3)
#   --laws L          scaled_stiffness,constant_stiffness (default both)
#   -j JOBS           cases run side by side, one thread each (default 2)
#   OUT               default results/validation/coarse_graining
# Runs already complete under OUT/runs are kept, so several calls with one OUT add seeds or
# points to one study; the report covers every run under OUT/runs.
# The committed convergence_table.csv redraws the plot: python3 report.py --table convergence_table.csv OUT
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
mults="4,3,2,1.5,1"; seeds="1,2,3"; laws="scaled_stiffness,constant_stiffness"; jobs=2; out="$root/results/validation/coarse_graining"
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) mults="4,3,2" ;;
    --multipliers) mults="$2"; shift ;;
    --seeds) seeds="$2"; shift ;;
    --laws) laws="$2"; shift ;;
    -j) jobs="$2"; shift ;;
    -o) out="$2"; shift ;;
    -h|--help) sed -n 2,19p "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
DB="${DEMBEAM:-$root/build/app/dembeam}"
if [ ! -x "$DB" ]; then
  echo "run.sh: building dembeam into $root/build" >&2
  "$root/scripts/build.sh" "$root/build" >/dev/null
fi
mkdir -p "$out/cases" "$out/runs"
python3 "$here/make_cases.py" "$out/cases" --multipliers "$mults" --seeds "$seeds" --laws "$laws" > "$out/cases.txt"
t0=$(date +%s)
# largest cells (smallest s) first, so that the pool ends with the short ones
sort -t_ -k2.2,2g "$out/cases.txt" | xargs -P "$jobs" -I{} sh -c \
  'if [ -f "$2/runs/$1/summary.json" ] && grep -q "\"status\": *\"complete\"" "$2/runs/$1/summary.json"; then exit 0; fi;
   if [ -d "$2/runs/$1" ]; then where="--resume $2/runs/$1"; else where="-o $2/runs/$1"; fi;
   "$0" py-cell "$2/cases/$1.toml" $where -q --no-plots --no-cache > "$2/runs/$1.log" 2>&1 || echo "FAILED $1 (see $2/runs/$1.log)"' \
  "$DB" {} "$out"
echo "runs done in $(( $(date +%s) - t0 )) s"
python3 "$here/report.py" "$out"
