#!/usr/bin/env bash
# The full 3-D DEM pile (kind = "full_dem_pile") against the hybrid with 3, 5 and 7 slice cells
# of the same grains, porosity target and contact stiffness: head load–deflection to 0.1 D,
# largest moment and its depth, p–y near three depths, wall and CPU time of every run.
#
#   validation/full3d_vs_hybrid/run.sh [--quick | --medium] [--seeds 1,2,3] [--mult 4] [--cells 3,5,7]
#                                      [--jobs 2] [--full-threads 1] [--porosity-parameter X] [--own-stiffness]
#                                      [--surface-block DEPTH] [--cell-porosity N] [--cell-porosity-profile Z:N,...]
#                                      [--cell-wall-zone W] [--reuse] [--only RUN,RUN]
#                                      [-o OUT]
#
#   (default)        the seed's 0.25 m x 5 m pile, gravel 126 x 4, the reference's extents
#                    (8D front, 4D behind, 4D side, 2D below the toe), 10 steps to 0.1 D, the
#                    body's porosity searched (README: cost)
#   --quick          a 0.25 m x 1 m pile in a small body (4D, 2D, 2D, 1D), 4 steps, one trial
#                    of the porosity control at its loosest; seed 1 unless --seeds is given
#   --medium         the seed's pile in a body of the quick extents, 5 steps, one trial
#   --full-threads N the full model's engine threads (its results do not depend on them)
#   --porosity-parameter X  the body and the block: one trial of the porosity control at x = X
#                    (no search; the x a search kept, reused: the same body bit for bit)
#   --own-stiffness  the hybrid cells keep their depths' Eq 2 stiffness (default: the body's one)
#   --surface-block DEPTH  also the hybrids with a near-surface block DEPTH m deep (segments of D,
#                    the body's extents, porosity control and compaction stress) on top of the
#                    slice cells below it (README: the remedy)
#   --cell-porosity N  the slice cells' porosity target N instead of 0.43, the block's kept at 0.43
#                    (runs hybridN[_block]_nN_sS)
#   --cell-porosity-profile Z:N,Z:N,...  the slice cells' target per depth (m : porosity), of the
#                    cell consolidated at its depth (porosity_target_state = "consolidated"; linear
#                    between the points), e.g. the full body's porosity_by_depth; the block's 0.43
#                    (runs hybridN[_block]_np_sS)
#   --cell-wall-zone W  the slice cells' porosity and p over their interior window ([cell]
#                    wall_zone_m = W; the cell raised to 2 W + 1.5 d_max if needed); adds _wzW
#   --reuse          keep OUT and do not run again the runs it holds finished (in OUT/cost.json):
#                    e.g. the block hybrids added to an earlier run of the same seeds. A full
#                    model run with --porosity-parameter X is reused only if its search kept X
#                    (the same body bit for bit); otherwise it is run again
#   --only RUN,RUN   run only these runs (e.g. hybrid3_block_s2); the report: the runs OUT holds
#   OUT              default results/validation/full3d_vs_hybrid[_quick]
#
# Binary: $DEMBEAM (dembeam), else build/; built into build/ (-j2) when missing. Runs with
# nice -n 5, at most --jobs (2) at once. Writes OUT/REPORT.md, results.csv, head.csv,
# comparison.png.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
args=()
quick=0
seeds_given=0
out=""
reuse=0
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1; args+=(--quick) ;;
    --medium) quick=2; args+=(--medium) ;;
    --own-stiffness) args+=(--own-stiffness) ;;
    --reuse) reuse=1; args+=(--reuse) ;;
    --seeds) seeds_given=1; args+=(--seeds "$2"); shift ;;
    --mult|--cells|--jobs|--full-threads|--porosity-parameter|--surface-block|--only|--cell-porosity|--cell-porosity-profile|--cell-wall-zone) args+=("$1" "$2"); shift ;;
    -o) out="$2"; shift ;;
    -h|--help) sed -n 2,42p "$0"; exit 0 ;;
    *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
[ $quick -ge 1 ] && [ $seeds_given -eq 0 ] && args+=(--seeds 1)
suffix=""; [ $quick -eq 1 ] && suffix=_quick; [ $quick -eq 2 ] && suffix=_medium
[ -n "$out" ] || out="$root/results/validation/full3d_vs_hybrid$suffix"
DB="${DEMBEAM:-$root/build/app/dembeam}"
if [ ! -x "$DB" ]; then
  echo "run.sh: building dembeam into $root/build" >&2
  cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release > "$root/build.configure.log" 2>&1
  cmake --build "$root/build" -j2 --target dembeam
  DB="$root/build/app/dembeam"
fi
if [ -d "$out" ] && [ -n "$(ls -A "$out")" ] && [ ! -e "$out/.dembeam_validation" ]; then
  echo "run.sh: $out exists, is not empty and is not an earlier validation run; choose another -o" >&2; exit 2
fi
if [ $reuse -eq 0 ]; then rm -rf "$out"; fi
mkdir -p "$out"; touch "$out/.dembeam_validation"
exec python3 "$here/compare.py" "$DB" "$out" "${args[@]}"
