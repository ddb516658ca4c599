# test_hybrid: the DEM–beam hybrid with stand-in cells (fast), Schemes A/B, interpolation,
# adaptive placement, stability detections; the MPI equality test when DEMBEAM_MPI is ON.
dembeam_add_test(test_hybrid
  SOURCES test_scheme_a.cpp test_scheme_b.cpp test_load_path.cpp test_dem_cell.cpp test_interpolation.cpp test_stability.cpp
          test_size_correction.cpp test_fidelity_refinement.cpp test_resume_integrity.cpp test_resume_counters.cpp
  LIBS dembeam_coupling)
# `dembeam run --resume` of killed hybrid runs (needs the dembeam program).
dembeam_add_test(test_hybrid_cli SOURCES test_hybrid_cli.cpp test_cell_cache_cli.cpp LIBS dembeam_core)
target_compile_definitions(test_hybrid_cli PRIVATE DEMBEAM_EXE="$<TARGET_FILE:dembeam>")
add_dependencies(test_hybrid_cli dembeam)
# MPI equality test: only with DEMBEAM_MPI=ON and an mpiexec (Open MPI flags: root in CI
# containers, 2 ranks on small machines).
if(DEMBEAM_MPI AND MPIEXEC_EXECUTABLE)
  add_executable(test_hybrid_mpi test_hybrid_mpi.cpp)
  target_link_libraries(test_hybrid_mpi PRIVATE dembeam_coupling dembeam_options)
  add_test(NAME hybrid_mpi_equality
           COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe ${MPIEXEC_NUMPROC_FLAG} 2
                   $<TARGET_FILE:test_hybrid_mpi>)
  set_tests_properties(hybrid_mpi_equality PROPERTIES LABELS "unit;mpi" TIMEOUT 300)
  # `mpiexec -np 2 dembeam run` of the small DEM hybrids against one process, byte for byte.
  add_executable(test_hybrid_mpi_cli test_hybrid_mpi_cli.cpp)
  target_link_libraries(test_hybrid_mpi_cli PRIVATE Catch2::Catch2WithMain dembeam_options)
  target_compile_definitions(test_hybrid_mpi_cli PRIVATE DEMBEAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DEMBEAM_EXE="$<TARGET_FILE:dembeam>" MPIEXEC="${MPIEXEC_EXECUTABLE}" MPIEXEC_NUMPROC_FLAG="${MPIEXEC_NUMPROC_FLAG}")
  add_dependencies(test_hybrid_mpi_cli dembeam)
  add_test(NAME hybrid_mpi_cli COMMAND test_hybrid_mpi_cli "~[slow]" --warn NoTests)
  set_tests_properties(hybrid_mpi_cli PROPERTIES LABELS "unit;mpi" TIMEOUT 600 ENVIRONMENT "DEMBEAM_CACHE=off")
endif()
