// cell_profile: the pile-segment cell of a py-cell run folder in slabs of its height — porosity,
// the force of the grains on the pile and the Love–Weber stress of each slab (PileSegmentCell::
// z_profile), the diagnostic of the cell-height study (validation/coarse_graining/README.md).
//   build/tools/dem/cell_profile RUN BINS end           # the saved end state (depth_*/checkpoint.bin)
//   build/tools/dem/cell_profile RUN BINS push Y1,Y2..  # the run's packing consolidated again
//                                                       # (y = 0), then pushed to each Y [m]
//                                                       # ("-": the consolidated state only)
// RUN is the folder of `dembeam py-cell CASE -o RUN` (resolved_case.toml, packing.bin, the first
// depth). One CSV row per state and slab on stdout; the walls' stresses of the state repeated.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "coupling/jobs/cell_job_blobs.hpp"
#include "coupling/schema/cell_case_loader.hpp"
#include "dem/cells/pile_segment_cell.hpp"

namespace fs = std::filesystem;
using namespace dembeam;

namespace {

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  if (!in) throw UserError("cannot read " + f.string(), 2);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void print(const dem::PileSegmentCell& c, int bins, const std::string& state) {
  const dem::CellMonitors m = c.monitors();
  for (const dem::CellZSlab& s : c.z_profile(bins))
    std::printf("%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", state.c_str(), c.y_m(),
                m.height_m, s.z_lo_m, s.z_hi_m, s.porosity, s.p_raw_N_m, s.pile_contacts, s.sigma_xx_Pa, s.sigma_yy_Pa,
                s.sigma_zz_Pa, m.sigma_top_Pa, m.sigma_bottom_Pa, m.sigma_front_Pa, m.sigma_back_Pa, m.sigma_side_Pa);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4 || (std::string(argv[3]) == "push" && argc != 5)) {
    std::fprintf(stderr, "usage: cell_profile RUN BINS end | cell_profile RUN BINS push Y1,Y2,...\n");
    return 2;
  }
  try {
    const fs::path run = argv[1];
    const int bins = std::stoi(argv[2]);
    const std::string mode = argv[3];
    const std::string toml = slurp(run / "resolved_case.toml");
    const coupling::CellCaseLoad load = coupling::load_cell_case_string(toml, (run / "resolved_case.toml").string());
    if (!load.spec) throw UserError("case does not load: " + (run / "resolved_case.toml").string(), 2);
    const coupling::CellCaseSpec& spec = *load.spec;
    dem::PileCellSpec cs = spec.cell;
    cs.depth_m = spec.depths_m.front();
    const std::uint64_t hash = blob::case_hash({toml});
    std::printf("state,y_m,h_m,z_lo_m,z_hi_m,porosity,p_raw_N_m,pile_contacts,sigma_xx_Pa,sigma_yy_Pa,sigma_zz_Pa,"
                "sigma_top_Pa,sigma_bottom_Pa,sigma_front_Pa,sigma_back_Pa,sigma_side_Pa\n");
    if (mode == "end") {
      fs::path ck;
      for (const auto& d : fs::directory_iterator(run))
        if (d.is_directory() && fs::exists(d.path() / "checkpoint.bin")) ck = d.path() / "checkpoint.bin";
      if (ck.empty()) throw UserError("no depth_*/checkpoint.bin in " + run.string(), 2);
      std::string cell_blob;
      std::vector<coupling::CurveRow> rows;
      double wall = 0;
      coupling::py_cell_state_from_blob(blob::read_file(ck, {blob::Kind::kPyCellCurve, 2, hash}), &cell_blob, &rows,
                                        &wall);
      const dem::PileSegmentCell c = dem::PileSegmentCell::from_checkpoint(cs, cell_blob);
      print(c, bins, "end");
      return 0;
    }
    const dem::CellPacking pk = dem::packing_from_blob(blob::read_file(run / "packing.bin", {blob::Kind::kPacking, 1, hash}));
    dem::PileSegmentCell c = dem::PileSegmentCell::from_packing(cs, pk);
    print(c, bins, "push");
    std::stringstream ys(argv[4]);
    for (std::string y; std::getline(ys, y, ',');) {
      if (y == "-") continue;  // the consolidated state only
      const dem::PushReport r = c.push_to(std::stod(y), spec.push.control);
      if (!r.ok()) throw UserError("push: " + r.step.cause, 1);
      print(c, bins, "push");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cell_profile: %s\n", e.what());
    return 1;
  }
  return 0;
}
