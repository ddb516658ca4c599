#!/usr/bin/env bash
# ThreadSanitizer on the multi-threaded DEM and hybrid tests.
# Usage: scripts/tsan.sh [BUILD_DIR=build-tsan] [Catch2 test spec for test_dem, default: all]
#        TSAN_HYBRID=0 skips test_hybrid (the Scheme A prefetch: cells extended on several
#        threads at once, threads inside a cell when there are fewer cells than threads).
#        TSAN_CELLS=1 adds test_dem_cells (the small DEM cells: packing, consolidation, pushes,
#        the cell cache's concurrent fills on std::threads; its [slow] cases excluded).
#        TSAN_MPI=1 configures with -DDEMBEAM_MPI=ON and adds the MPI path: test_hybrid_mpi under
#        mpiexec -np 2 (Scheme B's cells on the other rank) and test_hybrid_mpi_cli (mpiexec -np 2
#        dembeam run of the small DEM hybrids, Scheme A and B, against one process; the TSan-built
#        dembeam is the program run). Open MPI itself is not instrumented: its own threads and
#        the happens-before of messages are not seen (ignore_noninstrumented_modules=1); races
#        between our threads inside one rank are.
#
# GCC's libgomp is not built with TSan, so its barriers look like races (false positives). This
# script therefore builds with clang and LLVM's OpenMP runtime (libomp, Debian libomp-14-dev),
# whose OMPT tool Archer (libarcher.so, same package; loaded by libomp when the program runs
# under TSan) tells TSan about every OpenMP barrier, fork/join and reduction. No suppression
# file is used. TSAN_OPTIONS ignore_noninstrumented_modules=1 (what Archer asks for) skips
# accesses made inside uninstrumented libraries (libomp itself, libstdc++); every access made by
# our code is checked.
#
# Before the real run two 15-line control programs built with the same flags check the tooling:
# a real data race inside an OpenMP region must be reported, and a race-free region with a
# barrier must not be (the same program IS reported with Archer disabled, OMP_TOOL=disabled:
# the false positive of an unannotated runtime). Then dembeam_dem and test_dem are built with
# -fsanitize=thread and test_dem runs with OMP_NUM_THREADS=2 (the thread-count invariance case
# runs 1000 grains on 2 threads through every parallel phase of a step).
# Then all of test_hybrid (the Scheme A prefetch runs cell extensions on an OpenMP team, and with
# DEM cells nests the engine's parallel regions inside it: 2 across cells x 2 inside) the same way.
# Exit status 0 only when both controls behave and the tests pass without a TSan report.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dir="${1:-$here/build-tsan}"
spec="${2:-}"
jobs="$(nproc)"; [ "$jobs" -gt 2 ] && jobs=2
mkdir -p "$dir"
archer="$(clang++ -print-file-name=libarcher.so)"
[ -f "$archer" ] || archer="$(ls /usr/lib/llvm-*/lib/libarcher.so 2>/dev/null | head -1)"
if [ ! -f "$archer" ]; then
  echo "tsan.sh: libarcher.so not found: install libomp-dev (Debian: libomp-14-dev for clang 14)" >&2
  exit 1
fi
export OMP_TOOL_LIBRARIES="$archer"
export TSAN_OPTIONS="halt_on_error=1 exitcode=66 second_deadlock_stack=1 ignore_noninstrumented_modules=1"
export ARCHER_OPTIONS="verbose=0"
export OMP_NUM_THREADS=2
flags=(-fsanitize=thread -fopenmp=libomp -g -O1)

# --- controls ----------------------------------------------------------------------------------
cat > "$dir/control_race.cpp" <<'EOF'
#include <cstdio>
int main() {
  int x = 0;
#pragma omp parallel num_threads(2)
  { x += 1; }  // unsynchronised read-modify-write: a data race
  std::printf("%d\n", x);
}
EOF
cat > "$dir/control_barrier.cpp" <<'EOF'
#include <cstdio>
int main() {
  double a[2] = {0, 0}, b[2] = {0, 0};
#pragma omp parallel num_threads(2)
  {
    int t = 0;
#pragma omp for
    for (int i = 0; i < 2; ++i) { a[i] = i + 1; t = i; }
    // implicit barrier: the reads below are ordered after the writes above
    b[t] = a[0] + a[1];
  }
  std::printf("%g %g\n", b[0], b[1]);
}
EOF
for c in race barrier; do clang++ "${flags[@]}" "$dir/control_$c.cpp" -o "$dir/control_$c"; done
set +e
"$dir/control_race" > "$dir/control_race.log" 2>&1; rc_race=$?
"$dir/control_barrier" > "$dir/control_barrier.log" 2>&1; rc_barrier=$?
OMP_TOOL=disabled "$dir/control_barrier" > "$dir/control_barrier_no_archer.log" 2>&1
set -e
if ! grep -q "WARNING: ThreadSanitizer: data race" "$dir/control_race.log"; then
  echo "tsan.sh: control FAILED: the deliberate race was not reported (rc $rc_race):" >&2
  cat "$dir/control_race.log" >&2; exit 1
