# test_hybrid: the DEM–beam hybrid with stand-in cells (fast), Schemes A/B, interpolation,
# adaptive placement, stability detections; the MPI equality test when DEMBEAM_MPI is ON.
dembeam_add_test(test_hybrid
  SOURCES test_scheme_a.cpp test_scheme_b.cpp test_dem_cell.cpp test_interpolation.cpp
  LIBS dembeam_coupling)
