# Git revision baked into the build, for `dembeam --version` and run provenance.
find_package(Git QUIET)
set(DEMBEAM_GIT_REVISION "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE _rev
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0 AND _rev)
    set(DEMBEAM_GIT_REVISION "${_rev}")
  endif()
endif()
set(DEMBEAM_EIGEN_VERSION "${Eigen3_VERSION}")
set(DEMBEAM_SUNDIALS_VERSION "${SUNDIALS_VERSION}")
set(DEMBEAM_TOMLPP_VERSION "${tomlplusplus_VERSION}")
set(DEMBEAM_CLI11_VERSION "${CLI11_VERSION}")
