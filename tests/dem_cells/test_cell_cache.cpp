// The cell cache's keys (coupling/cells/cell_cache.hpp): every key of a resolved cell case is changed
// in turn and the three stage keys are compared with the unchanged ones. A key that changes the
// physics of a stage must move that stage's key; the ones that do not (names, outputs, the
// thread count — results are bit-identical for any count —, the push end, the post-processing
// windows) must leave it. A new loader key is covered by this test without being listed: it
// lands in "changes every stage" unless it is named below as something else.
#include <catch2/catch.hpp>

#include <toml++/toml.h>

#include <filesystem>
#include <functional>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include "coupling/cells/cell_cache.hpp"
#include "coupling/schema/cell_case_loader.hpp"

using namespace dembeam;
using namespace dembeam::coupling;
namespace fs = std::filesystem;

namespace {

struct Keys {
  std::string packing, consolidated, curve;
};

Keys keys_of(const CellCaseSpec& s) {
  dem::PileCellSpec c = s.cell;
  c.depth_m = s.depths_m.front();
  const std::string fam = py_cell_family(s.push.sample_every_m);
  return {cell_key_text(c, s.seed, CellStage::kPacking), cell_key_text(c, s.seed, CellStage::kConsolidated),
          cell_key_text(c, s.seed, CellStage::kCurve, &s.push.control, fam)};
}

/// Every leaf of `t` as (path, node).
void leaves(toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, toml::node*>>& out) {
  for (auto&& [k, v] : t) {
    const std::string p = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (auto* sub = v.as_table()) leaves(*sub, p, out);
    else out.push_back({p, &v});
  }
}

/// Candidate changes of a leaf (applied to a copy of the document by path).
std::vector<std::function<void(toml::node&)>> changes(const toml::node& n) {
  std::vector<std::function<void(toml::node&)>> out;
  if (n.is_floating_point()) {
    for (double f : {1.1, 0.9, 1.02}) out.push_back([f](toml::node& m) { *m.as_floating_point() = m.as_floating_point()->get() * f; });
    out.push_back([](toml::node& m) { *m.as_floating_point() = m.as_floating_point()->get() + 0.01; });
    out.push_back([](toml::node& m) { *m.as_floating_point() = 0.3; });  // for the -1 = "default" keys
  } else if (n.is_integer()) {
    out.push_back([](toml::node& m) { *m.as_integer() = m.as_integer()->get() + 1; });
    out.push_back([](toml::node& m) { *m.as_integer() = m.as_integer()->get() - 1; });
  } else if (n.is_boolean()) {
    out.push_back([](toml::node& m) { *m.as_boolean() = !m.as_boolean()->get(); });
  } else if (n.is_string()) {
    for (const char* alt : {"uniform_by_number", "uniform_by_volume", "constant_stiffness", "scaled_stiffness",
                            "calibrated_50kPa", "overburden", "constant_torque", "elastic_plastic", "equilibrium", "energy",
                            "eq3", "none", "532", "consolidated", "packed", "other text"})
      out.push_back([alt](toml::node& m) { *m.as_string() = std::string(alt); });
  } else if (n.is_array()) {
    for (double f : {1.1, 0.9})
      out.push_back([f](toml::node& m) {
        auto& a = *m.as_array();
        for (auto& e : a)
          if (e.is_floating_point()) *e.as_floating_point() = e.as_floating_point()->get() * f;
      });
  }
  return out;
}

toml::node* at(toml::table& t, const std::string& path) {
  toml::node* n = &t;
  std::size_t b = 0;
  while (n && b <= path.size()) {
    const std::size_t e = path.find('.', b);
    const std::string k = path.substr(b, e == std::string::npos ? std::string::npos : e - b);
    n = n->as_table() ? n->as_table()->get(k) : nullptr;
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return n;
}

}  // namespace

TEST_CASE("cell cache keys: each key of a resolved cell case moves exactly the stages whose physics it changes",
          "[cache]") {
  const fs::path file = fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_seed_126" / "cells.toml";
  const CellCaseLoad base = load_cell_case_file(file);
  REQUIRE(base.report.ok());
  const std::string text = resolved_cell_case_toml(*base.spec);
  const Keys k0 = keys_of(*base.spec);
  CHECK(k0.packing.find(cell_engine_version()) != std::string::npos);
  CHECK(k0.packing != k0.consolidated);
  CHECK(k0.consolidated != k0.curve);

  // gravel.size_correction: a py-cell maps its curve after the push; Scheme A's cells push to
  // other targets, which are in the family (cached_dem_cell_factory), not in the case text
  const std::set<std::string> no_stage = {"case.name", "case.question", "gravel.name", "gravel.size_correction",
                                          "numerics.threads", "output.plots", "output.vtk", "output.vtk_every",
                                          "push.y_max_m", "push.k_window_m", "push.pu_band_m",
                                          "push.checkpoint_every", "limits.max_memory_GB",
                                          "limits.max_grain_steps", "limits.max_output_rows"};
  const std::set<std::string> not_packing = {"cell.depths_m"};
  const std::set<std::string> curve_only = {"push.sample_every_m", "push.inertial_number_max", "push.velocity_m_s",
                                            "push.relax", "push.relax_ufr", "push.relax_max_steps"};
  const std::set<std::string> skip = {"case.kind"};  // another kind is another command

  toml::table doc = toml::parse(text);
  std::vector<std::pair<std::string, toml::node*>> all;
  leaves(doc, "", all);
  int tested = 0;
  for (const auto& [path, node] : all) {
    if (skip.count(path)) continue;
    INFO(path);
    bool loaded = false;
    for (const auto& change : changes(*node)) {
      toml::table t = toml::parse(text);
      toml::node* n = at(t, path);
      REQUIRE(n != nullptr);
      change(*n);
      std::ostringstream os;
      os << t;
      const CellCaseLoad l = load_cell_case_string(os.str(), "changed.toml");
      if (!l.report.ok()) continue;
      if (resolved_cell_case_toml(*l.spec) == text) continue;  // the change did not take
      loaded = true;
      const Keys k = keys_of(*l.spec);
      const bool none = no_stage.count(path) > 0, curve = curve_only.count(path) > 0, np = not_packing.count(path) > 0;
      CHECK((k.packing != k0.packing) == !(none || curve || np));
      CHECK((k.consolidated != k0.consolidated) == !(none || curve));
      CHECK((k.curve != k0.curve) == !none);
      break;
    }
    CHECK(loaded);  // a key no change can be made to: give it a change above
    tested += loaded;
  }
  CHECK(tested > 30);
}

TEST_CASE("cell cache keys: a packing for the consolidated porosity is one per depth, a packed one is shared",
          "[cache]") {
  const CellCaseLoad base =
      load_cell_case_file(fs::path(DEMBEAM_SOURCE_DIR) / "cases" / "hybrid_seed_126" / "cells.toml");
  REQUIRE(base.spec.has_value());
  dem::PileCellSpec c = base.spec->cell;
  REQUIRE(c.porosity_target.state == dem::PorosityTargetState::kPacked);
  auto packing_key = [&](double depth) {
    c.depth_m = depth;
    return cell_key_text(c, 1, CellStage::kPacking);
  };
  CHECK(packing_key(1.0) == packing_key(2.0));
  c.porosity_target.state = dem::PorosityTargetState::kConsolidated;
  CHECK(packing_key(1.0) != packing_key(2.0));
  CHECK(packing_key(2.0) == packing_key(2.0));
}

TEST_CASE("cell cache keys: the hybrid's grid family names the grid and the diameter", "[cache]") {
  CurveGrid g;
  const std::string a = grid_family(g, 0.25);
  CHECK(grid_family(g, 0.3) != a);
  g.growth = 1.3;
  CHECK(grid_family(g, 0.25) != a);
  CHECK(py_cell_family(1e-3) != py_cell_family(2e-3));
}

TEST_CASE("cell cache: a cell start whose packing missed its porosity target is noted once for the run to warn of",
          "[cache][packing]") {
  // 0.30 is below random close packing of the small cell's grains (test_pile_cell.cpp): the
  // porosity control keeps the closest packing and says NOT reached; every CachedCell start of
  // it is noted (once per depth and grain multiplier), a reached target is not
  auto cache = std::make_shared<const CellCache>();
  dem::PileCellSpec far = dem::PileSegmentCell::small_spec("126");
  far.porosity = 0.30;
  far.depth_m = 1.0;
  far.packing.control.max_trials = 3;  // the search reaches x = −1 within three compactions
  const PackingSource pk = lazy_packing(cache, far, 7);
  CachedCell a(cache, far, 7, dem::PushControl{}, "", pk);
  CHECK_FALSE(a.start().packing_target_reached);
  CachedCell again(cache, far, 7, dem::PushControl{}, "", pk);
  again.start();
  const auto missed = cache->missed_targets();
  REQUIRE(missed.size() == 1);
  CHECK(missed[0].depth_m == 1.0);
  CHECK(missed[0].grain_multiplier == far.grain_multiplier);
  CHECK(missed[0].message.find("NOT reached") != std::string::npos);
  CHECK(missed[0].message == a.start().packing_control_message);
  // the same grains at 0.43 (reached): nothing noted
  auto ok_cache = std::make_shared<const CellCache>();
  dem::PileCellSpec near = far;
  near.porosity = 0.43;
  near.packing.control.max_trials = dem::PorosityControl{}.max_trials;
  CachedCell b(ok_cache, near, 7, dem::PushControl{}, "", lazy_packing(ok_cache, near, 7));
  CHECK(b.start().packing_target_reached);
  CHECK(ok_cache->missed_targets().empty());
}
