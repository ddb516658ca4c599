# dembeam_coupling: the only place where dem/ and beam/ meet. One library, by concern:
#   schema/   the case schema: TOML -> typed specs, validated once (case_loader, cell_case_loader)
#   cells/    the lateral soil cells (DEM, stand-in) and where they run (cell executors: local,
#             MPI, the full 3-D body), the fitted equations at a cell's conditions
#   schemes/  the couplings of cells to the beam: Scheme A (cached curves, interpolation,
#             adaptive placement), Scheme B (partitioned, interface acceleration), DemSoilReaction
#   jobs/     the run drivers the CLI and the Python module call (pile, hybrid, cell jobs)
add_library(dembeam_coupling STATIC
  schema/case_loader.cpp
  schema/cell_case_loader.cpp
  schema/limits.cpp
)
target_link_libraries(dembeam_coupling PUBLIC dembeam_beam dembeam_beam_py dembeam_core dembeam_options)
# The hybrid: lateral cells, DemSoilReaction, Schemes A/B, interpolation, hybrid job.
target_sources(dembeam_coupling PRIVATE
  cells/stand_in_cell.cpp
  cells/cell_executor.cpp
  cells/cell_counters.cpp
  cells/nested_parallel.cpp
  cells/dem_cell.cpp
  cells/cell_cache.cpp
  cells/fitted_reference.cpp
  cells/size_correction.cpp
  cells/mpi_ranks.cpp
  schemes/curve_interpolation.cpp
  schemes/dem_soil_reaction.cpp
  schemes/scheme_a.cpp
  schemes/interface_acceleration.cpp
  schemes/scheme_b.cpp
  schemes/adaptive_placement.cpp
  schemes/fidelity_refinement.cpp
  jobs/hybrid_job.cpp
  jobs/cell_jobs.cpp
  jobs/cell_job_blobs.cpp
)
target_link_libraries(dembeam_coupling PUBLIC dembeam_beam dembeam_beam_py dembeam_dem dembeam_dem_cells OpenMP::OpenMP_CXX)
# The cell cache's engine version: a hash of the DEM engine and cell sources and of the
# compiler, re-read at every build (cmake/EngineHash.cmake; the header is rewritten only when
# the hash changes).
set(DEMBEAM_ENGINE_HASH_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(dembeam_engine_hash
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}
          "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} native=${DEMBEAM_NATIVE}"
          -DOUT=${DEMBEAM_ENGINE_HASH_DIR}/dembeam_engine_hash.hpp -P ${PROJECT_SOURCE_DIR}/cmake/EngineHash.cmake
  BYPRODUCTS ${DEMBEAM_ENGINE_HASH_DIR}/dembeam_engine_hash.hpp
  COMMENT "DEM engine hash" VERBATIM)
add_dependencies(dembeam_coupling dembeam_engine_hash)
target_include_directories(dembeam_coupling PRIVATE ${DEMBEAM_ENGINE_HASH_DIR})
set_source_files_properties(cells/cell_cache.cpp PROPERTIES COMPILE_DEFINITIONS DEMBEAM_VERSION="${PROJECT_VERSION}")
# The full 3-D reference: the DEM soil body around a segmented pile, coupled by Scheme B.
target_sources(dembeam_coupling PRIVATE cells/full_dem_pile.cpp cells/surface_block.cpp jobs/full_dem_job.cpp)
target_link_libraries(dembeam_coupling PUBLIC dembeam_dem_full3d)
# The pile run driver: beam analysis -> CSV/JSON outputs -> scripts/plot_pile.py.
target_sources(dembeam_coupling PRIVATE jobs/pile_job.cpp jobs/pile_tables.cpp)
target_compile_definitions(dembeam_coupling PRIVATE DEMBEAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Optional MPI: the cells of a hybrid run over MPI ranks, Scheme A (mpi_curve_host) and
# Scheme B (mpi_cell_executor): -DDEMBEAM_MPI=ON (Open MPI).
option(DEMBEAM_MPI "Build the hybrid's cells over MPI ranks (Open MPI)" OFF)
if(DEMBEAM_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_sources(dembeam_coupling PRIVATE cells/mpi_cell_executor.cpp schemes/mpi_curve_host.cpp)
  target_link_libraries(dembeam_coupling PUBLIC MPI::MPI_CXX)
  target_compile_definitions(dembeam_coupling PUBLIC DEMBEAM_HAVE_MPI=1)
endif()
