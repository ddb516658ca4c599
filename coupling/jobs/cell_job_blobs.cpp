// Saved objects of the cell jobs (coupling/jobs/cell_job_blobs.hpp).
#include "coupling/jobs/cell_job_blobs.hpp"

#include <algorithm>
#include <cmath>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/table_writer.hpp"

namespace dembeam::coupling {

std::string triaxial_packing_to_blob(const dem::TriaxialPacking& p) {
  dem::CellPacking c;
  c.x = p.x; c.r = p.r; c.box = p.box; c.steps = p.steps; c.wall_s = p.wall_s;
  c.porosity = p.porosity; c.control = p.control;
  return dem::packing_to_blob(c);
}
dem::TriaxialPacking triaxial_packing_from_blob(const std::string& b) {
  dem::CellPacking c = dem::packing_from_blob(b);
  dem::TriaxialPacking p;
  p.x = c.x; p.r = c.r; p.box = c.box; p.steps = c.steps; p.wall_s = c.wall_s;
  p.porosity = c.porosity; p.control = c.control;
  return p;
}

std::string triaxial_result_to_blob(const dem::TriaxialResult& r) {
  dem::BlobWriter w;
  w.b = "DBTRIRES1";
  for (double v : {r.confining_Pa, r.kn_N_m, r.friction, r.porosity_consolidated, r.initial_modulus_Pa,
                   r.peak_deviator_Pa, r.peak_axial_strain, r.peak_friction_angle_deg, r.strain_rate_1_s,
                   r.wall_s})
    w.f64(v);
  w.i64(r.consolidated); w.i64(r.particles); w.i64(r.steps); w.i64(r.rows.size());
  for (const auto& x : r.rows)
    for (double v : {x.axial_strain, x.volumetric_strain, x.deviator_Pa, x.sigma1_Pa, x.sigma3_Pa, x.porosity,
                     x.ufr, x.inertial_number})
      w.f64(v);
  return w.b;
}

dem::TriaxialResult triaxial_result_from_blob(const std::string& b) {
  if (b.compare(0, 9, "DBTRIRES1") != 0) throw UserError("corrupt triaxial result file", exit_code::kIo);
  dem::BlobReader rd{b, 9};
  dem::TriaxialResult r;
  for (double* v : {&r.confining_Pa, &r.kn_N_m, &r.friction, &r.porosity_consolidated, &r.initial_modulus_Pa,
                    &r.peak_deviator_Pa, &r.peak_axial_strain, &r.peak_friction_angle_deg, &r.strain_rate_1_s,
                    &r.wall_s})
    *v = rd.f64();
  r.consolidated = rd.i64() != 0;
  r.particles = static_cast<int>(rd.i64());
  r.steps = rd.i64();
  const std::int64_t n = rd.i64();
  for (std::int64_t i = 0; i < n; ++i) {
    dem::TriaxialRow x;
    for (double* v : {&x.axial_strain, &x.volumetric_strain, &x.deviator_Pa, &x.sigma1_Pa, &x.sigma3_Pa,
                      &x.porosity, &x.ufr, &x.inertial_number})
      *v = rd.f64();
    r.rows.push_back(x);
  }
  rd.finish();
  return r;
}

std::string py_cell_state_to_blob(const std::string& cell_blob, const std::vector<CurveRow>& rows, double wall) {
  dem::BlobWriter w;
  w.b = "DBPYSTATE1";
  w.str(cell_blob);
  w.f64(wall);
  w.i64(rows.size());
  for (const CurveRow& r : rows)
    for (double v : {r.y, r.p, r.p_mean, r.inertial, r.ufr, r.sigma_top, r.steps, r.wall_s}) w.f64(v);
  return w.b;
}

void py_cell_state_from_blob(const std::string& b, std::string* cell_blob, std::vector<CurveRow>* rows, double* wall) {
  if (b.compare(0, 10, "DBPYSTATE1") != 0) throw UserError("corrupt py-cell checkpoint", exit_code::kIo);
  dem::BlobReader r{b, 10};
  *cell_blob = r.str();
  *wall = r.f64();
  const std::int64_t n = r.i64();
  rows->clear();
  for (std::int64_t i = 0; i < n; ++i) {
    CurveRow c;
    for (double* v : {&c.y, &c.p, &c.p_mean, &c.inertial, &c.ufr, &c.sigma_top, &c.steps, &c.wall_s}) *v = r.f64();
    rows->push_back(c);
  }
  r.finish();
}

void check_py_cell_rows(const std::vector<CurveRow>& rows, const dem::PileSegmentCell& cell, double sample_every_m,
                        double y_max_m, int n_samples) {
  auto bad = [](const std::string& what) { throw UserError("py-cell checkpoint: " + what, exit_code::kIo); };
  if (static_cast<long>(rows.size()) > n_samples)
    bad(std::to_string(rows.size()) + " samples of a curve of " + std::to_string(n_samples));
  const double D = cell.spec().pile_diameter_m;
  double steps = 0.0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const CurveRow& r = rows[k];
    const double target = std::min(y_max_m, static_cast<double>(k + 1) * sample_every_m);
    bool finite = true;
    for (double v : {r.y, r.p, r.p_mean, r.inertial, r.ufr, r.sigma_top, r.steps, r.wall_s}) finite = finite && std::isfinite(v);
    if (!finite || !(std::abs(r.y - target) <= 1e-9 * D) || !(r.steps >= steps))
      bad("sample " + std::to_string(k + 1) + " (y " + format_double(r.y) + " m) is not its push to y = " +
          format_double(target) + " m");
    steps = r.steps;
  }
  if (!rows.empty()) {
    const CurveRow& l = rows.back();
    if (l.y != cell.y_m() || l.p != cell.p_N_m() || l.sigma_top != cell.engine().planes()[1].normal_stress())
      bad("the last sample (y " + format_double(l.y) + " m, p " + format_double(l.p) +
          " N/m) is not the saved cell's state (y " + format_double(cell.y_m()) + " m, p " +
          format_double(cell.p_N_m()) + " N/m)");
  }
}

}  // namespace dembeam::coupling
