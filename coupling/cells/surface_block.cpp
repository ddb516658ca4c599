#include "coupling/cells/surface_block.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "dem/cells/cell_common.hpp"

namespace dembeam::coupling {

std::vector<double> SurfaceBlockSpec::bin_depths_m() const {
  std::vector<double> d;
  const double h = depth_m / body.segments;
  for (int b = 0; b + 1 < body.segments; ++b) d.push_back((b + 0.5) * h);
  return d;
}

double SurfaceBlockSpec::used_bottom_m() const { return depth_m - depth_m / body.segments; }

std::shared_ptr<SurfaceBlock> SurfaceBlock::build(const SurfaceBlockSpec& spec) {
  DB_CHECK(spec.active() && spec.body.segments >= 2, "surface block of depth " << spec.depth_m << " m, "
                                                                               << spec.body.segments << " segments");
  std::shared_ptr<SurfaceBlock> b(new SurfaceBlock());
  b->spec_ = spec;
  dem::SoilBodySpec bs = spec.body;
  bs.embedded_m = spec.depth_m;
  bs.stick_up_m = 0.0;
  b->spec_.body = bs;
  dem::SoilBody body = dem::SoilBody::build(bs, spec.seed);
  const dem::SoilBodyReport& r = body.report();
  if (!r.step.ok() || !r.settled)
    throw UserError("surface block: preparation failed: " +
                        (r.step.ok() ? "not settled (unbalanced-force ratio " + std::to_string(r.ufr) + ")" : r.step.cause),
                    exit_code::kNumericalFault);
  // the station weight of every segment is its height: evaluate() then gives p per length
  std::vector<double> h;
  for (int k = 0; k < bs.segments; ++k) {
    const dem::CylinderWall& w = body.pile().segment(body.engine(), k);
    h.push_back(w.z_max - w.z_min);
  }
  BodyMoveControl mv = spec.move;
  b->exec_ = std::make_unique<FullDemPileExecutor>(std::move(body), mv, h);
  if (!b->exec_->failure().empty())
    throw UserError("surface block: " + b->exec_->failure(), exit_code::kNumericalFault);
  // bins from the top down: segment n−1 (the top) is bin 0; segment 0 (the toe) is not used
  const int n = b->exec_->cells();
  for (int k = n - 1; k >= 1; --k) b->depth_.push_back(b->exec_->info()[static_cast<std::size_t>(k)].depth_m);
  // the rest point is an evaluation at zero offset (the at-rest procedure again: p = 0 exactly
  // when the reaction is measured from rest, as the full body's)
  std::vector<double> p;
  std::string why;
  b->exec_->begin_step();
  if (b->exec_->evaluate(std::vector<double>(static_cast<std::size_t>(n), 0.0), &p, &why) != Status::kOk)
    throw UserError("surface block: relaxation at rest failed: " + why, exit_code::kNumericalFault);
  std::vector<double> row;
  for (int k = n - 1; k >= 1; --k) row.push_back(p[static_cast<std::size_t>(k)]);
  b->p_.push_back(row);
  return b;
}

double SurfaceBlock::vertical_stress_Pa(int b) const { return spec_.body.unit_weight() * bin_depth_m(b); }

CellResponse SurfaceBlock::move_to(int bin, double y, int threads) {
  std::lock_guard<std::mutex> lock(mutex_);
  CellResponse out;
  out.y_m = y;
  const auto it = std::find(y_.begin(), y_.end(), y);
  if (it != y_.end()) {  // visited: the record
    out.p_N_m = p_[static_cast<std::size_t>(it - y_.begin())][static_cast<std::size_t>(bin)];
    return out;
  }
  if (!(y > y_.back())) {
    std::ostringstream os;
    os << "surface block: offset " << y << " m is behind the block's " << y_.back()
       << " m and was not visited (the block moves forwards only)";
    out.status = Status::kRecoverable, out.message = os.str();
    return out;
  }
  const auto t0 = std::chrono::steady_clock::now();
  exec_->set_threads(threads);
  exec_->begin_step();  // from the block's current state
  const int n = exec_->cells();
  std::vector<double> p;
  std::string why;
  const Status st = exec_->evaluate(std::vector<double>(static_cast<std::size_t>(n), y), &p, &why);
  exec_->set_threads(1);
  work_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (st != Status::kOk) {
    exec_->restore_step();
    out.status = st, out.message = "surface block: " + why;
    return out;
  }
  std::vector<double> row;
  for (int k = n - 1; k >= 1; --k) row.push_back(p[static_cast<std::size_t>(k)]);
  y_.push_back(y);
  p_.push_back(row);
  out.p_N_m = row[static_cast<std::size_t>(bin)];
  return out;
}

std::string SurfaceBlock::checkpoint() const {
  std::lock_guard<std::mutex> lock(mutex_);
  dem::BlobWriter w;
  w.str("dembeam-surface-block-1");
  w.vec(y_);
  for (const auto& row : p_) w.vec(row);
  w.f64(work_s_);
  w.str(const_cast<FullDemPileExecutor&>(*exec_).checkpoint(0));
  return w.b;
}

void SurfaceBlock::restore(const std::string& blob) {
  std::lock_guard<std::mutex> lock(mutex_);
  dem::BlobReader r{blob, 0, "surface block"};
  if (r.str() != "dembeam-surface-block-1") throw UserError("not a surface-block checkpoint", exit_code::kIo);
  std::vector<double> y;
  r.vec(y);
  if (y.empty() || y.front() != 0.0) throw UserError("surface block checkpoint: no rest point", exit_code::kIo);
  std::vector<std::vector<double>> p(y.size());
  for (auto& row : p) {
    r.vec(row);
    if (static_cast<int>(row.size()) != bins()) throw UserError("surface block checkpoint: other bins", exit_code::kIo);
  }
  const double work = r.f64();
  const std::string engine = r.str();
  r.finish();
  exec_->set_state(0, engine);
  y_ = std::move(y), p_ = std::move(p), work_s_ = work;
}

CellMonitors SurfaceBlock::monitors() const {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::vector<CellMonitors> m = const_cast<FullDemPileExecutor&>(*exec_).monitors();
  CellMonitors c = m.front();
  c.moves = static_cast<long>(y_.size()) - 1;
  c.work_s = work_s_;
  return c;
}

SurfaceBlockBin::SurfaceBlockBin(std::shared_ptr<SurfaceBlock> block, int bin, double k0_fallback)
    : block_(std::move(block)), bin_(bin), k0_(k0_fallback) {
  DB_CHECK(block_ && bin_ >= 0 && bin_ < block_->bins(), "surface block bin " << bin_);
}

CellResponse SurfaceBlockBin::move_to(double y) {
  if (y == y_) return CellResponse{Status::kOk, p_, y_, {}};
  const CellResponse r = block_->move_to(bin_, y, threads_);
  if (r.ok()) y_ = r.y_m, p_ = r.p_N_m;
  return r;
}

std::string SurfaceBlockBin::checkpoint() const {
  dem::BlobWriter w;
  w.str("dembeam-surface-block-bin-1");
  w.f64(y_), w.f64(p_);
  w.str(block_->checkpoint());
  return w.b;
}

void SurfaceBlockBin::restore(const std::string& blob) {
  dem::BlobReader r{blob, 0, "surface block bin"};
  if (r.str() != "dembeam-surface-block-bin-1") throw UserError("not a surface-block bin checkpoint", exit_code::kIo);
  const double y = r.f64(), p = r.f64();
  const std::string b = r.str();
  r.finish();
  block_->restore(b);
  y_ = y, p_ = p;
}

double SurfaceBlockBin::initial_stiffness_estimate() const {
  const double k = block_->probed_stiffness_N_m2(block_->executor().cells() - 1 - bin_);
  return k > 0.0 ? k : k0_;
}

CellMonitors SurfaceBlockBin::monitors() const { return block_->monitors(); }

CellFactory surface_block_factory(const SurfaceBlockSpec& spec, CellFactory below,
                                  std::function<double(double z, double D)> k0_of_depth) {
  struct Shared {
    std::once_flag once;
    std::shared_ptr<SurfaceBlock> block;
  };
  auto shared = std::make_shared<Shared>();
  const int bins = spec.body.segments - 1;
  return [spec, below, k0_of_depth, shared, bins](int c, double z, double D) -> std::unique_ptr<LateralCell> {
    if (c >= bins) return below(c - bins, z, D);
    std::call_once(shared->once, [&] { shared->block = SurfaceBlock::build(spec); });
    DB_CHECK(std::abs(shared->block->bin_depth_m(c) - z) <= 1e-9 * D,
             "surface block bin " << c << " at " << shared->block->bin_depth_m(c) << " m, asked at " << z << " m");
    return std::make_unique<SurfaceBlockBin>(shared->block, c, k0_of_depth(z, D));
  };
}

}  // namespace dembeam::coupling
