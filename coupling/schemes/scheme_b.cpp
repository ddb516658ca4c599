#include "coupling/schemes/scheme_b.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>

#include "beam/pile_mesh.hpp"
#include "beam/pile_model.hpp"
#include "beam/static_solver.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/log.hpp"
#include "coupling/cells/cell_counters.hpp"
#include "dem/cells/cell_common.hpp"

namespace dembeam::coupling {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The frozen Robin interface of a bound station: p(y) = F + k (y − Y).
class InterfaceSpring final : public beam::SoilReaction {
 public:
  explicit InterfaceSpring(double k) : k_(k) {}
  void set(double F, double Y) { F_ = F, Y_ = Y; }
  Status trial(double y, beam::SoilResponse* out) override {
    if (!std::isfinite(y)) return Status::kRecoverable;
    *out = {F_ + k_ * (y - Y_), k_};
    return Status::kOk;
  }
  void commit() override {}
  void revert() override {}
  std::string_view name() const override { return "dem_cell_interface"; }
  double initial_stiffness() const override { return k_; }
  std::unique_ptr<beam::SoilReaction> fresh_copy() const override { return std::make_unique<InterfaceSpring>(k_); }

 private:
  double k_, F_ = 0.0, Y_ = 0.0;
};

/// One converged sub-step, as needed to replay the beam's springs on resume.
struct SubstepRecord {
  int step = 0;  ///< 1-based load step
  beam::LoadState load;
  Eigen::VectorXd u;
  std::vector<double> x, p;
};

void put_load(dem::BlobWriter& w, const beam::LoadState& l) {
  w.f64(l.head_shear_N), w.f64(l.head_moment_Nm), w.f64(l.load_factor), w.f64(l.head_deflection_m);
}
beam::LoadState get_load(dem::BlobReader& r) {
  beam::LoadState l;
  l.head_shear_N = r.f64(), l.head_moment_Nm = r.f64(), l.load_factor = r.f64(), l.head_deflection_m = r.f64();
  return l;
}
void put_doubles(dem::BlobWriter& w, const double* v, std::size_t n) {
  w.i64(static_cast<std::int64_t>(n));
  for (std::size_t i = 0; i < n; ++i) w.f64(v[i]);
}
std::vector<double> get_doubles(dem::BlobReader& r) {
  const std::int64_t n = r.i64();
  if (n < 0 || n > 100000000) throw UserError("Scheme B checkpoint: corrupt", exit_code::kIo);
  r.need_items(static_cast<std::uint64_t>(n), sizeof(double));
  std::vector<double> v(n);
  for (auto& x : v) x = r.f64();
  return v;
}
void put_report(dem::BlobWriter& w, const CouplingStepReport& c) {
  for (long v : {long(c.step), long(c.substeps), long(c.cutbacks), long(c.iterations), c.beam_iterations,
                 long(c.columns_used), long(c.columns_dropped), long(c.converged)})
    w.i64(v);
  for (double v : {c.displacement_residual, c.force_residual, c.wall_cells_s, c.wall_beam_s, c.wall_s}) w.f64(v);
  w.i64(static_cast<std::int64_t>(c.iterations_per_substep.size()));
  for (int k : c.iterations_per_substep) w.i64(k);
  put_doubles(w, c.residual_history.data(), c.residual_history.size());
  w.str(c.message);
}
/// An i64 field holding an int: refused outside [0, 2^31) (never truncated into range).
int get_count(dem::BlobReader& r) {
  const std::int64_t v = r.i64();
  if (v < 0 || v > std::numeric_limits<int>::max()) r.fail("a count of " + std::to_string(v));
  return static_cast<int>(v);
}

CouplingStepReport get_report(dem::BlobReader& r) {
  CouplingStepReport c;
  c.step = get_count(r), c.substeps = get_count(r), c.cutbacks = get_count(r), c.iterations = get_count(r);
  c.beam_iterations = r.i64(), c.columns_used = get_count(r), c.columns_dropped = get_count(r);
  const std::int64_t conv = r.i64();
  if (conv != 0 && conv != 1) r.fail("a corrupt flag");
  c.converged = conv == 1;
  c.displacement_residual = r.f64(), c.force_residual = r.f64(), c.wall_cells_s = r.f64(), c.wall_beam_s = r.f64();
  c.wall_s = r.f64();
  const std::int64_t n = r.i64();
  if (n < 0 || n > 100000000) throw UserError("Scheme B checkpoint: corrupt", exit_code::kIo);
  r.need_items(static_cast<std::uint64_t>(n), sizeof(std::int64_t));
  for (std::int64_t k = 0; k < n; ++k) c.iterations_per_substep.push_back(get_count(r));
  c.residual_history = get_doubles(r);
  c.message = r.str();
  return c;
}

bool same_load(const beam::LoadState& a, const beam::LoadState& b) {
  return a.head_shear_N == b.head_shear_N && a.head_moment_Nm == b.head_moment_Nm && a.load_factor == b.load_factor &&
         a.head_deflection_m == b.head_deflection_m;
}

/// True when `load` is a sub-step of the increment from → to of beam/load_path's stepper:
/// interpolate(from, to, s) for a fraction s = j / 2^k in (0, 1] (halved on cut-backs, doubled
/// back), s = 1 exactly when `last` (the step's converged end).
bool on_increment(const beam::LoadState& from, const beam::LoadState& to, const beam::LoadState& load, bool last) {
  if (last) return same_load(load, beam::interpolate(from, to, 1.0));
  double t = 0.0, span = 0.0;
  for (auto [a, b, v] : {std::tuple{from.head_shear_N, to.head_shear_N, load.head_shear_N},
                         std::tuple{from.head_moment_Nm, to.head_moment_Nm, load.head_moment_Nm},
                         std::tuple{from.head_deflection_m, to.head_deflection_m, load.head_deflection_m},
                         std::tuple{from.load_factor, to.load_factor, load.load_factor}})
    if (std::abs(b - a) > span) span = std::abs(b - a), t = (v - a) / (b - a);
  if (span == 0.0) return same_load(load, beam::interpolate(from, to, 1.0));
  if (!(t > 0.0 && t <= 1.0)) return false;
  for (int k = 0; k <= 62; ++k) {
    const double s = std::ldexp(std::round(std::ldexp(t, k)), -k);
    if (s > 0.0 && s <= 1.0 && same_load(load, beam::interpolate(from, to, s))) return true;
  }
  return false;
}

bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

}  // namespace

