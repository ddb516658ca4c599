# The git revision is read at build time, not here (cmake/GitRevision.cmake, target
# dembeam_git_revision in app/): a configure-time value goes stale with every commit.
set(DEMBEAM_EIGEN_VERSION "${Eigen3_VERSION}")
set(DEMBEAM_SUNDIALS_VERSION "${SUNDIALS_VERSION}")
set(DEMBEAM_TOMLPP_VERSION "${tomlplusplus_VERSION}")
set(DEMBEAM_CLI11_VERSION "${CLI11_VERSION}")
