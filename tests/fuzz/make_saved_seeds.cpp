// Seed corpora of the saved-format fuzz targets, made by the CURRENT build (no committed binary
// goes stale when a format changes): real saved objects of tiny cases, each sealed in its
// core/blob frame under tests/fuzz/saved_formats.hpp's case hash. Usage: make_saved_seeds DIR
// writes DIR/<target>/… for packing, triaxial_result, py_cell_state, curve_set, scheme_b,
// full_dem_checkpoint, cache_entry and resume_semantic. scripts/fuzz.sh runs it.
//   packing, py_cell_state, cache_entry: a small pile-segment cell (PileSegmentCell::small_spec)
//     packed, consolidated at 2 m and pushed twice through a cell cache in a temporary folder
//     (its packing, consolidated and curve entries); the py-cell state after each push
//   curve_set: the tiny Scheme A case's set before and after its run
//   scheme_b, full_dem_checkpoint: the tiny Scheme B cycle's checkpoint after steps 1, 3, 6
//     (the full-DEM one wraps it with 8-bin surfaces)
//   triaxial_result: a result with 0 and 3 rows
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "core/cache_store.hpp"
#include "coupling/cells/cell_cache.hpp"
#include "coupling/jobs/cell_job_blobs.hpp"
#include "coupling/jobs/full_dem_job.hpp"
#include "dem/cells/pile_segment_cell.hpp"
#include "tests/fuzz/saved_formats.hpp"

using namespace dembeam;
namespace fs = std::filesystem;

namespace {

void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream f(dir / name, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) {
    std::cerr << "make_saved_seeds: cannot write " << (dir / name) << "\n";
    std::exit(1);
  }
  std::cout << (dir / name).string() << " " << bytes.size() << " bytes\n";
}

std::string sealed(blob::Kind k, const std::string& payload) { return blob::seal(fuzz::expect(k), payload); }

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_saved_seeds DIR\n";
    return 2;
  }
  const fs::path dir = argv[1];
  // Scheme A
  {
    const auto spec = fuzz::tiny_scheme_a_spec();
    auto set = fuzz::tiny_curve_set();
    put(dir / "curve_set", "initial.bin", sealed(blob::Kind::kCurveSet, set->save()));
    const coupling::SchemeAResult a = coupling::run_scheme_a(spec, set);
    if (!a.analysis.complete) return 1;
    put(dir / "curve_set", "after_run.bin", sealed(blob::Kind::kCurveSet, set->save(a.progress)));
    put(dir / "resume_semantic", "curve_set.bin", sealed(blob::Kind::kCurveSet, set->save(a.progress)));
  }
  // Scheme B and the full-DEM wrapper
  {
    std::vector<std::string> saves;
    const coupling::SchemeBResult b = fuzz::tiny_scheme_b("", &saves);
    if (!b.complete || saves.size() != 6) return 1;
    for (int k : {1, 3, 6}) {
      const std::string& s = saves[k - 1];
      put(dir / "scheme_b", "after_step_" + std::to_string(k) + ".bin", sealed(blob::Kind::kSchemeBState, s));
      std::vector<std::vector<double>> surf;
      for (int i = 0; i <= k; ++i) surf.push_back(std::vector<double>(8, 0.001 * i));
      put(dir / "full_dem_checkpoint", "after_step_" + std::to_string(k) + ".bin",
          sealed(blob::Kind::kFullDemCheckpoint, coupling::full_dem_checkpoint_pack(surf, s)));
    }
    put(dir / "resume_semantic", "scheme_b_step_3.bin", sealed(blob::Kind::kSchemeBState, saves[2]));
  }
  // triaxial results
  {
    dem::TriaxialResult r;
    r.confining_Pa = 50e3, r.kn_N_m = 1e5, r.friction = 0.5, r.porosity_consolidated = 0.4;
    r.consolidated = true, r.particles = 400, r.steps = 1000;
    put(dir / "triaxial_result", "no_rows.bin", sealed(blob::Kind::kTriaxialResult, coupling::triaxial_result_to_blob(r)));
    for (int i = 1; i <= 3; ++i) {
      dem::TriaxialRow x;
      x.axial_strain = 0.01 * i, x.deviator_Pa = 1e4 * i, x.sigma3_Pa = 50e3, x.sigma1_Pa = 50e3 + 1e4 * i;
      r.rows.push_back(x);
    }
    put(dir / "triaxial_result", "three_rows.bin", sealed(blob::Kind::kTriaxialResult, coupling::triaxial_result_to_blob(r)));
  }
  // a small DEM cell through a cell cache in a temporary folder
  {
    const fs::path tmp = fs::temp_directory_path() / ("dembeam_saved_seeds_" + std::to_string(::getpid()));
    fs::remove_all(tmp);
    auto store = std::make_shared<const cache::Store>(tmp);
    auto cc = std::make_shared<const coupling::CellCache>(store);
    dem::PileCellSpec s = dem::PileSegmentCell::small_spec("126");
    s.depth_m = 2.0;
    dem::PushControl push;
    const double every = 0.002;
    coupling::CachedCell cell(cc, s, 7, push, coupling::py_cell_family(every), coupling::lazy_packing(cc, s, 7));
    (void)cell.start();
    std::vector<coupling::CurveRow> rows;
    for (int k = 1; k <= 2; ++k) {
      dem::StepReport fault;
      const coupling::CellPoint p = cell.advance(k * every, &fault);
      if (!fault.ok()) return 1;
      rows.push_back({p.y_m, p.p_N_m, p.p_mean_N_m, p.inertial_number, p.ufr, 0.0, double(p.steps), p.wall_s});
      put(dir / "py_cell_state", "after_sample_" + std::to_string(k) + ".bin",
          sealed(blob::Kind::kPyCellCurve, coupling::py_cell_state_to_blob(cell.cell().checkpoint(), rows, 1.0 * k)));
    }
    cell.publish();
    const auto pk = coupling::cached_packing(*cc, s, 7);
    put(dir / "packing", "small_126.bin", sealed(blob::Kind::kPacking, dem::packing_to_blob(*pk)));
    int n = 0;
    for (const auto& e : fs::directory_iterator(tmp)) {
      if (e.path().extension() != ".entry") continue;
      std::ifstream f(e.path(), std::ios::binary);
      const std::string b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      put(dir / "cache_entry", e.path().filename().string(), b);
      ++n;
    }
    fs::remove_all(tmp);
    if (n != 3) {
      std::cerr << "make_saved_seeds: " << n << " cache entries, 3 expected\n";
      return 1;
    }
  }
  return 0;
}
