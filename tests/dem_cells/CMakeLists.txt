# test_dem_cells: the seed's DEM cells on small, fast cells, and the cell case loader.
# Skipped while the cells library is not part of the build (dem/CMakeLists.txt adds dem/cells).
if(TARGET dembeam_dem_cells)
  set(_cells_tests test_pile_cell.cpp test_coarse_search.cpp test_triaxial.cpp test_py_curve_fit.cpp)
  set(_cells_libs dembeam_dem_cells)
  if(TARGET dembeam_coupling)
    list(APPEND _cells_tests test_cell_case_loader.cpp test_fitted_reference.cpp test_cell_cache.cpp test_limits_cells.cpp)
    list(APPEND _cells_libs dembeam_coupling)
  endif()
  dembeam_add_test(test_dem_cells SOURCES ${_cells_tests} LIBS ${_cells_libs})
  target_compile_options(test_dem_cells PRIVATE $<$<CONFIG:Release>:-O3>)
endif()
