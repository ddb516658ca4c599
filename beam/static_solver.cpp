// KINSOL + KLU Newton solver and its dense Eigen LU baseline (beam/static_solver.hpp).
#include "beam/static_solver.hpp"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <sstream>
#include <vector>
#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <kinsol/kinsol.h>
#include <limits>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "core/check.hpp"

namespace dembeam::beam {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinSolDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct KinMemDeleter {
  void operator()(void* mem) const { KINFree(&mem); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolDeleter>;
using KinMemPtr = std::unique_ptr<void, KinMemDeleter>;

bool all_finite(const double* x, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(x[i])) return false;
  return true;
}

}  // namespace

// Declaration order = construction order; destruction runs in reverse (KINSOL memory first,
// context last), as the SUNDIALS skeleton requires.
struct StaticSolver::Kinsol {
  ContextPtr ctx;
  VectorPtr u, u_scale, f_scale, x, b;  // x, b: the refinement's linear solves
  MatrixPtr J;
  LinSolPtr ls;
  KinMemPtr mem;
  std::string last_error;
  NonlinearSystem* system = nullptr;
  long fatal_hits = 0;

  static int residual_cb(N_Vector u, N_Vector f, void* data) {
    auto* self = static_cast<Kinsol*>(data);
    const int n = static_cast<int>(N_VGetLength(u));
    const Status s = self->system->residual(N_VGetArrayPointer(u), N_VGetArrayPointer(f));
    if (s == Status::kOk && !all_finite(N_VGetArrayPointer(f), n)) return 1;
    if (s == Status::kFatal) ++self->fatal_hits;
    return to_sundials(s);
  }

  static int jacobian_cb(N_Vector u, N_Vector /*fu*/, SUNMatrix J, void* data, N_Vector,
                         N_Vector) {
    auto* self = static_cast<Kinsol*>(data);
    SparseJacobian& pat = self->system->jacobian_pattern();
    const Status s = self->system->jacobian(N_VGetArrayPointer(u), pat.valuePtr());
    if (s != Status::kOk) return to_sundials(s);
    // kinLsSetup zeroed J including its index arrays: write the whole pattern every call.
    const sunindextype n = pat.cols(), nnz = pat.nonZeros();
    std::copy(pat.outerIndexPtr(), pat.outerIndexPtr() + n + 1, SUNSparseMatrix_IndexPointers(J));
    std::copy(pat.innerIndexPtr(), pat.innerIndexPtr() + nnz, SUNSparseMatrix_IndexValues(J));
    std::copy(pat.valuePtr(), pat.valuePtr() + nnz, SUNSparseMatrix_Data(J));
    return all_finite(pat.valuePtr(), static_cast<int>(nnz)) ? 0 : 1;
  }

