#!/usr/bin/env bash
# Adaptive against uniform cell fidelity on the seed's pile (cases/hybrid_seed_126): per packing
# seed a hybrid with [hybrid] fidelity = "adaptive", one with "uniform" (ladder of grain
# multipliers 4, 3, 2.5, 2, segment 0.04 m x s) and one fixed at the finest multiplier; each run
# fresh (no cell cache), at nice 5.
#
#   validation/fidelity/run.sh [--seeds 1,2,3] [--tol 0.02] [--ladder 4,3,2.5,2] [--depths 0.75,1.5,2.5] [--resume] [-o OUT]
#
#   --tol     the refinement's tolerance; every larger tolerance of the table is read off the
#             passes on the way there
#   --depths  the cells' depths (default the seed hybrid's)
#   --resume  keep the finished runs of an earlier study into OUT
#   OUT       default results/validation/fidelity
# Writes OUT/fidelity_study.csv, OUT/passes.csv and OUT/runs/ (see study.py).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="$root/results/validation/fidelity"
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    -o) out="$2"; shift ;;
    --seeds|--tol|--ladder|--depths) args+=("$1" "$2"); shift ;;
    --resume) args+=("$1") ;;
    -h|--help) sed -n 2,14p "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
. "$root/validation/find_dembeam.sh"
find_dembeam "$root"
t0=$(date +%s)
mkdir -p "$out"
python3 "$here/study.py" "$out" "$DB" ${args[@]+"${args[@]}"}
echo "fidelity study done in $(( $(date +%s) - t0 )) s: $out/fidelity_study.csv"
