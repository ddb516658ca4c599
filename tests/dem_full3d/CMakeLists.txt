# test_dem_full3d: the full 3-D reference model's DEM parts (segmented pile, soil body);
# test_full_dem_pile: the body coupled to the beam (coupling/cells/full_dem_pile).
if(TARGET dembeam_dem_full3d)
  dembeam_add_test(test_dem_full3d SOURCES test_segmented_pile.cpp test_soil_body.cpp
                   LIBS dembeam_dem_full3d)
  target_compile_options(test_dem_full3d PRIVATE $<$<CONFIG:Release>:-O3>)
  if(TARGET dembeam_coupling)
    dembeam_add_test(test_full_dem_pile SOURCES test_full_dem_pile.cpp LIBS dembeam_coupling)
    # the hybrid's near-surface block (coupling/cells/surface_block) and its hybrid run
    dembeam_add_test(test_surface_block SOURCES test_surface_block.cpp LIBS dembeam_coupling)
    # `dembeam run` of a full_dem_pile case: zero load, threads, kill and --resume
    dembeam_add_test(test_full_dem_cli SOURCES test_full_dem_cli.cpp LIBS dembeam_core)
    target_compile_definitions(test_full_dem_cli PRIVATE DEMBEAM_EXE="$<TARGET_FILE:dembeam>")
    add_dependencies(test_full_dem_cli dembeam)
  endif()
endif()
