# Benchmarks (Google Benchmark, beside the DEM reference scene of `dembeam bench` in peers/):
# built with the project when Google Benchmark is found, never run by ctest. Run them by hand, e.g.
#   build/bench/bench_beam --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
# bench_beam: the 200-element, 50-step API sand pile (KINSOL+KLU vs dense Eigen LU), KLU factor vs
# refactor, residual and Jacobian assembly.
add_executable(bench_beam bench_beam.cpp)
target_link_libraries(bench_beam PRIVATE dembeam_beam dembeam_beam_py dembeam_options benchmark::benchmark)
