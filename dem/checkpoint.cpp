// Full-state checkpoint/restore of the Engine: one core/blob payload with no frame of its own.
// The object that holds an engine state frames it (a cell state, a py-cell or full-DEM
// checkpoint, a cache entry: core/blob's magic, kind, version and FNV-1a-64); on its own, in a
// file, it is the core/blob kind kDemEngineState at version kEngineStateVersion
// (save_checkpoint / load_checkpoint). Everything that the next step reads is stored (particles
// in slot order, full neighbour list with planar history and pair forces, wall candidates,
// servo state, counters), so a restored run continues bit-identically.
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>
#include <type_traits>
#include <utility>

#include "core/blob.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/output_dir.hpp"
#include "dem/engine.hpp"
#include "dem/pair_kernel.hpp"

namespace dembeam::dem {
namespace {

// The payload fields are written and read with core/blob's BlobWriter / BlobReader (reads never
// run past the payload, counts that cannot fit are refused), extended by Eigen matrices (rows,
// cols, column-major doubles) and (wall, candidate) pairs (first, second).
struct Writer : blob::BlobWriter {
  using blob::BlobWriter::vec;
  void mat(const Eigen::MatrixXd& m) {
    put<std::int64_t>(m.rows());
    put<std::int64_t>(m.cols());
    b.append(reinterpret_cast<const char*>(m.data()), static_cast<std::size_t>(m.size()) * sizeof(double));
  }
  template <class T>
  void vec(const std::vector<std::pair<T, T>>& v) {
    put<std::uint64_t>(v.size());
    for (const auto& [a, c] : v) put(a), put(c);
  }
};

struct Reader : blob::BlobReader {
  using blob::BlobReader::vec;
  template <class M>
  void mat(M& m) {
    const auto r = get<std::int64_t>(), c = get<std::int64_t>();
    if (r < 0 || c < 0 || (M::RowsAtCompileTime != Eigen::Dynamic && r != M::RowsAtCompileTime) ||
        (M::ColsAtCompileTime != Eigen::Dynamic && c != M::ColsAtCompileTime) ||
        (r > 0 && static_cast<std::uint64_t>(c) > (b.size() - pos) / sizeof(double) / static_cast<std::uint64_t>(r)))
      fail("a matrix of " + std::to_string(r) + " x " + std::to_string(c) + " does not fit");
    m.resize(r, c);
    if (r * c > 0)
      std::memcpy(m.data(), b.data() + pos, static_cast<std::size_t>(r * c) * sizeof(double));
    pos += static_cast<std::size_t>(r * c) * sizeof(double);
  }
  template <class T>
  void vec(std::vector<std::pair<T, T>>& v) {
    const auto n = get<std::uint64_t>();
    need_items(n, 2 * sizeof(T));
    v.resize(n);
    for (auto& [a, c] : v) a = get<T>(), c = get<T>();
  }
};

void put_wc(Writer& w, const WallContacts& c) {
  w.vec(c.particle); w.vec(c.hist); w.vec(c.force); w.vec(c.arm);
}
void get_wc(Reader& r, WallContacts& c) {
  r.vec(c.particle); r.vec(c.hist); r.vec(c.force); r.vec(c.arm);
}
// The specs and counters field by field (a struct written whole would carry its padding
// bytes, so equal states could give different files).
void put_specs(Writer& w, const ContactSpec& c, const EngineSpec& e, const EngineCounters& k) {
  w.put(c.stiffness_mode); w.put(c.kn); w.put(c.kt); w.put(c.youngs_modulus); w.put(c.kt_over_kn);
  w.put(c.friction); w.put(c.damping_mode); w.put(c.gamma_n); w.put(c.gamma_t); w.put(c.zeta_n);
  w.put(c.zeta_t); w.put(c.projection); w.put<std::uint8_t>(c.no_tension);
  w.put(c.rolling_friction); w.put(c.rolling_model); w.put(c.rolling_damping); w.put(c.density);
  w.put(e.dt); w.put(e.dt_safety); w.put(e.skin);
  for (double g : e.gravity) w.put(g);
  w.put(e.local_damping); w.put<std::int32_t>(e.threads); w.put(e.blowup_step_fraction);
  w.put(e.ke_limit); w.put<std::uint8_t>(e.spatial_sort); w.put<std::int64_t>(e.parallel_min);
  w.put<std::uint8_t>(e.vector_kernel); w.put(e.initial_overlap_tolerance);
  w.put(k.steps); w.put(k.rebuilds); w.put(k.listed_pairs);
  for (double t : k.phase_s) w.put(t);
}
void get_specs(Reader& r, ContactSpec& c, EngineSpec& e, EngineCounters& k) {
  c.stiffness_mode = r.get<StiffnessMode>(); c.kn = r.get<double>(); c.kt = r.get<double>();
  c.youngs_modulus = r.get<double>(); c.kt_over_kn = r.get<double>();
  c.friction = r.get<double>(); c.damping_mode = r.get<DampingMode>();
  c.gamma_n = r.get<double>(); c.gamma_t = r.get<double>(); c.zeta_n = r.get<double>();
  c.zeta_t = r.get<double>(); c.projection = r.get<ShearProjection>();
  c.no_tension = r.get<std::uint8_t>() != 0;
  c.rolling_friction = r.get<double>(); c.rolling_model = r.get<RollingModel>();
  c.rolling_damping = r.get<double>(); c.density = r.get<double>();
  e.dt = r.get<double>(); e.dt_safety = r.get<double>(); e.skin = r.get<double>();
  for (double& g : e.gravity) g = r.get<double>();
  e.local_damping = r.get<double>(); e.threads = r.get<std::int32_t>();
  e.blowup_step_fraction = r.get<double>(); e.ke_limit = r.get<double>();
  e.spatial_sort = r.get<std::uint8_t>() != 0; e.parallel_min = static_cast<long>(r.get<std::int64_t>());
  e.vector_kernel = r.get<std::uint8_t>() != 0; e.initial_overlap_tolerance = r.get<double>();
  k.steps = r.get<std::int64_t>(); k.rebuilds = r.get<std::int64_t>();
  k.listed_pairs = r.get<std::int64_t>();
  for (double& t : k.phase_s) t = r.get<double>();
}
void put_v3(Writer& w, const Eigen::Vector3d& v) { for (int k = 0; k < 3; ++k) w.put(v[k]); }
void get_v3(Reader& r, Eigen::Vector3d& v) { for (int k = 0; k < 3; ++k) v[k] = r.get<double>(); }

}  // namespace

std::string Engine::checkpoint() const {
  DB_CHECK(!observing_, "checkpoint() read by a step observer (inside advance() the pair results are an earlier step's)");
  Writer w;
  put_specs(w, contact_, spec_, counters_);
  w.put<double>(time_);
  w.put<std::uint8_t>(initialized_);
  w.put<std::uint8_t>(rebuild_pending_);
  w.put<double>(r_min_);
  w.mat(p_.x); w.mat(p_.v); w.mat(p_.w); w.mat(p_.f); w.mat(p_.t);
  w.mat(p_.r); w.mat(p_.m); w.mat(p_.inv_m); w.mat(p_.inv_i); w.mat(p_.kf);
  w.vec(p_.id);
  w.mat(x_build_);
  w.vec(row_); w.vec(nbr_); w.vec(urow_); w.vec(hist_); w.vec(res_); w.vec(roll_);
  w.vec(wrow_); w.vec(went_);
  w.put<std::uint64_t>(planes_.size());
  for (const PlaneWall& pw : planes_) {
    w.str(pw.name);
    put_v3(w, pw.point); put_v3(w, pw.normal);
    w.put(pw.motion);
    put_v3(w, pw.velocity);
    w.put(pw.friction); w.put(pw.target_stress); w.put(pw.area); w.put(pw.servo_alpha);
    w.put(pw.servo_max_velocity);
    put_v3(w, pw.force); put_v3(w, pw.moment); w.put(pw.n_contacts);
    put_wc(w, pw.contacts);
    put_v3(w, pw.point_at_build);
  }
  w.put<std::uint64_t>(cyl_.size());
  for (const CylinderWall& c : cyl_) {
    w.str(c.name);
    put_v3(w, c.centre); w.put(c.radius); w.put(c.z_min); w.put(c.z_max);
    put_v3(w, c.velocity); w.put(c.friction); w.put<std::uint8_t>(c.closed_bottom);
    w.put<std::uint8_t>(c.active);
    put_v3(w, c.force); put_v3(w, c.moment); w.put(c.n_contacts);
    put_wc(w, c.contacts);
    put_v3(w, c.centre_at_build);
    w.put(c.servo_axes[0]); w.put(c.servo_axes[1]); w.put(c.servo_alpha);
    w.put(c.servo_max_velocity); w.put(c.servo_force_scale);
  }

  return std::move(w.b);
}

void Engine::restore(const std::string& blob) {
  Reader r;
  r.b = blob;
  r.source = "DEM engine state";
  get_specs(r, contact_, spec_, counters_);
  time_ = r.get<double>();
  initialized_ = r.get<std::uint8_t>();
  rebuild_pending_ = r.get<std::uint8_t>();
  r_min_ = r.get<double>();
  r.mat(p_.x); r.mat(p_.v); r.mat(p_.w); r.mat(p_.f); r.mat(p_.t);
  r.mat(p_.r); r.mat(p_.m); r.mat(p_.inv_m); r.mat(p_.inv_i); r.mat(p_.kf);
  r.vec(p_.id);
  r.mat(x_build_);
  r.vec(row_); r.vec(nbr_); r.vec(urow_); r.vec(hist_); r.vec(res_); r.vec(roll_);
  r.vec(wrow_); r.vec(went_);
  {
    const auto np = r.get<std::uint64_t>();
    r.need_items(np, 200);  // a stored plane takes more than 200 bytes
    planes_.resize(np);
  }
  for (PlaneWall& pw : planes_) {
    pw.name = r.str();
    get_v3(r, pw.point); get_v3(r, pw.normal);
    pw.motion = r.get<WallMotion>();
    get_v3(r, pw.velocity);
    pw.friction = r.get<double>(); pw.target_stress = r.get<double>(); pw.area = r.get<double>();
    pw.servo_alpha = r.get<double>(); pw.servo_max_velocity = r.get<double>();
    get_v3(r, pw.force); get_v3(r, pw.moment); pw.n_contacts = r.get<int>();
    get_wc(r, pw.contacts);
    get_v3(r, pw.point_at_build);
  }
  {
    const auto nc = r.get<std::uint64_t>();
    if (nc < 1) throw UserError("checkpoint has no pile cylinder (inconsistent content)", exit_code::kIo);
    r.need_items(nc, 150);  // a stored cylinder takes more than 150 bytes
    cyl_.resize(nc);
  }
  for (CylinderWall& c : cyl_) {
    c.name = r.str();
    get_v3(r, c.centre); c.radius = r.get<double>(); c.z_min = r.get<double>();
    c.z_max = r.get<double>();
    get_v3(r, c.velocity); c.friction = r.get<double>(); c.closed_bottom = r.get<std::uint8_t>();
    c.active = r.get<std::uint8_t>();
    get_v3(r, c.force); get_v3(r, c.moment); c.n_contacts = r.get<int>();
    get_wc(r, c.contacts);
    get_v3(r, c.centre_at_build);
    c.servo_axes[0] = r.get<double>(); c.servo_axes[1] = r.get<double>();
    c.servo_alpha = r.get<double>(); c.servo_max_velocity = r.get<double>();
    c.servo_force_scale = r.get<double>();
  }
  r.finish();
  check_consistent();
  hist32_.clear();  // single_pair_state: the steps' float history (a default engine's checkpoint
                    // is rounded here)
  if (spec_.single_pair_state)
    for (double h : hist_) hist32_.push_back(static_cast<float>(h));
  resolve();
  // derive_pairs() holds orphaned worksharing: a team of its own (one thread), so that it binds
  // there and not to the team of a caller's parallel region (the hybrid restores its cells on
  // several threads, each its own engine)
  bool derived = false;
#pragma omp parallel num_threads(1)
  derived = derive_pairs();
  if (!derived)
    throw UserError("checkpoint neighbour list is not symmetric (inconsistent content)", exit_code::kIo);
}

void Engine::save_checkpoint(const std::filesystem::path& file) const {
  blob::write_file(file, {blob::Kind::kDemEngineState, kEngineStateVersion, 0}, checkpoint());
}

void Engine::load_checkpoint(const std::filesystem::path& file) {
  const std::string payload = blob::read_file(file, {blob::Kind::kDemEngineState, kEngineStateVersion, 0});
  try {
    restore(payload);
  } catch (const UserError& e) {
    throw UserError(file.string() + ": " + e.what(), exit_code::kIo);
  }
}

void Engine::check_consistent() const {
  const auto bad = [](const std::string& what) {
    throw UserError("checkpoint content is inconsistent: " + what, exit_code::kIo);
  };
  const auto in = [](auto v, int hi) { return static_cast<int>(v) >= 0 && static_cast<int>(v) <= hi; };
  if (!in(contact_.stiffness_mode, 2) || !in(contact_.damping_mode, 1) || !in(contact_.projection, 1))
    bad("contact law option out of range");
  for (const PlaneWall& pw : planes_)
    if (!in(pw.motion, 2)) bad("wall motion out of range");
  {
    std::vector<Problem> pr = contact_.validate();
    std::vector<Problem> pe = spec_.validate();
    pr.insert(pr.end(), pe.begin(), pe.end());
    if (!pr.empty()) bad("invalid stored configuration:\n" + format_problems(pr));
  }
  const std::size_t n = static_cast<std::size_t>(p_.size());
  if (p_.x.cols() != p_.size() || p_.v.cols() != p_.size() || p_.w.cols() != p_.size() ||
      p_.f.cols() != p_.size() || p_.t.cols() != p_.size() || p_.m.size() != p_.size() ||
      p_.inv_m.size() != p_.size() || p_.inv_i.size() != p_.size() || p_.kf.size() != p_.size() ||
      p_.id.size() != n)
    bad("particle arrays of different lengths");
  if (row_.empty() && nbr_.empty() && hist_.empty() && urow_.empty() && res_.empty() && roll_.empty())
    return;  // never built
  if (row_.size() != n + 1 || row_.front() != 0 ||
      row_.back() != static_cast<std::int64_t>(nbr_.size()))
    bad("neighbour rows do not match the particle count");
  for (std::size_t i = 0; i < n; ++i)
    if (row_[i + 1] < row_[i]) bad("neighbour rows not increasing");
  for (std::int32_t j : nbr_)
    if (j < 0 || static_cast<std::size_t>(j) >= n) bad("neighbour index out of range");
  if (urow_.size() != n + 1 || urow_.front() != 0) bad("upper-entry rows do not match the particle count");
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t nu = urow_[i + 1] - urow_[i];
    if (nu < 0 || nu > row_[i + 1] - row_[i]) bad("upper-entry rows not consistent with the rows");
    // rows strictly increasing in j, the upper entries (j > i) exactly the tail
    for (std::int64_t p = row_[i]; p + 1 < row_[i + 1]; ++p)
      if (nbr_[static_cast<std::size_t>(p)] >= nbr_[static_cast<std::size_t>(p) + 1])
        bad("neighbour row not sorted");
    const std::int64_t us = row_[i + 1] - nu;
    if ((us > row_[i] && nbr_[static_cast<std::size_t>(us) - 1] >= static_cast<std::int32_t>(i)) ||
        (nu > 0 && nbr_[static_cast<std::size_t>(us)] <= static_cast<std::int32_t>(i)))
      bad("upper-entry rows not consistent with the rows");
  }
  const std::size_t npairs = static_cast<std::size_t>(urow_.back());
  if (2 * npairs != nbr_.size()) bad("neighbour list not symmetric");
  if (hist_.size() != 3 * npairs) bad("history arrays do not match the pairs");
  if (res_.size() != static_cast<std::size_t>(kPairResult) * npairs) bad("pair results do not match the pairs");
  if (roll_.size() != (contact_.rolling_friction > 0.0 ? kRollStride * npairs : 0))
    bad("rolling moments do not match the pairs");
  if (x_build_.cols() != p_.size()) bad("build positions of a different length");
  if (wrow_.size() != n + 1 || wrow_.back() != static_cast<std::int64_t>(went_.size()))
    bad("wall rows do not match the particle count");
  const std::size_t nw = planes_.size() + cyl_.size();
  for (const auto& [w, c] : went_) {
    if (w < 0 || static_cast<std::size_t>(w) >= nw) bad("wall index out of range");
    const std::size_t uw = static_cast<std::size_t>(w);
    if (uw >= planes_.size() && !cyl_[uw - planes_.size()].active) bad("contact with an inactive cylinder");
    const WallContacts& wc = uw < planes_.size() ? planes_[uw].contacts : cyl_[uw - planes_.size()].contacts;
    if (c < 0 || static_cast<std::size_t>(c) >= wc.particle.size()) bad("wall contact out of range");
  }
  auto wcs = [&](const WallContacts& wc) {
    if (wc.hist.size() != 3 * wc.particle.size() || wc.force.size() != wc.hist.size() ||
        wc.arm.size() != wc.hist.size())
      bad("wall contact arrays of different lengths");
    for (std::int32_t i : wc.particle)
      if (i < 0 || static_cast<std::size_t>(i) >= n) bad("wall contact particle out of range");
  };
  for (const PlaneWall& pw : planes_) wcs(pw.contacts);
  for (const CylinderWall& c : cyl_) wcs(c.contacts);
}

}  // namespace dembeam::dem
