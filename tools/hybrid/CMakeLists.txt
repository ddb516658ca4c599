# Studies of the DEM–beam hybrid (not tests; built with the project).

# The stability study: writes the data of validation/stability/ (it builds its piles and cells
# with the hybrid tests' fixtures, tests/hybrid/hybrid_fixtures.hpp).
if(TARGET dembeam_coupling)
  add_executable(hybrid_stability_study hybrid_stability_study.cpp)
  target_link_libraries(hybrid_stability_study PRIVATE dembeam_coupling dembeam_options)
  target_include_directories(hybrid_stability_study PRIVATE ${PROJECT_SOURCE_DIR}/tests/hybrid)
endif()
