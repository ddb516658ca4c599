# One Catch2 executable per library (test_core, test_beam, test_beam_py, test_dem, test_coupling, test_app),
# each registered with ctest through dembeam_add_test (cmake/DembeamOptions.cmake).
foreach(sub core beam beam_py dem coupling app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
