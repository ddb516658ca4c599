# The dembeam program: a thin main plus one file per subcommand.
set(DEMBEAM_APP_SOURCES main.cpp version.cpp cmd_run.cpp)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_bench.cpp)
  list(APPEND DEMBEAM_APP_SOURCES cmd_bench.cpp)
endif()
add_executable(dembeam ${DEMBEAM_APP_SOURCES})
target_link_libraries(dembeam PRIVATE dembeam_coupling CLI11::CLI11 dembeam_options
                      SUNDIALS::kinsol Eigen3::Eigen tomlplusplus::tomlplusplus)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_bench.cpp)
  target_compile_definitions(dembeam PRIVATE DEMBEAM_HAVE_BENCH_DEM)
endif()
target_compile_definitions(dembeam PRIVATE
  DEMBEAM_VERSION="${PROJECT_VERSION}"
  DEMBEAM_GIT_REVISION="${DEMBEAM_GIT_REVISION}"
  DEMBEAM_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  DEMBEAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
target_include_directories(dembeam PRIVATE ${KLU_INCLUDE_DIR})
