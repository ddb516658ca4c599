// The hybrid's near-surface block (coupling/cells/surface_block.hpp) on the small case
// cases/hybrid_small/surface_block.toml (≈ 1.3·10³ grains, D = 0.1 m, 0.3 m deep, 3 segments):
// the reaction is measured from rest, the bins' reaction is the pile's and the far walls carry
// it, the moves do not depend on the threads or a checkpoint, and the hybrid run of the case
// reads its shallow curves from the block.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <unistd.h>

#include "coupling/cells/surface_block.hpp"
#include "coupling/jobs/hybrid_job.hpp"
#include "coupling/schema/case_loader.hpp"
#include "tests/support/scratch.hpp"

using namespace dembeam;
using namespace dembeam::coupling;

namespace {

const std::filesystem::path kCase = std::filesystem::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_small" / "surface_block.toml";

const CaseSpec& the_case() {
  static const CaseSpec spec = [] {
    CaseLoad l = load_case_file(kCase);
    INFO(l.report.str());
    REQUIRE(l.spec);
    return *l.spec;
  }();
  return spec;
}

struct Built {
  std::shared_ptr<SurfaceBlock> block;
  std::string rest;  ///< its checkpoint at rest
};

const Built& built() {
  static const Built b = [] {
    Built x;
    x.block = SurfaceBlock::build(the_case().hybrid.surface_block);
    x.rest = x.block->checkpoint();
    return x;
  }();
  return b;
}

/// Σ over the grains of their net force along x, and the x-force of the grains on the walls.
void balance(const dem::Engine& e, double* net, double* walls) {
  *net = 0.0, *walls = 0.0;
  const dem::ParticleStore& p = e.particles();
  for (Eigen::Index i = 0; i < p.size(); ++i) *net += p.f(0, i);
  for (const dem::PlaneWall& w : e.planes()) *walls += w.force[0];
}

}  // namespace

TEST_CASE("surface block: zero p at rest in every bin, the bins' reaction is the pile's and the walls carry it",
          "[coupling][full3d][surface_block]") {
  const SurfaceBlockSpec& spec = the_case().hybrid.surface_block;
  REQUIRE(spec.active());
  SurfaceBlock& b = *built().block;
  b.restore(built().rest);
  REQUIRE(b.bins() == spec.body.segments - 1);
  // bins from the top down, at the segment centres, the lowest segment (the toe) not used
  const double h = spec.depth_m / spec.body.segments;
  for (int k = 0; k < b.bins(); ++k) CHECK(std::fabs(b.bin_depth_m(k) - (k + 0.5) * h) <= 1e-12);
  // at rest: the evaluation at zero offset is the at-rest procedure, so p = 0 exactly
  REQUIRE(b.visited_y_m().size() == 1);
  for (double p : b.visited_p_N_m().front()) CHECK(p == 0.0);
  const dem::Engine& e = b.executor().body().engine();
  const dem::SegmentedPile& pile = b.executor().body().pile();
  // the block's settled ground is the pile's ground level (depth 0 of the bins), within half a
  // d_max + 3 standard errors of the measurement (test_soil_body: the same fill and levelling)
  {
    const dem::SoilBodyReport& r = b.report();
    const dem::SoilBodySpec& s = b.executor().body().spec();
    const double dmax = s.gravel.d_max * s.grain_multiplier;
    INFO("block ground " << r.ground_z_m << " m (SE " << r.ground_standard_error_m << "), pile's ground " << s.height_m());
    CHECK(std::fabs(r.ground_z_m - s.height_m()) <= 0.5 * dmax + 3.0 * r.ground_standard_error_m);
  }
  double net0, walls0;
  balance(e, &net0, &walls0);
  const double pile0 = pile.total_force(e)[0];
  // pushed to 0.02 D
  const double y = 0.02 * b.diameter_m();
  const CellResponse r = b.move_to(0, y, 1);
  INFO(r.message);
  REQUIRE(r.ok());
  const FullDemPileExecutor& ex = b.executor();
  const int n = ex.cells();
  double reaction = 0.0, scale = 0.0;  // Σ_k p_k h_k of the full pile (the half body doubled)
  for (int k = 0; k < n; ++k) {
    reaction += ex.p_per_length_N_m(k) * ex.height_m(k);
    scale += std::fabs(ex.p_per_length_N_m(k) * ex.height_m(k));
  }
  // the bins' records are their segments' p (bin j = segment n − 1 − j)
  for (int j = 0; j < b.bins(); ++j) CHECK(b.visited_p_N_m().back()[static_cast<std::size_t>(j)] == ex.p_per_length_N_m(n - 1 - j));
  CHECK(r.p_N_m == ex.p_per_length_N_m(n - 1));
  CHECK(reaction > 0.0);  // the soil resists the push
  // the binned forces sum to the pile's: Σ p_k h_k / 2 = −Δ(total force on the pile)
  const double pile1 = pile.total_force(e)[0];
  CHECK(std::fabs(0.5 * reaction + (pile1 - pile0)) <= 1e-12 * scale);
  // Newton's third law across the walls: Δ(pile) + Δ(walls) + Δ(net on the grains) = 0 to round-off,
  // and after the relaxation the reaction is carried by the far walls, not by unbalanced grains
  double net1, walls1;
  balance(e, &net1, &walls1);
  double abs_sum = 0.0;
  for (const dem::PlaneWall& w : e.planes()) abs_sum += std::fabs(w.force[0]);
  abs_sum += std::fabs(pile1) + std::fabs(pile0);
  CHECK(std::fabs((pile1 - pile0) + (walls1 - walls0) + (net1 - net0)) <= 1e-9 * abs_sum);
  CHECK(std::fabs(net1 - net0) <= 0.1 * std::fabs(pile1 - pile0));
  std::cout << "surface block: " << b.report().grains << " grains; at y = 0.02 D the bins' p";
  for (double p : b.visited_p_N_m().back()) std::cout << " " << p;
  std::cout << " N/m; reaction " << 0.5 * reaction << " N (half body), walls " << walls1 - walls0 << " N\n";
}