  static void error_cb(int /*code*/, const char* module, const char* function, char* msg,
                       void* data) {
    static_cast<Kinsol*>(data)->last_error =
        std::string(module) + "::" + function + ": " + msg;
  }
};

StaticSolver::StaticSolver(NonlinearSystem& system, Backend backend)
    : system_(system), backend_(backend) {
  if (backend_ != Backend::kKinsolKlu) return;
  const sunindextype n = system_.size();
  SparseJacobian& pat = system_.jacobian_pattern();
  DB_CHECK(pat.isCompressed() && pat.rows() == n && pat.cols() == n,
           "Jacobian pattern must be compressed and " << n << " x " << n);
  kin_ = std::make_unique<Kinsol>();
  Kinsol& k = *kin_;
  k.system = &system_;
  SUNContext ctx = nullptr;
  DB_CHECK(SUNContext_Create(nullptr, &ctx) == 0, "SUNContext_Create failed");
  k.ctx.reset(ctx);
  k.u.reset(N_VNew_Serial(n, ctx));
  DB_CHECK(k.u, "N_VNew_Serial failed");
  k.u_scale.reset(N_VClone(k.u.get()));
  k.f_scale.reset(N_VClone(k.u.get()));
  k.x.reset(N_VClone(k.u.get()));
  k.b.reset(N_VClone(k.u.get()));
  N_VConst(0.0, k.u.get());
  k.J.reset(SUNSparseMatrix(n, n, pat.nonZeros(), CSC_MAT, ctx));
  DB_CHECK(k.J, "SUNSparseMatrix failed (nnz " << pat.nonZeros() << ")");
  k.ls.reset(SUNLinSol_KLU(k.u.get(), k.J.get(), ctx));
  DB_CHECK(k.ls, "SUNLinSol_KLU failed (incompatible matrix/vector)");
  // The pile Jacobian is banded (block tridiagonal) with a dominant diagonal: the natural
  // ordering has no fill outside the band, and a block-triangular pre-ordering finds nothing.
  // Both cut the symbolic analysis that 6.4.1 redoes at every KINSol call (STYLE §4).
  DB_CHECK(SUNLinSol_KLUSetOrdering(k.ls.get(), 2) == SUNLS_SUCCESS, "SUNLinSol_KLUSetOrdering");
  sun_klu_common* klu = SUNLinSol_KLUGetCommon(k.ls.get());
  klu->btf = 0;
  // Initial LU storage: the banded factors need about nnz(A); KLU's default (10 nnz + n) made a
  // fresh ~0.8 MB mmap per KINSol call, and its munmap (a TLB shootdown) cost more than the
  // factorisation itself. KLU grows the storage if ever needed.
  klu->initmem = 1.5;
  klu->initmem_amd = 1.5;
  k.mem.reset(KINCreate(ctx));
  DB_CHECK(k.mem, "KINCreate failed");
  void* mem = k.mem.get();
  DB_CHECK(KINSetErrHandlerFn(mem, &Kinsol::error_cb, &k) == KIN_SUCCESS, "KINSetErrHandlerFn");
  DB_CHECK(KINInit(mem, &Kinsol::residual_cb, k.u.get()) == KIN_SUCCESS, "KINInit");
  DB_CHECK(KINSetUserData(mem, &k) == KIN_SUCCESS, "KINSetUserData");
  DB_CHECK(KINSetLinearSolver(mem, k.ls.get(), k.J.get()) == KINLS_SUCCESS, "KINSetLinearSolver");
  // Mandatory for sparse matrices: KINSOL has no difference-quotient sparse Jacobian.
  DB_CHECK(KINSetJacFn(mem, &Kinsol::jacobian_cb) == KINLS_SUCCESS, "KINSetJacFn");
  DB_CHECK(KINSetMaxSetupCalls(mem, 1) == KIN_SUCCESS, "KINSetMaxSetupCalls");  // exact Newton
  DB_CHECK(KINSetPrintLevel(mem, 0) == KIN_SUCCESS, "KINSetPrintLevel");
}

StaticSolver::~StaticSolver() = default;

NewtonReport StaticSolver::solve(Eigen::VectorXd& u, const Eigen::VectorXd& u_scale,
                                 const Eigen::VectorXd& f_scale, const NewtonOptions& options) {
  DB_CHECK(u.size() == system_.size() && u_scale.size() == u.size() && f_scale.size() == u.size(),
           "vector sizes");
  DB_CHECK(u_scale.minCoeff() > 0.0 && f_scale.minCoeff() > 0.0, "scales must be positive");
  return backend_ == Backend::kKinsolKlu ? solve_kinsol(u, u_scale, f_scale, options)
                                         : solve_dense(u, u_scale, f_scale, options);
}

Status StaticSolver::scaled_residual_norm(const Eigen::VectorXd& u, const Eigen::VectorXd& f_scale,
                                          double* norm, Eigen::VectorXd* r) {
  r->resize(u.size());
  const Status s = system_.residual(u.data(), r->data());
  if (s != Status::kOk) {
    *norm = std::numeric_limits<double>::infinity();
    return s;
  }
  *norm = r->cwiseProduct(f_scale).cwiseAbs().maxCoeff();
  if (!std::isfinite(*norm)) return Status::kRecoverable;
  return Status::kOk;
}

double StaticSolver::roundoff_floor(const Eigen::VectorXd& u, const Eigen::VectorXd& du,
                                    const Eigen::VectorXd& f_scale) {
  SparseJacobian& pat = system_.jacobian_pattern();
  const Eigen::Index n = u.size();
  Eigen::VectorXd m = Eigen::VectorXd::Zero(n), r(n);
  Status s = Status::kOk;
  if (system_.split_residual(u.data(), du.data(), r.data(), m.data(), &s)) {
    // The state u + du is held unrounded: its floor is the evaluation's, the sum of the terms'
    // magnitudes of each row, plus the correction's products with the Jacobian.
    if (s != Status::kOk) return 0.0;
    if (system_.jacobian(u.data(), pat.valuePtr()) != Status::kOk) return 0.0;
    for (sunindextype c = 0; c < pat.outerSize(); ++c)
      for (SparseJacobian::InnerIterator it(pat, c); it; ++it) m[it.row()] += std::abs(it.value() * du[c]);
  } else {
    // A double u: its representation floor, Σ_j |J_ij u_j|.
    if (system_.jacobian(u.data(), pat.valuePtr()) != Status::kOk) return 0.0;
    for (sunindextype c = 0; c < pat.outerSize(); ++c)
      for (SparseJacobian::InnerIterator it(pat, c); it; ++it) m[it.row()] += std::abs(it.value() * u[c]);
  }
  return 64.0 * std::numeric_limits<double>::epsilon() * m.cwiseProduct(f_scale).maxCoeff();
}

bool StaticSolver::refine(const Eigen::VectorXd& u, const Eigen::VectorXd& f_scale, const NewtonOptions& opt,
                          Eigen::VectorXd* du, NewtonReport* rep) {
  const Eigen::Index n = u.size();
  du->setZero(n);
  Eigen::VectorXd r(n), m(n);
  Status s = Status::kOk;
  if (!system_.split_residual(u.data(), du->data(), r.data(), m.data(), &s)) return false;
  if (s != Status::kOk) return true;
  double norm = r.cwiseProduct(f_scale).cwiseAbs().maxCoeff();
  // The tangent at u, factorised once (the correction is of the size of u's rounding).
  std::function<bool(Eigen::VectorXd&)> solve_in_place;
  Eigen::PartialPivLU<Eigen::MatrixXd> dense_lu;
  if (backend_ == Backend::kKinsolKlu) {
    Kinsol& k = *kin_;
    std::copy(u.data(), u.data() + n, N_VGetArrayPointer(k.u.get()));
    if (Kinsol::jacobian_cb(k.u.get(), nullptr, k.J.get(), &k, nullptr, nullptr) != 0) return true;
    if (SUNLinSolSetup(k.ls.get(), k.J.get()) != SUNLS_SUCCESS) return true;
    ++rep->factorizations;
    solve_in_place = [&k, n](Eigen::VectorXd& b) {
      std::copy(b.data(), b.data() + n, N_VGetArrayPointer(k.b.get()));
      if (SUNLinSolSolve(k.ls.get(), k.J.get(), k.x.get(), k.b.get(), 0.0) != SUNLS_SUCCESS) return false;
      std::copy(N_VGetArrayPointer(k.x.get()), N_VGetArrayPointer(k.x.get()) + n, b.data());
      return b.allFinite();
    };
  } else {
    SparseJacobian& pat = system_.jacobian_pattern();
    if (system_.jacobian(u.data(), pat.valuePtr()) != Status::kOk) return true;
    dense_lu.compute(Eigen::MatrixXd(pat));
    ++rep->factorizations;
    solve_in_place = [&dense_lu](Eigen::VectorXd& b) {
      b = dense_lu.solve(b).eval();
      return b.allFinite();
    };
  }
  Eigen::VectorXd du_trial(n), step(n), r_trial(n);
  for (int it = 0; it < 10 && norm > opt.residual_tolerance; ++it) {
    step = -r;
    if (!solve_in_place(step)) break;
    du_trial = *du + step;
    if (!system_.split_residual(u.data(), du_trial.data(), r_trial.data(), m.data(), &s) || s != Status::kOk) break;
    ++rep->residual_evals;
    const double norm_trial = r_trial.cwiseProduct(f_scale).cwiseAbs().maxCoeff();
    if (!(norm_trial <= 0.5 * norm)) break;  // no longer contracting: at the state's floor
    *du = du_trial, r = r_trial, norm = norm_trial;
    ++rep->refinements;
  }
  rep->residual_final = norm;
  return true;
}

int StaticSolver::count_negative_pivots(const Eigen::VectorXd& u) {
  SparseJacobian& pat = system_.jacobian_pattern();
  if (system_.jacobian(u.data(), pat.valuePtr()) != Status::kOk) return -1;
  const Eigen::Index n = pat.rows();
  // Constraint rows (prescribed DOFs): the only nonzero value of the row is its diagonal.
  std::vector<int> offdiag(static_cast<std::size_t>(n), 0);
  double big = 0.0;
  for (Eigen::Index c = 0; c < pat.outerSize(); ++c)
    for (SparseJacobian::InnerIterator it(pat, c); it; ++it) {
      big = std::max(big, std::abs(it.value()));
      if (it.row() != c && it.value() != 0.0) ++offdiag[static_cast<std::size_t>(it.row())];
    }
  std::vector<Eigen::Index> map(static_cast<std::size_t>(n), -1);
  Eigen::Index nf = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    if (offdiag[static_cast<std::size_t>(i)] > 0) map[static_cast<std::size_t>(i)] = nf++;
  if (nf == 0) return 0;
  using Sp = Eigen::SparseMatrix<double>;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<std::size_t>(pat.nonZeros()));
  for (Eigen::Index c = 0; c < pat.outerSize(); ++c)
    for (SparseJacobian::InnerIterator it(pat, c); it; ++it) {
      const Eigen::Index a = map[static_cast<std::size_t>(it.row())], b = map[static_cast<std::size_t>(c)];
      if (a >= 0 && b >= 0) trip.emplace_back(a, b, it.value());
    }
  Sp k(nf, nf);
  k.setFromTriplets(trip.begin(), trip.end());
  const Sp asym = k - Sp(k.transpose());
  for (Eigen::Index c = 0; c < asym.outerSize(); ++c)
    for (Sp::InnerIterator it(asym, c); it; ++it)
      if (std::abs(it.value()) > 1e-10 * big) return -1;  // not symmetric
  Eigen::SimplicialLDLT<Sp> ldlt(k);
  if (ldlt.info() != Eigen::Success) return -1;
  const Eigen::VectorXd d = ldlt.vectorD();
  if (!d.allFinite() || (d.array() == 0.0).any()) return -1;  // singular: at the bifurcation
  return static_cast<int>((d.array() < 0.0).count());
}

