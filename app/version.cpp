#include <klu.h>
#include <sundials/sundials_config.h>

#include <Eigen/Core>
#include <sstream>
#include <toml++/toml.h>

#include "app/commands.hpp"
#include "dembeam_git_revision.hpp"  // generated at build time (cmake/GitRevision.cmake)

namespace dembeam::app {

int& exit_status() {
  static int code = 0;
  return code;
}

std::string version_text() {
  std::ostringstream os;
  os << "dembeam " << DEMBEAM_VERSION << " (git " << DEMBEAM_GIT_REVISION << ")\n"
     << "  compiler  " << __VERSION__ << "\n"
     << "  Eigen     " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "."
     << EIGEN_MINOR_VERSION << "\n"
     << "  SUNDIALS  " << SUNDIALS_VERSION << " (KINSOL, IDA, SUNLinSol_KLU)\n"
     << "  KLU       " << KLU_MAIN_VERSION << "." << KLU_SUB_VERSION << "."
     << KLU_SUBSUB_VERSION << " (SuiteSparse)\n"
     << "  toml++    " << TOML_LIB_MAJOR << "." << TOML_LIB_MINOR << "." << TOML_LIB_PATCH << "\n"
     << "  CLI11     " << CLI11_VERSION << "\n"
#ifdef _OPENMP
     << "  OpenMP    " << _OPENMP << "\n"
#endif
     << "  build     " << DEMBEAM_BUILD_TYPE;
  return os.str();
}

}  // namespace dembeam::app
