# Measurement and demonstration tools of the DEM engine (not tests; built with the project).

# Seed-sized (2e5 grains) pile-segment cell generated and relaxed: a documented demonstration.
if(TARGET dembeam_dem_cells)
  add_executable(dem_seed_cell_demo seed_cell_demo.cpp)
  target_link_libraries(dem_seed_cell_demo PRIVATE dembeam_dem_cells dembeam_options)
  # The porosity search of a pile-segment cell: full-size against coarse-seeded, every trial.
  add_executable(dem_porosity_search porosity_search.cpp)
  target_link_libraries(dem_porosity_search PRIVATE dembeam_dem_cells dembeam_options)
endif()

# Hashes of the reference scene's state after N steps: bit-identity of kernel rewrites.
add_executable(dem_state_hash state_hash.cpp)
target_link_libraries(dem_state_hash PRIVATE dembeam_dem dembeam_options)
target_compile_definitions(dem_state_hash PRIVATE DEMBEAM_PEERS_DIR="${PROJECT_SOURCE_DIR}/bench/peers")

# Cost per particle-step at 20k, 50k and 100k measured in turn in one process (O(N) check).
add_executable(dem_cost_by_size cost_by_size.cpp)
target_link_libraries(dem_cost_by_size PRIVATE dembeam_dem dembeam_options)
target_compile_definitions(dem_cost_by_size PRIVATE DEMBEAM_PEERS_DIR="${PROJECT_SOURCE_DIR}/bench/peers")
# The 2-thread speed-up and the cost on 1 and 2 threads, all sizes in turn in one process.
add_executable(dem_speedup speedup.cpp)
target_link_libraries(dem_speedup PRIVATE dembeam_dem dembeam_options)
target_compile_definitions(dem_speedup PRIVATE DEMBEAM_PEERS_DIR="${PROJECT_SOURCE_DIR}/bench/peers")

# In-process A/B of the single-precision pair state against the double one, all sizes in turn.
add_executable(dem_pair_state_ab pair_state_ab.cpp)
target_link_libraries(dem_pair_state_ab PRIVATE dembeam_dem dembeam_options)
target_compile_definitions(dem_pair_state_ab PRIVATE DEMBEAM_PEERS_DIR="${PROJECT_SOURCE_DIR}/bench/peers")

# Cost per grain-step of the full 3-D soil body at its default extents, on 1 and 2 threads.
if(TARGET dembeam_dem_full3d)
  add_executable(full3d_body_cost full3d_body_cost.cpp)
  target_link_libraries(full3d_body_cost PRIVATE dembeam_dem_full3d dembeam_options)
endif()

# A py-cell run's cell in slabs of its height (porosity, p and stress per slab): the diagnostic
# of the cell-height study (validation/coarse_graining/README.md).
if(TARGET dembeam_coupling)
  add_executable(cell_profile cell_profile.cpp)
  target_link_libraries(cell_profile PRIVATE dembeam_coupling dembeam_options)
endif()
# Steps and CPU seconds of a py-cell case's phases, with every check of the stop criteria.
if(TARGET dembeam_coupling)
  add_executable(cell_phases cell_phases.cpp)
  target_link_libraries(cell_phases PRIVATE dembeam_coupling dembeam_options)
endif()

# In-process A/B of per-grain stiffness factors against one stiffness (the full kernel), all sizes in turn.
add_executable(dem_stiffness_factor_ab stiffness_factor_ab.cpp)
target_link_libraries(dem_stiffness_factor_ab PRIVATE dembeam_dem dembeam_options)
target_compile_definitions(dem_stiffness_factor_ab PRIVATE DEMBEAM_PEERS_DIR="${PROJECT_SOURCE_DIR}/bench/peers")

# In-process A/B of two pair-kernel variants with the same bits, all sizes in turn.
add_executable(dem_kernel_ab kernel_ab.cpp)
target_link_libraries(dem_kernel_ab PRIVATE dembeam_dem dembeam_options)
target_compile_definitions(dem_kernel_ab PRIVATE DEMBEAM_PEERS_DIR="${PROJECT_SOURCE_DIR}/bench/peers")