TEST_CASE("surface block: bit-identical on 1 and 2 threads and across a checkpoint, forwards only",
          "[coupling][full3d][surface_block]") {
  SurfaceBlock& b = *built().block;
  const double D = b.diameter_m();
  const std::vector<double> ys = {0.004 * D, 0.01 * D};
  std::vector<std::vector<double>> runs[2];
  for (int threads : {1, 2}) {
    b.restore(built().rest);
    for (double y : ys) {
      const CellResponse r = b.move_to(1, y, threads);
      REQUIRE(r.ok());
    }
    runs[threads - 1] = b.visited_p_N_m();
  }
  CHECK(runs[0] == runs[1]);
  // a bin reads a visited offset from the record; an offset behind the block not visited is refused
  SurfaceBlockBin bin(built().block, 0, 1.0);
  CHECK(bin.move_to(ys[0]).p_N_m == runs[0][1][0]);
  const CellResponse back = bin.move_to(0.5 * ys[0]);
  CHECK(back.status == Status::kRecoverable);
  // restoring a bin's checkpoint restores the block: the next move continues bit for bit
  const std::string cp = bin.checkpoint();
  REQUIRE(b.move_to(0, 0.02 * D, 1).ok());
  const std::vector<double> next = b.visited_p_N_m().back();
  bin.restore(cp);
  CHECK(b.visited_y_m().size() == ys.size() + 1);
  REQUIRE(b.move_to(0, 0.02 * D, 2).ok());
  CHECK(b.visited_p_N_m().back() == next);
}

TEST_CASE("hybrid with a surface block: the shallow curves are the block's, the deeper the slice cells'",
          "[coupling][full3d][surface_block][hybrid]") {
  const CaseSpec& cs = the_case();
  const std::filesystem::path dir =
      dembeam::test::scratch_path("surface_block");
  std::filesystem::remove_all(dir);
  RunOptions ro;
  ro.quiet = true, ro.plots = false, ro.critical_length = false;
  Json summary;
  HybridSpec h = cs.hybrid;
  h.analysis = cs.analysis;  // as `dembeam run` does
  REQUIRE(run_hybrid_job(h, OutputDir(dir), ro, &summary) == 0);
  // cell_curves.csv: cell, z_m, step, y_m, p_N_m, p_fitted_N_m
  std::ifstream f(dir / "cell_curves.csv");
  std::string line;
  std::getline(f, line);
  std::map<int, std::vector<std::pair<double, double>>> curves;
  std::map<int, double> depth;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string c, z, st, y, p;
    std::getline(ss, c, ','), std::getline(ss, z, ','), std::getline(ss, st, ','), std::getline(ss, y, ','),
        std::getline(ss, p, ',');
    curves[std::stoi(c)].push_back({std::stod(y), std::stod(p)});
    depth[std::stoi(c)] = std::stod(z);
  }
  const SurfaceBlockSpec& sb = cs.hybrid.surface_block;
  const std::vector<double> bins = sb.bin_depths_m();
  REQUIRE(curves.size() == bins.size() + cs.hybrid.cell_depths_m.size());
  for (std::size_t k = 0; k < bins.size(); ++k) CHECK(std::fabs(depth[static_cast<int>(k)] - bins[k]) <= 1e-12);
  CHECK(depth[static_cast<int>(bins.size())] == cs.hybrid.cell_depths_m.front());
  // the block pushed on its own to the same offsets gives the run's shallow curves bit for bit
  // (a slice cell at those depths would not)
  SurfaceBlock& b = *built().block;
  b.restore(built().rest);
  const auto& c0 = curves[0];
  REQUIRE(c0.size() >= 3);
  for (std::size_t i = 1; i < c0.size(); ++i) {
    REQUIRE(b.move_to(0, c0[i].first, 1).ok());
    for (std::size_t k = 0; k < bins.size(); ++k) {
      const auto& ck = curves[static_cast<int>(k)];
      if (i < ck.size()) CHECK(ck[i].second == b.visited_p_N_m().back()[k]);
    }
  }
  std::filesystem::remove_all(dir);
}
