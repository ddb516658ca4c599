#!/usr/bin/env bash
# Fuzz one target with libFuzzer for a given time.
# Usage: scripts/fuzz.sh TARGET [SECONDS=600]
#   TARGET: case_loader | checkpoint | blob | packing | triaxial_result | py_cell_state |
#           curve_set | scheme_b | full_dem_checkpoint | cache_entry | resume_semantic
# (tests/fuzz/README.md: what each one fuzzes and checks)
# Builds build-fuzz with clang (ASan + UBSan + libFuzzer), runs from the seed corpus in
# tests/fuzz/corpus/TARGET (new inputs go to build-fuzz/corpus/TARGET), and prints a one-line
# summary: executions, time, crashes. Crash inputs land in build-fuzz/crashes/TARGET/.
# The checkpoint target has no committed seeds (a binary corpus goes stale with every change of
# the checkpoint format): when tests/fuzz/corpus/checkpoint is empty, its seeds are written by
# the current build (make_checkpoint_seeds) into build-fuzz/seeds/checkpoint at every run, and
# the grown corpus is discarded when the seeds change (a change of the engine state format). The
# saved-format targets' seeds are real saved objects of tiny cases, written by make_saved_seeds
# into build-fuzz/seeds/saved/TARGET when that program is newer than them; their grown corpus is
# discarded when the seeds change. One process, one job.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${1:?usage: scripts/fuzz.sh TARGET [SECONDS]}"
secs="${2:-600}"
"$here/scripts/install_deps.sh" --with-fuzz
dir="$here/build-fuzz"
mkdir -p "$dir"
CC=clang CXX=clang++ cmake -S "$here" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDEMBEAM_FUZZ=ON -DDEMBEAM_SANITIZE=ON -DDEMBEAM_BUILD_TESTS=OFF -DDEMBEAM_BUILD_BENCH=OFF \
  > "$dir/configure.log" 2>&1 || { cat "$dir/configure.log"; exit 1; }
cmake --build "$dir" -j"$(nproc)" --target "fuzz_$target"
# crash inputs of an earlier run are kept aside, so that `crashes` counts this run only
if [ -n "$(ls -A "$dir/crashes/$target" 2>/dev/null)" ]; then
  mv "$dir/crashes/$target" "$dir/crashes/$target.$(date -u +%Y%m%dT%H%M%S)"
fi
mkdir -p "$dir/corpus/$target" "$dir/crashes/$target"
seeds="$here/tests/fuzz/corpus/$target"
if [ "$target" = checkpoint ] && [ -z "$(ls -A "$seeds" 2>/dev/null)" ]; then
  cmake --build "$dir" -j"$(nproc)" --target make_checkpoint_seeds
  seeds="$dir/seeds/checkpoint"
  rm -rf "$seeds"
  "$dir/tests/fuzz/make_checkpoint_seeds" "$seeds"
  # the states carry no version of their own (a core/blob payload): the seeds' checksum stands
  # for the format
  sum=$(cat "$seeds"/* | cksum | cut -d' ' -f1)
  if [ "$(cat "$dir/corpus/checkpoint.seeds" 2>/dev/null)" != "$sum" ]; then
    echo "checkpoint: new seeds, starting a fresh grown corpus"
    rm -rf "$dir/corpus/checkpoint"
    mkdir -p "$dir/corpus/checkpoint"
    echo "$sum" > "$dir/corpus/checkpoint.seeds"
  fi
fi
case "$target" in
  packing|triaxial_result|py_cell_state|curve_set|scheme_b|full_dem_checkpoint|cache_entry|resume_semantic)
    cmake --build "$dir" -j"$(nproc)" --target make_saved_seeds
    all="$dir/seeds/saved"
    if [ ! -d "$all/$target" ] || [ "$dir/tests/fuzz/make_saved_seeds" -nt "$all/$target" ]; then
      rm -rf "$all"
      "$dir/tests/fuzz/make_saved_seeds" "$all" > "$dir/make_saved_seeds.log" 2>&1 ||
        { cat "$dir/make_saved_seeds.log"; exit 1; }
    fi
    seeds="$all/$target"
    sum=$(cat "$seeds"/* | cksum | cut -d' ' -f1)
    if [ "$(cat "$dir/corpus/$target.seeds" 2>/dev/null)" != "$sum" ]; then
      echo "$target: new seeds, starting a fresh grown corpus"
      rm -rf "$dir/corpus/$target"
      mkdir -p "$dir/corpus/$target"
      echo "$sum" > "$dir/corpus/$target.seeds"
    fi
    ;;
esac
log="$dir/fuzz_$target.log"
set +e
"$dir/tests/fuzz/fuzz_$target" -max_total_time="$secs" -timeout=10 -rss_limit_mb=4096 \
  -artifact_prefix="$dir/crashes/$target/" -print_final_stats=1 \
  "$dir/corpus/$target" "$seeds" > "$log" 2>&1
rc=$?
set -e
execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
crashes=$(ls "$dir/crashes/$target" | wc -l)
corpus=$(ls "$dir/corpus/$target" | wc -l)
echo "fuzz $target: ${secs} s, executions=${execs}, corpus=${corpus}, crashes=${crashes}, exit=${rc} (log: $log)"
[ "$rc" -eq 0 ] && [ "$crashes" -eq 0 ]