void StaticSolver::accept(Eigen::VectorXd& u, const Eigen::VectorXd& f_scale,
                          const NewtonOptions& opt, NewtonReport* rep) {
  // A Newton iterate stalled above the tolerance is at the representation floor of double u:
  // refine the state u + du below it (systems with split_residual).
  Eigen::VectorXd du = Eigen::VectorXd::Zero(u.size());
  if (rep->residual_final > opt.residual_tolerance) refine(u, f_scale, opt, &du, rep);
  rep->roundoff_floor = roundoff_floor(u, du, f_scale);
  if (rep->residual_final <= opt.residual_tolerance) {
    rep->converged = true;
  } else {
    rep->converged = rep->residual_final <= rep->roundoff_floor &&
                     rep->residual_final <= opt.max_floor_residual;
    rep->at_floor = rep->converged;
    std::ostringstream os;
    os << (rep->converged ? "accepted at the round-off floor " : "stalled above tolerance (")
       << rep->roundoff_floor << (rep->converged ? "" : " round-off floor") << " with scaled residual "
       << rep->residual_final << " > residual_tolerance " << opt.residual_tolerance;
    if (!rep->converged && rep->residual_final > opt.max_floor_residual)
      os << "; a residual above " << opt.max_floor_residual
         << ": the system is too ill-conditioned for double precision (fewer elements?)";
    if (!rep->converged) os << "): " << rep->flag_name;
    rep->message = os.str();
  }
  u += du;  // the state rounded to double
  if (rep->converged && opt.check_stability) rep->negative_pivots = count_negative_pivots(u);
  rep->status = rep->converged ? Status::kOk : Status::kRecoverable;
  Eigen::VectorXd r(u.size());
  system_.residual(u.data(), r.data());  // leave the system's last trial at u
}

