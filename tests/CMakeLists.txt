# One Catch2 executable per library or feature (test_core, test_beam, test_beam_py, test_dem,
# test_dem_cells, test_coupling, test_hybrid, test_app), each registered with ctest through
# dembeam_add_test (cmake/DembeamOptions.cmake). Benchmarks are in bench/ (built, not run).
foreach(sub core beam beam_py dem dem_cells dem_full3d coupling hybrid validation app python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
