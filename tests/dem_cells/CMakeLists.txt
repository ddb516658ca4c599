# test_dem_cells: the seed's DEM cells on small, fast cells (issue 5). Skipped while the cells
# library is not part of the build (dem/CMakeLists.txt adds dem/cells when present).
if(TARGET dembeam_dem_cells)
  dembeam_add_test(test_dem_cells SOURCES test_pile_cell.cpp test_triaxial.cpp LIBS dembeam_dem_cells)
  target_compile_options(test_dem_cells PRIVATE $<$<CONFIG:Release>:-O3>)
endif()
