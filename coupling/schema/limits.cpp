// Up-front limits: cost estimates from a validated spec, checked against [limits].
#include "coupling/schema/limits.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "beam/pile_mesh.hpp"
#include "core/table_writer.hpp"

namespace dembeam::coupling {
namespace {

std::string fmt(double v) { return format_double(v); }
/// A count or size to 3 significant digits.
std::string sig3(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

constexpr double kGB = 1e9;
/// Bytes per converged step and node of a pile analysis: the stored profile (6 doubles), the
/// spring history (3 doubles and a step), and the text of profiles.csv and py_visited.csv.
constexpr double kBytesPerRow = 256.0;

}  // namespace

LimitsSpec read_limits(TomlSection t) {
  LimitsSpec l;
  l.max_memory_GB = t.number_or("max_memory_GB", l.max_memory_GB, positive());
  l.max_grain_steps = t.number_or("max_grain_steps", l.max_grain_steps, positive());
  l.max_output_rows = t.number_or("max_output_rows", l.max_output_rows, positive());
  t.finish();
  return l;
}

toml::table limits_toml(const LimitsSpec& l) {
  return toml::table{{"max_memory_GB", l.max_memory_GB},
                     {"max_grain_steps", l.max_grain_steps},
                     {"max_output_rows", l.max_output_rows}};
}

double expected_grains(double d_min_m, double d_max_m, dem::SizeDistribution distribution,
                       double multiplier, double solid_volume_m3) {
  const double a = d_min_m * multiplier, b = d_max_m * multiplier;
  if (!(a > 0) || !(b >= a) || !(solid_volume_m3 > 0)) return 0.0;
  double mean_volume;  // E[π d³ / 6] of one drawn grain
  if (b - a < 1e-12 * b) {
    mean_volume = std::numbers::pi / 6.0 * a * a * a;
  } else if (distribution == dem::SizeDistribution::kUniformByNumber) {
    mean_volume = std::numbers::pi / 6.0 * (b * b * b * b - a * a * a * a) / (4.0 * (b - a));
  } else {
    // number density ∝ d⁻³ on [a, b]: E[d³] = (b − a) / ∫ d⁻³ = 2 (b − a) / (a⁻² − b⁻²)
    mean_volume = std::numbers::pi / 6.0 * 2.0 * (b - a) / (1.0 / (a * a) - 1.0 / (b * b));
  }
  return solid_volume_m3 / mean_volume;
}

double bytes_per_grain(bool rolling) {
  // per grain: ParticleStore x v w f t (15 doubles), r m 1/m 1/I c (5), id (8 B); the build's
  // positions (3 doubles); row, urow, wall-row starts (3 × 8 B), reach, fwd, cell index and
  // list (4 × 4 B); the packed kernel copy (12 doubles)
  const double grain = 20 * 8 + 8 + 3 * 8 + 3 * 8 + 4 * 4 + 12 * 8;
  // per pair: its two entries (j and slot, 4 B each, in the list and the build's copy), history
  // (3 doubles) and result (8 doubles) double-buffered across a rebuild, its two particles
  // (2 × 4 B), the rolling state (6 doubles, double-buffered) when μ_r > 0
  const double pair = 2 * (4 + 4 + 4 + 4) + 2 * (3 + 8) * 8 + 2 * 4 + (rolling ? 2 * 6 * 8 : 0);
  // preparation: the packing's placement (position, radius, hash-grid entry ≈ 64 B) and the
  // checkpoint buffer (positions, velocities, radii, history ≈ the store)
  const double preparation = 64 + 19 * 8;
  return grain + kPairsPerGrain * pair + preparation;
}

double estimated_cell_dt(const dem::PileCellSpec& cell) {
  const dem::GravelSpec& g = cell.gravel;
  const double d_min = g.d_min * cell.grain_multiplier;
  const double m_min = g.density * std::numbers::pi / 6.0 * d_min * d_min * d_min;
  const double kn = g.table_p.empty() ? 0.0 : g.stiffness_at(cell.mean_stress_Pa(), cell.grain_multiplier);
  return cell.dt_factor * dem::EngineSpec{}.dt_safety * std::sqrt(m_min / kn);
}

CostEstimate estimate_cells(const dem::PileCellSpec& cell, const std::vector<double>& depths,
                            double push_length_m, const dem::PushControl& push, std::size_t cells_alive) {
  CostEstimate e;
  const dem::Box box = cell.box();
  const double h = cell.height_m, r = 0.5 * cell.pile_diameter_m;
  const double soil = box.volume() - (cell.half_symmetry ? 0.5 : 1.0) * std::numbers::pi * r * r * h;
  const dem::GravelSpec& g = cell.gravel;
  const double n = expected_grains(g.d_min, g.d_max, cell.distribution, cell.grain_multiplier,
                                   (1.0 - cell.porosity) * soil);
  const std::size_t alive = std::max<std::size_t>(1, cells_alive);
  e.grains = n * static_cast<double>(alive);
  const double bpg = bytes_per_grain(g.rolling_friction > 0);
  e.bytes = e.grains * bpg;
  std::ostringstream gb;
  gb << sig3(n) << " grains a cell (" << sig3(box.hi[0] - box.lo[0]) << " x " << sig3(box.hi[1] - box.lo[1])
     << " x " << sig3(h) << " m less the pile, porosity " << sig3(cell.porosity) << ", d " << sig3(g.d_min * 1e3)
     << "-" << sig3(g.d_max * 1e3) << " mm x " << sig3(cell.grain_multiplier) << ")";
  if (alive > 1) gb << " x " << alive << " cells alive at once";
  gb << " x " << sig3(bpg) << " B a grain";
  e.grains_basis = gb.str();
  // push steps at each depth: length / (speed × dt), the speed of dem::PileSegmentCell's rule
  const double d_mean = 0.5 * (g.d_min + g.d_max) * cell.grain_multiplier;
  double steps = 0, steps_first = 0;
  for (std::size_t i = 0; i < depths.size(); ++i) {
    const dem::PileCellSpec c = cell.at_depth(depths[i]);
    const double p = c.mean_stress_Pa();
    const double dt = estimated_cell_dt(c);
    const double v = push.velocity_m_s > 0
                         ? push.velocity_m_s
                         : push.inertial_number_max * cell.pile_diameter_m * std::sqrt(p / g.density) / d_mean;
    double s = std::ceil(push_length_m / (v * dt));
    if (!std::isfinite(s)) s = 0.0;  // a cell at no stress (refused by the cell's own rules)
    if (i == 0) steps_first = s;
    steps += s;
  }
  e.grain_steps = n * steps;
  std::ostringstream sb;
  sb << sig3(steps) << " push steps over " << depths.size() << " cell(s) (" << sig3(steps_first) << " at "
     << sig3(depths.empty() ? 0.0 : depths.front()) << " m: " << sig3(push_length_m) << " m at "
     << (push.velocity_m_s > 0 ? "velocity_m_s" : "the inertial_number_max speed")
     << ", dt of seed Eq 2's kn) x " << sig3(n) << " grains";
  e.steps_basis = sb.str();
  return e;
}

CostEstimate estimate_triaxial(const dem::TriaxialSpec& t) {
  CostEstimate e;
  const dem::GravelSpec& g = t.gravel;
  const double v = t.size_m * t.size_m * t.size_m;
  e.grains = expected_grains(g.d_min, g.d_max, t.distribution, t.grain_multiplier, (1.0 - t.porosity) * v);
  const double bpg = bytes_per_grain(g.rolling_friction > 0);
  e.bytes = e.grains * bpg;
  e.grains_basis = sig3(e.grains) + " grains (a " + sig3(t.size_m) + " m cube, porosity " + sig3(t.porosity) +
                   ", d " + sig3(g.d_min * 1e3) + "-" + sig3(g.d_max * 1e3) + " mm x " + sig3(t.grain_multiplier) +
                   ") x " + sig3(bpg) + " B a grain";
  return e;
}

CostEstimate estimate_body(const dem::SoilBodySpec& b) {
  CostEstimate e;
  const dem::Box box = b.box();
  const double r = 0.5 * b.pile_diameter_m;
  const double soil = box.volume() - 0.5 * std::numbers::pi * r * r * b.embedded_m;  // half body
  const dem::GravelSpec& g = b.gravel;
  e.grains = expected_grains(g.d_min, g.d_max, b.distribution, b.grain_multiplier, (1.0 - b.porosity) * soil);
  const double bpg = bytes_per_grain(g.rolling_friction > 0);
  e.bytes = e.grains * bpg;
  e.grains_basis = sig3(e.grains) + " grains (a " + sig3(box.hi[0] - box.lo[0]) + " x " +
                   sig3(box.hi[1] - box.lo[1]) + " x " + sig3(box.hi[2] - box.lo[2]) +
                   " m half body less the pile, porosity " + sig3(b.porosity) + ", d " + sig3(g.d_min * 1e3) +
                   "-" + sig3(g.d_max * 1e3) + " mm x " + sig3(b.grain_multiplier) + ") x " + sig3(bpg) +
                   " B a grain";
  return e;
}

CostEstimate estimate_pile_output(const beam::PileAnalysisSpec& a) {
  CostEstimate e;
  const beam::LoadingSpec& L = a.loading;
  const double steps = static_cast<double>(L.control == beam::ControlKind::kForce ? L.head_shear_N.size()
                                                                                  : L.head_deflection_m.size());
  // nodes of the mesh: one per element end (the mesh adds one at the ground and at section ends)
  const double nodes = a.pile.sections.empty() ? 0.0 : beam::build_pile_mesh(a.pile).nodes();
  e.output_rows = steps * nodes;
  e.bytes = e.row_bytes = e.output_rows * kBytesPerRow;
  e.rows_basis = sig3(steps) + " load steps x " + sig3(nodes) + " nodes (profiles.csv), " + sig3(kBytesPerRow) +
                 " B a row held";
  return e;
}

void check_limits(TomlSection t, const LimitsSpec& l, const CostEstimate& e) {
  if (std::isfinite(l.max_memory_GB) && e.bytes > l.max_memory_GB * kGB) {
    std::string basis = e.grains > 0 ? e.grains_basis : "";
    if (e.row_bytes > 0) basis += (basis.empty() ? "" : "; ") + e.rows_basis;
    t.problem("max_memory_GB", fmt(l.max_memory_GB),
              "the case needs an estimated " + sig3(e.bytes / kGB) + " GB (" + basis +
                  "), above the budget: make it smaller, or raise [limits] max_memory_GB");
  }
  if (std::isfinite(l.max_grain_steps) && e.grain_steps > l.max_grain_steps)
    t.problem("max_grain_steps", sig3(l.max_grain_steps),
              "the case needs an estimated " + sig3(e.grain_steps) + " grain-steps (" + e.steps_basis +
                  "), above the budget: push slower cells less far, use fewer grains or a softer kn, or raise "
                  "[limits] max_grain_steps");
  if (std::isfinite(l.max_output_rows) && e.output_rows > l.max_output_rows)
    t.problem("max_output_rows", sig3(l.max_output_rows),
              "the case writes an estimated " + sig3(e.output_rows) + " rows (" + e.rows_basis +
                  "), above the budget: use fewer load steps or elements, or raise [limits] max_output_rows");
}

std::string stress_range_warning(const dem::GravelSpec& g, double depth_m, double sigma_v_Pa, double mean_Pa) {
  const double p_cal = g.table_p.empty() ? 0.0 : *std::max_element(g.table_p.begin(), g.table_p.end());
  std::string why;
  if (sigma_v_Pa >= kCrushingStressPa)
    why = "the vertical stress " + sig3(sigma_v_Pa) + " Pa is at least " + sig3(kCrushingStressPa) +
          " Pa, where gravel grains crush (not modelled)";
  if (p_cal > 0 && mean_Pa > kStressRangeFactor * p_cal)
    why += (why.empty() ? "" : "; ") + std::string("the mean stress ") + sig3(mean_Pa) + " Pa is more than " +
           sig3(kStressRangeFactor) + " x the largest calibrated stress of gravel " + g.name + " (" +
           sig3(p_cal) + " Pa): seed Eq 2's kn is extrapolated beyond a decade";
  if (why.empty()) return "";
  return "cell at " + sig3(depth_m) + " m: " + why + "; its results are outside the gravel's range";
}

std::vector<std::string> cell_stress_warnings(const dem::PileCellSpec& cell, const std::vector<double>& depths) {
  std::vector<std::string> out;
  for (double z : depths) {
    const dem::PileCellSpec c = cell.at_depth(z);
    std::string w = stress_range_warning(c.gravel, z, c.vertical_stress_Pa(), c.mean_stress_Pa());
    if (!w.empty()) out.push_back(std::move(w));
  }
  return out;
}

std::string segment_height_warning(const dem::PileCellSpec& cell) {
  const double d_mean = 0.5 * (cell.gravel.d_min + cell.gravel.d_max) * cell.grain_multiplier;
  if (!(d_mean > 0)) return "";
  const double grains = cell.height_m / d_mean;
  if (grains >= kMinSegmentGrains) return "";
  if (cell.wall_zone_m >= d_mean) return "";  // measured clear of the walls' loose layers
  return "the segment (height_m " + sig3(cell.height_m) + " m) is " + sig3(grains) +
         " mean grain diameters high (grains x " + sig3(cell.grain_multiplier) + ", d " + sig3(d_mean) +
         " m), fewer than " + sig3(kMinSegmentGrains) + ", and measured with wall_zone_m " + sig3(cell.wall_zone_m) +
         " m: K and p_u of so thin a slice are biased high by its denser interior (validation/coarse_graining, "
         "the segment height); make the segment at least " + sig3(kMinSegmentGrains * d_mean) +
         " m high, or set wall_zone_m to at least one mean grain diameter, " + sig3(d_mean) + " m";
}

std::vector<std::string> cell_warnings(const dem::PileCellSpec& cell, const std::vector<double>& depths) {
  std::vector<std::string> out = cell_stress_warnings(cell, depths);
  std::string h = segment_height_warning(cell);
  if (!h.empty()) out.push_back(std::move(h));
  return out;
}

std::vector<std::string> body_stress_warnings(const dem::SoilBodySpec& body) {
  const double sv = body.unit_weight() * body.embedded_m;
  std::string w = stress_range_warning(body.gravel, body.embedded_m, sv, (1.0 + 2.0 * body.k0) / 3.0 * sv);
  if (w.empty()) return {};
  return {"soil body at the pile toe: " + w.substr(w.find(": ") + 2)};
}

}  // namespace dembeam::coupling
