// Benchmark of the pile solver: a 0.61 m steel pipe, 21 m in API RP 2A sand, 200
// elements (3 Gauss stations each: 600 springs, 402 unknowns), 50 force-controlled load steps to
// 1 MN. Target: the whole 50-step analysis under 20 ms on the 2-core build machine.
//
//   BM_Analysis/kinsol_klu   full analysis, KINSOL + SUNLinSol_KLU (the production path)
//   BM_Analysis/dense_lu     same analysis, dense Eigen PartialPivLU Newton (in-run baseline)
//   BM_KluFactor/0           klu_l_analyze + klu_l_factor of the tangent (first setup of a
//                            KINSol call), StaticSolver's settings; /1 with KLU defaults
//   BM_KluRefactor           klu_l_refactor with the kept symbolic analysis and pivots
//   BM_DenseLu               Eigen PartialPivLU of the same tangent as a dense matrix
//   BM_Residual / BM_Jacobian  one assembly (600 spring evaluations each)
//   BM_AnalysisNoRecord      the KLU analysis without profiles / spring histories (solver only)
// Counters: newton_its (per analysis), us_per_newton_it (wall), cpu_us_per_newton_it and
// cpu_ms_per_analysis (thread CPU time: meaningful on a loaded machine).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <ctime>
#include <klu.h>

#include "beam/pile_analysis.hpp"
#include "beam/api_sand_pipe.hpp"
#include "beam/py/factory.hpp"

namespace {

using namespace dembeam::beam;

// the reference pipe: 200 elements, 50 steps of 20 kN to 1 MN
PileAnalysisSpec bench_pile() { return api_sand_pipe(200, 50, 2.0e4); }

void BM_Analysis(benchmark::State& state) {
  const PileAnalysisSpec spec = bench_pile();
  const SpringFactory factory = [&spec](double z, double d) { return py::make_spring(spec.soil, z, d); };
  AnalysisOptions o;
  o.backend = state.range(0) == 0 ? StaticSolver::Backend::kKinsolKlu : StaticSolver::Backend::kDenseEigenLu;
  long its = 0, runs = 0;
  double seconds = 0.0, cpu_seconds = 0.0;
  const auto cpu_now = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  };
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    const PileAnalysisResult r = run_pile_analysis(spec, factory, o);
    cpu_seconds += cpu_now() - c0;
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!r.complete) state.SkipWithError(r.message.c_str());
    its += r.total_iterations;
    ++runs;
    benchmark::DoNotOptimize(r.steps.back().head_deflection_m);
  }
  state.SetLabel(state.range(0) == 0 ? "kinsol_klu" : "dense_lu");
  state.counters["newton_its"] = static_cast<double>(its) / runs;
  state.counters["us_per_newton_it"] = 1e6 * seconds / its;
  state.counters["cpu_us_per_newton_it"] = 1e6 * cpu_seconds / its;
  state.counters["cpu_ms_per_analysis"] = 1e3 * cpu_seconds / runs;
}
BENCHMARK(BM_Analysis)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_AnalysisNoRecord(benchmark::State& state) {
  const PileAnalysisSpec spec = bench_pile();
  const SpringFactory factory = [&spec](double z, double d) { return py::make_spring(spec.soil, z, d); };
  AnalysisOptions o;
  o.record_profiles = o.record_springs = false;
  for (auto _ : state) {
    const PileAnalysisResult r = run_pile_analysis(spec, factory, o);
    if (!r.complete) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.steps.back().head_deflection_m);
  }
}
BENCHMARK(BM_AnalysisNoRecord)->Unit(benchmark::kMillisecond);

/// The pile model loaded to 600 kN and solved, for the linear-algebra benchmarks.
struct Loaded {
  PileAnalysisSpec spec = bench_pile();
  PileModel model{spec.pile, spec.head, ControlKind::kForce, {},
                  [this](double z, double d) { return py::make_spring(spec.soil, z, d); }};
  Eigen::VectorXd u;
  Loaded() {
    StaticSolver solver(model);
    u = Eigen::VectorXd::Zero(model.dofs());
    Eigen::VectorXd us = Eigen::VectorXd::Constant(model.dofs(), 1.0), fs = Eigen::VectorXd::Constant(model.dofs(), 1e-5);
    NewtonOptions no;
    for (int k = 1; k <= 30; ++k) {
      model.set_load({2.0e4 * k, 0.0, 0.0, 0.0});
      solver.solve(u, us, fs, no);
      model.commit();
    }
    model.jacobian(u.data(), model.jacobian_pattern().valuePtr());
  }
};