NewtonReport StaticSolver::solve_kinsol(Eigen::VectorXd& u, const Eigen::VectorXd& u_scale,
                                        const Eigen::VectorXd& f_scale,
                                        const NewtonOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  NewtonReport rep;
  Kinsol& k = *kin_;
  const int n = system_.size();
  Eigen::VectorXd r;
  rep.status = scaled_residual_norm(u, f_scale, &rep.residual_initial, &r);
  if (rep.status != Status::kOk) {
    rep.flag_name = "INITIAL_RESIDUAL_FAILED";
    rep.message = "residual not evaluable at the initial guess";
    rep.wall_s = seconds_since(t0);
    return rep;
  }
  void* mem = k.mem.get();
  std::copy(u.data(), u.data() + n, N_VGetArrayPointer(k.u.get()));
  std::copy(u_scale.data(), u_scale.data() + n, N_VGetArrayPointer(k.u_scale.get()));
  std::copy(f_scale.data(), f_scale.data() + n, N_VGetArrayPointer(k.f_scale.get()));
  KINSetFuncNormTol(mem, opt.residual_tolerance);
  KINSetScaledStepTol(mem, opt.step_tolerance);
  KINSetNumMaxIters(mem, opt.max_iterations);
  // From u = 0 the default cap is 1000 ||D_u u0|| floored at 1: always set it (STYLE §4).
  KINSetMaxNewtonStep(mem, opt.max_newton_step > 0.0 ? opt.max_newton_step
                                                     : 1e3 * std::sqrt(static_cast<double>(n)));
  k.last_error.clear();
  k.fatal_hits = 0;
  rep.flag = KINSol(mem, k.u.get(), opt.line_search ? KIN_LINESEARCH : KIN_NONE,
                    k.u_scale.get(), k.f_scale.get());
  char* name = KINGetReturnFlagName(rep.flag);
  rep.flag_name = name ? name : "?";
  free(name);
  long v = 0;
  KINGetNumNonlinSolvIters(mem, &v), rep.iterations = v;
  KINGetNumFuncEvals(mem, &v), rep.residual_evals = v;
  KINGetNumJacEvals(mem, &v), rep.jacobian_evals = v;
  KINGetNumBacktrackOps(mem, &v), rep.backtracks = v;
  rep.factorizations = rep.jacobian_evals;  // KINSetMaxSetupCalls(1): one setup per Jacobian
  std::copy(N_VGetArrayPointer(k.u.get()), N_VGetArrayPointer(k.u.get()) + n, u.data());
  rep.message = k.last_error;

  // Re-evaluate at the returned point: the springs' last trial is then u (needed by commit),
  // and KIN_STEP_LT_STPTOL is accepted only if the residual really is small.
  const Status s = scaled_residual_norm(u, f_scale, &rep.residual_final, &r);
  // A line search that cannot improve on an iterate at the round-off floor is converged too.
  const bool stalled = rep.flag == KIN_STEP_LT_STPTOL || rep.flag == KIN_LINESEARCH_NONCONV;
  if ((rep.flag < 0 && !stalled) || s != Status::kOk) {
    rep.converged = false;
    rep.status = (s == Status::kFatal || k.fatal_hits > 0) ? Status::kFatal : Status::kRecoverable;
    if (rep.message.empty()) rep.message = rep.flag_name;
  } else {
    accept(u, f_scale, opt, &rep);
  }
  rep.wall_s = seconds_since(t0);
  return rep;
}