std::vector<int> bind_to_stations(const beam::PileMesh& mesh, const std::vector<double>& depths) {
  std::vector<int> out;
  for (double z : depths) {
    int best = -1;
    double d = 1e300;
    for (int s = 0; s < static_cast<int>(mesh.stations.size()); ++s)
      if (std::abs(mesh.stations[s].z_m - z) < d) d = std::abs(mesh.stations[s].z_m - z), best = s;
    if (best < 0) throw UserError("no spring station for a cell at depth " + std::to_string(z) + " m", exit_code::kBadInput);
    for (int o : out)
      if (o == best)
        throw UserError("two cells bind to the same station (z = " + std::to_string(mesh.stations[best].z_m) +
                            " m): place cells further apart or refine the pile mesh", exit_code::kBadInput);
    out.push_back(best);
  }
  return out;
}

SchemeBResult run_scheme_b(const beam::PileAnalysisSpec& spec, CellExecutor& cells,
                           const beam::SpringFactory& between, const SchemeBSpec& opt,
                           const SchemeBCheckpoint* ckpt) {
  const auto t_start = std::chrono::steady_clock::now();
  SchemeBResult res;
  const beam::LoadingSpec& ld = spec.loading;
  const int m = cells.cells();
  const beam::PileMesh mesh0 = beam::build_pile_mesh(spec.pile);
  std::vector<double> depths;
  for (const CellInfo& ci : cells.info()) depths.push_back(ci.depth_m);
  res.cell_station = bind_to_stations(mesh0, depths);
  std::vector<int> cell_of_station(mesh0.stations.size(), -1);
  for (int c = 0; c < m; ++c) cell_of_station[res.cell_station[c]] = c;
  std::vector<double> k_if(m);
  // Cells without resistance (k0 = 0, e.g. above the depth of Eq 6's offset) still need a
  // positive Robin stiffness: floor at 10 % of the stiffest cell (any k > 0 contracts there).
  double k0_max = 0.0;
  for (const CellInfo& ci : cells.info()) k0_max = std::max(k0_max, ci.k0_N_m2);
  for (int c = 0; c < m; ++c) {
    k_if[c] = opt.interface_stiffness_factor * std::max(cells.info()[c].k0_N_m2, 0.1 * k0_max);
    DB_CHECK(k_if[c] > 0.0 && std::isfinite(k_if[c]), "interface stiffness of cell " << c << ": " << k_if[c]);
  }

  std::vector<InterfaceSpring*> iface(m, nullptr);
  int calls = 0;
  beam::SpringFactory factory = [&](double z, double D) -> std::unique_ptr<beam::SoilReaction> {
    const int s = calls++;
    DB_CHECK(s < static_cast<int>(mesh0.stations.size()) && mesh0.stations[s].z_m == z,
             "station order of the factory calls");
    const int c = cell_of_station[s];
    if (c >= 0) {
      auto sp = std::make_unique<InterfaceSpring>(k_if[c]);
      iface[c] = sp.get();
      return sp;
    }
    return between ? between(z, D) : nullptr;
  };
  // Head stiffness at zero load (displacement-control scale), before the model is built: it
  // calls the factory for a model of its own.
  double k_hh = 0.0;
  if (ld.control == beam::ControlKind::kDisplacement) {
    k_hh = beam::zero_load_head_stiffness(spec, factory, mesh0);
    calls = 0;
  }
  beam::PileModel model(spec.pile, spec.head, ld.control, ld.distributed, factory);
  res.mesh = model.mesh();
  beam::StaticSolver solver(model);
  const int n = model.dofs();
  const beam::PileMesh& mesh = model.mesh();

  const beam::SolveScales scales(mesh, ld, k_hh);
  const double d_max = scales.d_max;
  Eigen::VectorXd f_scale(n);
  const beam::NewtonOptions nopt = beam::newton_options(spec.solver);

  res.springs.resize(model.stations());
  for (int s = 0; s < model.stations(); ++s) {
    beam::SpringHistory& sh = res.springs[s];
    sh.z_m = mesh.stations[s].z_m, sh.diameter_m = mesh.stations[s].diameter_m;
    sh.model = std::string(model.spring(s).name());
    sh.reference_displacement_m = model.spring(s).reference_displacement();
    sh.ultimate_resistance_N_m = model.spring(s).ultimate_resistance();
    sh.prototype = model.spring(s).fresh_copy();
  }
  res.cell_y.assign(m, {});
  res.cell_p.assign(m, {});

  const double y_floor = 1e-6 * d_max;
  double k_mean = 0.0;
  for (double k : k_if) k_mean += k / std::max(m, 1);
  const std::vector<beam::LoadState> targets = beam::step_targets(ld);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  std::vector<double> x_c(m, 0.0), p_c(m, 0.0);  // committed interface state (zero start)
  for (int c = 0; c < m; ++c) x_c[c] = 0.0;
  beam::LoadState converged_load;
  double last_shear = 0.0;
  double x_hist = 0.0, p_hist = 0.0;  // largest converged |x_c| [m], |p_c| [N/m]
  InterfaceAccelerator acc(opt.acceleration);
  std::vector<SubstepRecord> records;  // every converged sub-step (checkpoints)

  // The state after one converged sub-step, from its record (used live and on resume).
  auto accept_substep = [&](const SubstepRecord& rec) {
    for (int s = 0; s < model.stations(); ++s) {
      res.springs[s].step.push_back(rec.step);
      res.springs[s].y_m.push_back(model.station_y()[s]);
      res.springs[s].p_N_m.push_back(model.station_p()[s]);
    }
    model.commit();
    for (int c = 0; c < m; ++c) {
      x_c[c] = rec.x[c], p_c[c] = rec.p[c];
      x_hist = std::max(x_hist, std::abs(rec.x[c])), p_hist = std::max(p_hist, std::abs(rec.p[c]));
      res.cell_y[c].push_back(rec.x[c]), res.cell_p[c].push_back(rec.p[c]);
    }
    res.cell_point_step.push_back(rec.step);
    double shear = 0.0, moment = 0.0;
    model.head_actions(rec.u, &shear, &moment);
    model.set_load(rec.load);
    last_shear = shear;
    converged_load = rec.load;
  };
  // The step result at the end of a converged load step.
  auto finish_step = [&](int step) {
    beam::StepResult sr;
    sr.step = step;
    sr.load = converged_load;
    sr.head_deflection_m = u[0], sr.head_rotation_rad = u[1];
    model.set_load(converged_load);
    model.head_actions(u, &sr.head_shear_N, &sr.head_moment_Nm);
    for (int c = 0; c < m; ++c) iface[c]->set(p_c[c], x_c[c]);
    model.profile(u, &sr.profile);
    model.revert();
    res.steps.push_back(std::move(sr));
  };
  // The cells' work counters (coupling/cells/cell_counters.hpp): those of the coupling are
  // saved (the cells' monitors less what they counted before it: a full body's probe moves) and
  // carried over a resume; reported = before + coupling.
  std::vector<CellCounters> before(m);
  {
    const std::vector<CellMonitors> mon0 = cells.monitors();
    for (int c = 0; c < m; ++c) before[c] = counters_of(mon0[c]);
  }
  std::vector<CounterCarry> carry(m);
  for (int c = 0; c < m; ++c) carry[c].at_load = before[c];
  int first_step = 0;
  const bool resumed = ckpt && !ckpt->resume.empty();
  if (resumed) {
    dem::BlobReader rd{ckpt->resume, 0, ckpt->source};
    if (const std::string tag = rd.str(); tag != "dembeam-scheme-b-2")
      throw UserError(ckpt->source + ": not a Scheme B checkpoint of this format (tag \"" + tag.substr(0, 40) +
                          "\", this build reads \"dembeam-scheme-b-2\")", exit_code::kIo);
    first_step = get_count(rd);
    if (rd.i64() != m || rd.i64() != n || first_step < 0 || first_step > static_cast<int>(targets.size()))
      throw UserError("Scheme B checkpoint: written for a different case (cells, DOFs or steps)", exit_code::kBadInput);
    const std::int64_t nrec = rd.i64();
    if (nrec < 0 || nrec > 100000000) throw UserError("Scheme B checkpoint: corrupt", exit_code::kIo);
    rd.need_items(static_cast<std::uint64_t>(nrec), 8 * 5 + 3 * 8);
    for (std::int64_t k = 0; k < nrec; ++k) {
      SubstepRecord rec;
      rec.step = get_count(rd);
      rec.load = get_load(rd);
      const std::vector<double> uu = get_doubles(rd);
      rec.u = Eigen::Map<const Eigen::VectorXd>(uu.data(), static_cast<Eigen::Index>(uu.size()));
      rec.x = get_doubles(rd), rec.p = get_doubles(rd);
      if (rec.u.size() != n || static_cast<int>(rec.x.size()) != m || static_cast<int>(rec.p.size()) != m ||
          !all_finite(uu) || !all_finite(rec.x) || !all_finite(rec.p))
        throw UserError("Scheme B checkpoint: corrupt sub-step record", exit_code::kIo);
      records.push_back(std::move(rec));
    }
    // What the case fixes is checked: every load step 1..first_step in order, each ending at its
    // target as the stepper reaches it, its sub-steps on the way there. The deflections, the
    // interface offsets and forces, the accelerator's and the cells' states are data, guarded by
    // the frame's checksum only.
    {
      beam::LoadState from;
      std::size_t k = 0;
      for (int step = 1; step <= first_step; ++step) {
        const std::size_t k0 = k;
        while (k < records.size() && records[k].step == step) ++k;
        bool ok = k > k0;
        for (std::size_t j = k0; ok && j < k; ++j) ok = on_increment(from, targets[step - 1], records[j].load, j + 1 == k);
        if (!ok)
          throw UserError("Scheme B checkpoint: the sub-step records of load step " + std::to_string(step) +
                              " do not follow the case's load path", exit_code::kIo);
        from = records[k - 1].load;
      }
      if (k != records.size())
        throw UserError("Scheme B checkpoint: sub-step records beyond load step " + std::to_string(first_step),
                        exit_code::kIo);
    }
    // Replay: every spring's trial at the recorded deflections, then commit, in the order of
    // the run; the step result at the last sub-step of every load step.
    Eigen::VectorXd rbuf(n);
    for (std::size_t k = 0; k < records.size(); ++k) {
      const SubstepRecord& rec = records[k];
      model.set_load(rec.load);
      for (int c = 0; c < m; ++c) iface[c]->set(rec.p[c], rec.x[c]);
      model.revert();
      if (model.residual(rec.u.data(), rbuf.data()) != Status::kOk)
        throw UserError("Scheme B checkpoint: a spring refused a recorded deflection on replay", exit_code::kIo);
      u = rec.u;
      accept_substep(rec);
      if (k + 1 == records.size() || records[k + 1].step != rec.step) finish_step(rec.step);
    }
    if (rd.i64() != first_step) throw UserError("Scheme B checkpoint: corrupt step reports", exit_code::kIo);
    for (int k = 0; k < first_step; ++k) {
      res.reports.push_back(get_report(rd));
      const CouplingStepReport& c = res.reports.back();
      std::size_t subs = 0;
      for (const SubstepRecord& rec : records) subs += rec.step == k + 1;
      if (c.step != k + 1 || !c.converged || !c.message.empty() || c.substeps != static_cast<int>(subs) ||
          c.iterations_per_substep.size() != subs || c.cutbacks < 0 || c.iterations < 0)
        throw UserError("Scheme B checkpoint: corrupt report of load step " + std::to_string(k + 1), exit_code::kIo);
    }
    acc.load(rd.str(), m);
    for (int c = 0; c < m; ++c) cells.set_state(c, rd.str());
    res.total_iterations = get_count(rd);
    res.wall_cells_s = rd.f64(), res.wall_beam_s = rd.f64();
    // one evaluation moves a cell at most once: no more moves than coupling iterations
    std::vector<CellCounters> saved(m);
    for (int c = 0; c < m; ++c) {
      saved[c] = get_counters(rd);
      if (saved[c].moves > res.total_iterations)
        rd.fail("cell " + std::to_string(c) + " moved " + std::to_string(saved[c].moves) + " times in " +
                std::to_string(res.total_iterations) + " coupling iterations");
    }
    rd.finish();
    const std::vector<CellMonitors> now = cells.monitors();
    for (int c = 0; c < m; ++c) carry[c] = {saved[c], counters_of(now[c])};
  }

  // The load path: beam/load_path.hpp's stepper (targets, cut-back and grow-back, deflection
  // limit, stop hook) with one coupled solve per increment.
  CouplingStepReport rep;
  Eigen::VectorXd u_it, x;
  std::vector<double> p;
  int it = 0;
  beam::LoadPathHooks hooks;
  if (ckpt && ckpt->stop) hooks.stop = ckpt->stop;
  hooks.begin_step = [&](int step, const beam::LoadState&) {
    rep = CouplingStepReport{};
    rep.step = step;
  };
  hooks.solve = [&](int, const beam::LoadState& load) {
    model.set_load(load);
    scales.force_scale(load, last_shear, &f_scale);
    cells.begin_step();
    acc.begin_step();
    x = Eigen::Map<const Eigen::VectorXd>(x_c.data(), m);
    Eigen::VectorXd hx(m);
    std::vector<double> xv(m);
    p.assign(m, 0.0);
    u_it = u;
    beam::IncrementSolve out;
    out.status = Status::kRecoverable;
    std::string why;
    rep.residual_history.clear();
    for (it = 1; it <= opt.max_iterations; ++it) {
      if (ckpt && ckpt->stop && ckpt->stop()) {  // between coupling iterations
        out.interrupted = true;
        return out;
      }
      for (int c = 0; c < m; ++c) xv[c] = x[c];
      const auto tc = std::chrono::steady_clock::now();
      const Status cs = cells.evaluate(xv, &p, &why);
      rep.wall_cells_s += seconds_since(tc);
      if (cs != Status::kOk) {
        why = "cell evaluation failed: " + why;
        if (cs == Status::kFatal) out.status = Status::kFatal;  // a cell's fault stops the path
        break;
      }
      const auto tb = std::chrono::steady_clock::now();
      for (int c = 0; c < m; ++c) iface[c]->set(p[c], xv[c]);
      model.revert();
      Eigen::VectorXd u_try = u_it;
      const beam::NewtonReport nr = solver.solve(u_try, scales.u_scale, f_scale, nopt);
      rep.wall_beam_s += seconds_since(tb);
      rep.beam_iterations += nr.iterations;
      if (!nr.converged) {
        why = "beam solve did not converge (" + nr.flag_name + ", " + nr.message + ", scaled residual " + std::to_string(nr.residual_initial) + " -> " + std::to_string(nr.residual_final) + ")";
        if (nr.status == Status::kFatal) out.status = Status::kFatal;  // a spring's fault stops it too
        break;
      }
      u_it = u_try;
      for (int c = 0; c < m; ++c) hx[c] = model.station_y()[res.cell_station[c]];
      const Eigen::VectorXd r = hx - x;
      // Scales: the largest interface offset / force of this iterate or of any converged step
      // (a zero-load state near x = 0 is judged on the scale of the path, not of round-off).
      const double x_ref = std::max({x.lpNorm<Eigen::Infinity>(), x_hist, y_floor});
      double p_ref = std::max(k_mean * y_floor, p_hist), f_res = 0.0;
      for (int c = 0; c < m; ++c) p_ref = std::max(p_ref, std::abs(p[c])), f_res = std::max(f_res, k_if[c] * std::abs(r[c]));
      rep.displacement_residual = m > 0 ? r.lpNorm<Eigen::Infinity>() / x_ref : 0.0;
      rep.force_residual = m > 0 ? f_res / p_ref : 0.0;
      rep.residual_history.push_back(rep.displacement_residual);
      if (!std::isfinite(rep.displacement_residual)) {
        why = "non-finite interface residual";
        break;
      }
      if (rep.displacement_residual <= opt.tol_displacement && rep.force_residual <= opt.tol_force) {
        out.status = Status::kOk;
        break;
      }
      x = acc.next(x, hx);
      if (!x.allFinite()) {
        why = "non-finite interface update";
        break;
      }
    }
    rep.iterations += std::min(it, opt.max_iterations);
    rep.columns_used = acc.columns_used(), rep.columns_dropped += acc.columns_dropped();
    if (out.status == Status::kOk) {
      for (Eigen::Index k = 0; k < u_it.size(); k += 2)
        out.max_deflection_m = std::max(out.max_deflection_m, std::abs(u_it[k]));
    } else {
      out.message = why.empty() ? "coupling did not converge in " + std::to_string(opt.max_iterations) + " iterations" : why;
    }
    return out;
  };
  hooks.accept = [&](int step, const beam::LoadState& load, bool) {
    // Accept: cells stay at the last evaluation (x), the beam at u_it.
    u = u_it;
    SubstepRecord rec;
    rec.step = step, rec.load = load, rec.u = u;
    rec.x.assign(x.data(), x.data() + m), rec.p = p;
    accept_substep(rec);
    records.push_back(std::move(rec));
    rep.iterations_per_substep.push_back(it);
  };
  hooks.reject = [&](bool) {
    cells.restore_step();
    model.revert();
  };
  hooks.end_step = [&](const beam::LoadStepOutcome& o) {
    const int i = o.step - 1;
    rep.substeps = o.substeps;
    rep.cutbacks = o.cutbacks;
    rep.converged = o.converged;
    if (!o.converged) rep.message = o.reason;
    rep.wall_s = o.wall_s;
    res.total_iterations += rep.iterations;
    res.wall_cells_s += rep.wall_cells_s, res.wall_beam_s += rep.wall_beam_s;
    if (rep.converged) finish_step(i + 1);
    if (rep.converged && ckpt && ckpt->save) {
      dem::BlobWriter w;
      w.str("dembeam-scheme-b-2");
      w.i64(i + 1), w.i64(m), w.i64(n);
      w.i64(static_cast<std::int64_t>(records.size()));
      for (const SubstepRecord& r : records) {
        w.i64(r.step);
        put_load(w, r.load);
        put_doubles(w, r.u.data(), static_cast<std::size_t>(r.u.size()));
        put_doubles(w, r.x.data(), r.x.size()), put_doubles(w, r.p.data(), r.p.size());
      }
      w.i64(static_cast<std::int64_t>(res.reports.size()) + 1);
      for (const CouplingStepReport& r : res.reports) put_report(w, r);
      put_report(w, rep);
      w.str(acc.save());
      for (int c = 0; c < m; ++c) w.str(cells.checkpoint(c));
      w.i64(res.total_iterations);
      w.f64(res.wall_cells_s), w.f64(res.wall_beam_s);
      const std::vector<CellMonitors> live = cells.monitors();
      for (int c = 0; c < m; ++c) put_counters(w, counters_of(carry[c].apply(live[c])));
      ckpt->save(w.b);
    }
    if (!rep.converged) {
      res.failed_step = i + 1;
      std::ostringstream os;
      os << "coupled load step " << i + 1
         << (o.status == Status::kFatal ? " stopped by a fatal fault after " : " did not converge after ")
         << rep.cutbacks << " cut-backs: " << rep.message << " (reached " << o.fraction_reached * 100.0
         << " % of the step; last iterate: displacement residual " << rep.displacement_residual << " (tolerance "
         << opt.tol_displacement << "), force residual " << rep.force_residual << " (tolerance " << opt.tol_force
         << "))";
      res.message = os.str();
      DB_WARN(res.message);
    }
    res.reports.push_back(std::move(rep));
  };
  const beam::LoadPathRun run = beam::run_load_path(targets, first_step, converged_load, opt.max_cutbacks,
                                                    beam::deflection_limit(spec.solver, mesh), hooks);
  res.status = run.status;
  res.complete = run.status == beam::PathStatus::kComplete;
  res.interrupted = run.status == beam::PathStatus::kInterrupted;
  if (res.interrupted) {
    const int i = run.stopped_at;
    std::ostringstream os;
    os << (run.stopped_inside ? "stopped inside coupled load step " : "stopped before coupled load step ") << i + 1
       << " of " << targets.size() << " (" << i << " converged"
       << (ckpt->save && i > 0 ? ", checkpoint written after the last of them" : "")
       << (run.stopped_inside ? "; the step is redone from its start on --resume" : "") << ")";
    res.message = os.str();
  }
  {
    const std::vector<CellMonitors> live = cells.monitors();
    for (int c = 0; c < m; ++c) {
      CellMonitors mo = live[c];  // a run from the start: its cells counted all of it
      if (resumed) {
        mo = carry[c].apply(live[c]);
        mo.moves += before[c].moves, mo.steps += before[c].steps, mo.work_s += before[c].work_s;
      }
      res.cell_monitors.push_back(mo);
    }
  }
  res.wall_s = seconds_since(t_start);
  return res;
}

}  // namespace dembeam::coupling