fi
if [ "$rc_barrier" -ne 0 ] || grep -q "ThreadSanitizer" "$dir/control_barrier.log"; then
  echo "tsan.sh: control FAILED: a race-free barrier was reported (Archer not active?):" >&2
  cat "$dir/control_barrier.log" >&2; exit 1
fi
# without Archer the race-free barrier is reported: the false positive Archer removes
if grep -q "WARNING: ThreadSanitizer" "$dir/control_barrier_no_archer.log"; then
  without="reported without Archer, as expected"
else
  without="also clean without Archer"
fi
echo "tsan.sh: controls ok: deliberate race reported; race-free barrier clean with Archer" \
  "($without); archer: $archer"

# --- the DEM tests -----------------------------------------------------------------------------
mpi=OFF
[ "${TSAN_MPI:-0}" = 1 ] && mpi=ON
CC=clang CXX=clang++ cmake -S "$here" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDEMBEAM_TSAN=ON \
  -DDEMBEAM_MPI=$mpi -DDEMBEAM_PYTHON=OFF -DDEMBEAM_BUILD_BENCH=OFF > "$dir/configure.log" 2>&1 ||
  { cat "$dir/configure.log"; exit 1; }
targets=(test_dem)
[ "${TSAN_HYBRID:-1}" = 1 ] && targets+=(test_hybrid)
[ "${TSAN_CELLS:-0}" = 1 ] && targets+=(test_dem_cells)
[ "$mpi" = ON ] && targets+=(test_hybrid_mpi test_hybrid_mpi_cli dembeam)
cmake --build "$dir" -j"$jobs" --target "${targets[@]}"
status=0
run_one() {  # name binary [spec] (TSAN_LAUNCH: a launcher, e.g. mpiexec -np 2)
  local name=$1 bin=$2 sp=${3:-}
  local log="$dir/tsan_$name.log" start rc secs reports summary
  start=$(date +%s)
  set +e
  rm -f "$dir/tsan_$name.report".*
  # reports of every process (mpiexec's ranks, the dembeam runs a CLI test starts) in files
  TSAN_OPTIONS="$TSAN_OPTIONS log_path=$dir/tsan_$name.report" ${TSAN_LAUNCH:-} "$bin" ${sp:+"$sp"} > "$log" 2>&1
  rc=$?
  set -e
  secs=$(( $(date +%s) - start ))
  reports=$(cat "$log" "$dir/tsan_$name.report".* 2>/dev/null | grep -c "WARNING: ThreadSanitizer" || true)
  # Catch2's summary, or the MPI test's own "PASSED: ..." line
  summary=$(grep -E "^(All tests passed|test cases:|PASSED:|FAILED:)" "$log" | tail -1 || true)
  echo "tsan $name: OMP_NUM_THREADS=2, ${secs} s, TSan reports=${reports}, exit=${rc}: ${summary} (log: $log)"
  [ "$rc" -eq 0 ] && [ "$reports" -eq 0 ] || status=1
}
run_one test_dem "$dir/tests/dem/test_dem" "$spec"
[ "${TSAN_HYBRID:-1}" = 1 ] && run_one test_hybrid "$dir/tests/hybrid/test_hybrid"
[ "${TSAN_CELLS:-0}" = 1 ] && run_one test_dem_cells "$dir/tests/dem_cells/test_dem_cells" "~[slow]"
if [ "$mpi" = ON ]; then
  mpirun_flags=(--oversubscribe -np 2)
  [ "$(id -u)" = 0 ] && mpirun_flags=(--allow-run-as-root "${mpirun_flags[@]}")
  TSAN_LAUNCH="mpiexec ${mpirun_flags[*]} -x TSAN_OPTIONS -x OMP_TOOL_LIBRARIES -x ARCHER_OPTIONS -x OMP_NUM_THREADS" \
    run_one test_hybrid_mpi "$dir/tests/hybrid/test_hybrid_mpi"
  # the CLI test starts mpiexec itself (-np 2) on the TSan-built dembeam; the environment is inherited
  DEMBEAM_CACHE=off run_one test_hybrid_mpi_cli "$dir/tests/hybrid/test_hybrid_mpi_cli" "~[slow]"
fi
exit $status