NewtonReport StaticSolver::solve_dense(Eigen::VectorXd& u, const Eigen::VectorXd& u_scale,
                                       const Eigen::VectorXd& f_scale, const NewtonOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  NewtonReport rep;
  rep.flag_name = "DENSE_LU";
  const int n = system_.size();
  Eigen::VectorXd r, r_trial, du, u_trial;
  double fnorm = 0.0;
  rep.status = scaled_residual_norm(u, f_scale, &fnorm, &r);
  ++rep.residual_evals;
  rep.residual_initial = fnorm;
  const double max_step =
      opt.max_newton_step > 0.0 ? opt.max_newton_step : 1e3 * std::sqrt(static_cast<double>(n));
  Eigen::MatrixXd J(n, n);
  SparseJacobian& pat = system_.jacobian_pattern();
  while (rep.status == Status::kOk && fnorm > opt.residual_tolerance &&
         rep.iterations < opt.max_iterations) {
    if (system_.jacobian(u.data(), pat.valuePtr()) != Status::kOk) {
      rep.status = Status::kRecoverable;
      break;
    }
    ++rep.jacobian_evals;
    J = Eigen::MatrixXd(pat);
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(J);
    ++rep.factorizations;
    du = -lu.solve(r);
    const double step_norm = du.cwiseProduct(u_scale).norm();
    if (step_norm > max_step) du *= max_step / step_norm;
    // Armijo backtracking on 0.5 |D_f R|^2 (the rule KIN_LINESEARCH uses, alpha = 1e-4).
    const double f0 = 0.5 * r.cwiseProduct(f_scale).squaredNorm();
    double lambda = 1.0;
    bool accepted = false;
    for (int bt = 0; bt <= 20; ++bt) {
      u_trial = u + lambda * du;
      double fn_trial = 0.0;
      const Status s = scaled_residual_norm(u_trial, f_scale, &fn_trial, &r_trial);
      ++rep.residual_evals;
      const double f1 = s == Status::kOk ? 0.5 * r_trial.cwiseProduct(f_scale).squaredNorm()
                                         : std::numeric_limits<double>::infinity();
      if (s == Status::kFatal) {
        rep.status = Status::kFatal;
        break;
      }
      if (!opt.line_search || f1 <= (1.0 - 2e-4 * lambda) * f0) {
        accepted = s == Status::kOk;
        break;
      }
      lambda *= 0.5;
      ++rep.backtracks;
    }
    ++rep.iterations;
    if (!accepted) {
      if (rep.status == Status::kOk) rep.status = Status::kRecoverable;
      rep.message = "line search failed";
      break;
    }
    const double scaled_step = (lambda * du).cwiseProduct(u_scale).cwiseAbs().maxCoeff();
    u = u_trial;
    r = r_trial;
    fnorm = r.cwiseProduct(f_scale).cwiseAbs().maxCoeff();
    if (scaled_step < opt.step_tolerance && fnorm > opt.residual_tolerance) {
      rep.message = "step below tolerance";
      break;
    }
  }
  rep.residual_final = fnorm;
  if (rep.status == Status::kOk && (fnorm <= opt.residual_tolerance || rep.message == "step below tolerance")) {
    accept(u, f_scale, opt, &rep);
  } else if (rep.status == Status::kOk) {
    rep.status = Status::kRecoverable;
    rep.message = "maximum iterations";
  }
  rep.flag = rep.converged ? 0 : -1;
  // Leave the system's last trial at the returned u.
  if (rep.status != Status::kFatal) system_.residual(u.data(), r.data());
  rep.wall_s = seconds_since(t0);
  return rep;
}

}  // namespace dembeam::beam