/// KLU settings of StaticSolver (natural ordering, no BTF, small initial LU storage); with
/// `defaults` the KLU defaults (COLAMD, BTF, initmem 10) instead.
void klu_settings(klu_l_common* common, bool defaults) {
  klu_l_defaults(common);
  if (defaults) return;
  common->ordering = 2;
  common->btf = 0;
  common->initmem = common->initmem_amd = 1.5;
}

void BM_KluFactor(benchmark::State& state) {
  Loaded L;
  SparseJacobian& J = L.model.jacobian_pattern();
  klu_l_common common;
  klu_settings(&common, state.range(0) == 1);
  const auto n = J.rows();
  for (auto _ : state) {
    klu_l_symbolic* sym = klu_l_analyze(n, J.outerIndexPtr(), J.innerIndexPtr(), &common);
    klu_l_numeric* num = klu_l_factor(J.outerIndexPtr(), J.innerIndexPtr(), J.valuePtr(), sym, &common);
    benchmark::DoNotOptimize(num);
    klu_l_free_numeric(&num, &common);
    klu_l_free_symbolic(&sym, &common);
  }
  state.SetLabel(std::string(state.range(0) == 1 ? "KLU defaults (COLAMD+BTF)" : "natural, no BTF") +
                 " analyze+factor, n = " + std::to_string(n) + ", nnz = " + std::to_string(J.nonZeros()));
}
BENCHMARK(BM_KluFactor)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_KluRefactor(benchmark::State& state) {
  Loaded L;
  SparseJacobian& J = L.model.jacobian_pattern();
  klu_l_common common;
  klu_settings(&common, false);
  const auto n = J.rows();
  klu_l_symbolic* sym = klu_l_analyze(n, J.outerIndexPtr(), J.innerIndexPtr(), &common);
  klu_l_numeric* num = klu_l_factor(J.outerIndexPtr(), J.innerIndexPtr(), J.valuePtr(), sym, &common);
  for (auto _ : state) {
    klu_l_refactor(J.outerIndexPtr(), J.innerIndexPtr(), J.valuePtr(), sym, num, &common);
    benchmark::ClobberMemory();
  }
  klu_l_free_numeric(&num, &common);
  klu_l_free_symbolic(&sym, &common);
  state.SetLabel("refactor, n = " + std::to_string(n));
}
BENCHMARK(BM_KluRefactor)->Unit(benchmark::kMicrosecond);

void BM_DenseLu(benchmark::State& state) {
  Loaded L;
  const Eigen::MatrixXd J(L.model.jacobian_pattern());
  for (auto _ : state) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(J);
    benchmark::DoNotOptimize(lu.matrixLU().data());
  }
  state.SetLabel("Eigen PartialPivLU, n = " + std::to_string(J.rows()));
}
BENCHMARK(BM_DenseLu)->Unit(benchmark::kMicrosecond);

void BM_Residual(benchmark::State& state) {
  Loaded L;
  Eigen::VectorXd r(L.model.dofs()), u = L.u;
  for (auto _ : state) {
    u[0] = u[0] == L.u[0] ? std::nextafter(L.u[0], 1.0) : L.u[0];  // defeat the evaluation cache
    L.model.residual(u.data(), r.data());
    benchmark::DoNotOptimize(r.data());
  }
}
BENCHMARK(BM_Residual)->Unit(benchmark::kMicrosecond);

void BM_Jacobian(benchmark::State& state) {
  Loaded L;
  SparseJacobian& J = L.model.jacobian_pattern();
  Eigen::VectorXd u = L.u;
  for (auto _ : state) {
    u[0] = u[0] == L.u[0] ? std::nextafter(L.u[0], 1.0) : L.u[0];  // fresh spring evaluation
    L.model.jacobian(u.data(), J.valuePtr());
    benchmark::DoNotOptimize(J.valuePtr());
  }
}
BENCHMARK(BM_Jacobian)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
