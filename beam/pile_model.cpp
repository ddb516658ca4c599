// Assembly of the pile–soil residual and Jacobian (beam/pile_model.hpp).
#include "beam/pile_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/check.hpp"

namespace dembeam::beam {

namespace {

sunindextype find_value_index(const SparseJacobian& m, int row, int col) {
  const sunindextype* outer = m.outerIndexPtr();
  const sunindextype* inner = m.innerIndexPtr();
  const sunindextype* it = std::lower_bound(inner + outer[col], inner + outer[col + 1], row);
  DB_CHECK(it != inner + outer[col + 1] && *it == row, "entry (" << row << "," << col << ") not in pattern");
  return it - inner;
}

/// Lagrange basis value of node k of the nodes xs at x.
double lagrange(const std::vector<double>& xs, int k, double x) {
  double v = 1.0;
  for (int j = 0; j < static_cast<int>(xs.size()); ++j)
    if (j != k) v *= (x - xs[j]) / (xs[k] - xs[j]);
  return v;
}

/// Station without soil (the factory found no layer there): p = 0.
class NoSoil final : public SoilReaction {
 public:
  Status trial(double, SoilResponse* out) override {
    *out = SoilResponse{};
    return Status::kOk;
  }
  void commit() override {}
  void revert() override {}
  std::string_view name() const override { return "none"; }
  double ultimate_resistance() const override { return 0.0; }
  double initial_stiffness() const override { return 0.0; }
  std::unique_ptr<SoilReaction> fresh_copy() const override { return std::make_unique<NoSoil>(); }
};

}  // namespace

PileModel::PileModel(const PileSpec& pile, const HeadSpec& head, ControlKind control,
                     std::vector<DistributedLoad> distributed, const SpringFactory& factory)
    : mesh_(build_pile_mesh(pile)),
      head_(head),
      control_(control),
      axial_N_(pile.axial_load_N),
      toe_shear_k_(pile.toe_shear_spring_N_m),
      toe_moment_k_(pile.toe_moment_spring_Nm_rad),
      distributed_(std::move(distributed)) {
  const int n = dofs();
  const int ne = static_cast<int>(mesh_.elements.size());
  // Element matrices and consistent distributed-load vectors (4-point Gauss on the loaded
  // part of the element: exact for cubic N times a constant q).
  const GaussRule g4 = gauss_rule(4);
  k_el_.resize(ne);
  q_el_.assign(ne, Vec4::Zero());
  for (int e = 0; e < ne; ++e) {
    const BeamElement& el = mesh_.elements[e];
    k_el_[e] = bending_stiffness_matrix(el.bending_stiffness_Nm2, el.length_m) -
               geometric_stiffness_matrix(axial_N_, el.length_m);
    const double za = mesh_.z_m[el.first_node], zb = mesh_.z_m[el.first_node + 1];
    for (const DistributedLoad& d : distributed_) {
      const double lo = std::max(za, std::min(d.from_z_m, d.to_z_m));
      const double hi = std::min(zb, std::max(d.from_z_m, d.to_z_m));
      if (hi <= lo) continue;
      for (int q = 0; q < g4.n; ++q) {
        const double z = lo + g4.xi[q] * (hi - lo);
        q_el_[e] += hermite_shape((z - za) / el.length_m, el.length_m) * (d.q_N_m * g4.w[q] * (hi - lo));
      }
    }
  }
  // Springs: one object per station.
  springs_.reserve(mesh_.stations.size());
  for (const SpringStation& st : mesh_.stations) {
    std::unique_ptr<SoilReaction> spring = factory(st.z_m, st.diameter_m);
    springs_.push_back(spring ? std::move(spring) : std::make_unique<NoSoil>());
  }
  const std::size_t ns = springs_.size();
  st_y_.assign(ns, 0.0), st_p_.assign(ns, 0.0), st_k_.assign(ns, 0.0);

  // Pattern: the union of element blocks (block tridiagonal, 2 x 2 blocks), built once.
  std::vector<Eigen::Triplet<double, sunindextype>> trip;
  trip.reserve(16 * ne);
  for (int e = 0; e < ne; ++e) {
    const int d0 = 2 * mesh_.elements[e].first_node;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) trip.emplace_back(d0 + r, d0 + c, 1.0);
  }
  jac_.resize(n, n);
  jac_.setFromTriplets(trip.begin(), trip.end());
  jac_.makeCompressed();
  el_idx_.resize(ne);
  for (int e = 0; e < ne; ++e) {
    const int d0 = 2 * mesh_.elements[e].first_node;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) el_idx_[e][4 * c + r] = find_value_index(jac_, d0 + r, d0 + c);
  }
  diag_idx_.resize(n);
  for (int i = 0; i < n; ++i) diag_idx_[i] = find_value_index(jac_, i, i);

  // Prescribed DOFs and their row scales (beam diagonal stiffness there).
  prescribed_.assign(n, 0);
  if (control_ == ControlKind::kDisplacement) prescribed_[kHeadW] = 1;
  if (head_.kind == HeadKind::kFixed) prescribed_[kHeadTheta] = 1;
  if (std::isinf(toe_shear_k_)) prescribed_[n - 2] = 1;
  if (std::isinf(toe_moment_k_)) prescribed_[n - 1] = 1;
  row_scale_.assign(n, 0.0);
  for (int e = 0; e < ne; ++e) {
    const int d0 = 2 * mesh_.elements[e].first_node;
    const Mat4 kb = bending_stiffness_matrix(mesh_.elements[e].bending_stiffness_Nm2,
                                             mesh_.elements[e].length_m);
    for (int r = 0; r < 4; ++r) row_scale_[d0 + r] += kb(r, r);
  }
  row_idx_.resize(n);
  for (int i = 0; i < n; ++i) {
    if (!prescribed_[i]) continue;
    for (sunindextype c = 0; c < n; ++c) {
      const sunindextype* inner = jac_.innerIndexPtr();
      for (sunindextype k = jac_.outerIndexPtr()[c]; k < jac_.outerIndexPtr()[c + 1]; ++k)
        if (inner[k] == i) row_idx_[i].push_back(k);
    }
  }
}

void PileModel::element_dofs(int e, const double* u, Vec4* ue) const {
  const int d0 = 2 * mesh_.elements[e].first_node;
  *ue = Vec4(u[d0], u[d0 + 1], u[d0 + 2], u[d0 + 3]);
}

double PileModel::prescribed_value(int dof) const {
  return dof == kHeadW && control_ == ControlKind::kDisplacement ? load_.head_deflection_m : 0.0;
}

Status PileModel::evaluate_springs(const double* u, const double* du) {
  // Same point as the last successful evaluation since the last commit/revert: the trial
  // results are identical (trial() starts from the unchanged committed state), so reuse them.
  const std::size_t bytes = sizeof(double) * dofs();
  if (have_eval_ && std::memcmp(last_u_.data(), u, bytes) == 0 &&
      (du ? !last_du_.empty() && std::memcmp(last_du_.data(), du, bytes) == 0 : last_du_.empty()))
    return Status::kOk;
  Status worst = Status::kOk;
  for (std::size_t s = 0; s < springs_.size(); ++s) {
    const SpringStation& st = mesh_.stations[s];
    const BeamElement& el = mesh_.elements[st.element];
    const Vec4 n = hermite_shape(st.xi, el.length_m);
    Vec4 ue;
    element_dofs(st.element, u, &ue);
    double y = n.dot(ue);
    if (du) {
      element_dofs(st.element, du, &ue);
      y += n.dot(ue);
    }
    SoilResponse resp;
    const Status status = springs_[s]->trial(y, &resp);
    st_y_[s] = y;
    st_p_[s] = resp.p;
    st_k_[s] = resp.dp_dy;
    if (status == Status::kFatal) worst = Status::kFatal;
    else if (status == Status::kRecoverable && worst == Status::kOk) worst = Status::kRecoverable;
  }
  last_u_.assign(u, u + dofs());
  if (du) last_du_.assign(du, du + dofs());
  else last_du_.clear();
  have_eval_ = worst == Status::kOk;
  return worst;
}

Vec4 PileModel::element_forces(int e, const double* u, const double* du, Vec4* magnitude) const {
  const BeamElement& el = mesh_.elements[e];
  Vec4 ue;
  element_dofs(e, u, &ue);
  Vec4 f = element_end_forces(el.bending_stiffness_Nm2, axial_N_, el.length_m, ue, magnitude);
  if (du) {
    element_dofs(e, du, &ue);
    f += k_el_[e] * ue;
    if (magnitude) *magnitude += k_el_[e].cwiseAbs() * ue.cwiseAbs();
  }
  return f;
}

void PileModel::assemble_raw(const double* u, const double* du, double* r, double* m) const {
  const int n = dofs();
  std::fill(r, r + n, 0.0);
  if (m) std::fill(m, m + n, 0.0);
  Vec4 mag;
  for (std::size_t e = 0; e < mesh_.elements.size(); ++e) {
    const Vec4 q = load_.load_factor * q_el_[e];
    const Vec4 re = element_forces(static_cast<int>(e), u, du, m ? &mag : nullptr) - q;
    const int d0 = 2 * mesh_.elements[e].first_node;
    for (int i = 0; i < 4; ++i) r[d0 + i] += re[i];
    if (m)
      for (int i = 0; i < 4; ++i) m[d0 + i] += mag[i] + std::abs(q[i]) + std::abs(re[i]);
  }
  for (std::size_t s = 0; s < springs_.size(); ++s) {
    const SpringStation& st = mesh_.stations[s];
    const BeamElement& el = mesh_.elements[st.element];
    const Vec4 f = hermite_shape(st.xi, el.length_m) * (st_p_[s] * st.weight_m);
    const int d0 = 2 * el.first_node;
    for (int i = 0; i < 4; ++i) r[d0 + i] += f[i];
    if (m)
      for (int i = 0; i < 4; ++i) m[d0 + i] += std::abs(f[i]);
  }
  // Point springs and head loads: one term each (its magnitude).
  auto add = [&](int i, double v) {
    r[i] += v;
    if (m) m[i] += std::abs(v);
  };
  auto at = [&](int i) { return du ? u[i] + du[i] : u[i]; };
  if (std::isfinite(toe_shear_k_)) add(n - 2, toe_shear_k_ * at(n - 2));
  if (std::isfinite(toe_moment_k_)) add(n - 1, toe_moment_k_ * at(n - 1));
  if (head_.kind == HeadKind::kRotationalSpring) add(kHeadTheta, head_.rotational_stiffness_Nm_rad * at(kHeadTheta));
  if (control_ == ControlKind::kForce) add(kHeadW, -load_.head_shear_N);
  if (head_.kind != HeadKind::kFixed && control_ == ControlKind::kForce)
    add(kHeadTheta, load_.head_moment_Nm);  // M_h is conjugate to -θ
}

Status PileModel::residual(const double* u, double* r) {
  const Status s = evaluate_springs(u);
  if (s != Status::kOk) return s;
  assemble_raw(u, nullptr, r, nullptr);
  for (int i = 0; i < dofs(); ++i)
    if (prescribed_[i]) r[i] = row_scale_[i] * (u[i] - prescribed_value(i));
  return Status::kOk;
}

bool PileModel::split_residual(const double* u, const double* du, double* r, double* m, Status* status) {
  *status = evaluate_springs(u, du);
  if (*status != Status::kOk) return true;
  assemble_raw(u, du, r, m);
  for (int i = 0; i < dofs(); ++i)
    if (prescribed_[i]) {
      const double off = u[i] - prescribed_value(i);
      r[i] = row_scale_[i] * (off + du[i]);
      m[i] = row_scale_[i] * (std::abs(off) + std::abs(du[i]) + std::abs(u[i]));
    }
  return true;
}

Status PileModel::raw_residual(const Eigen::VectorXd& u, Eigen::VectorXd* r) {
  const Status s = evaluate_springs(u.data());
  if (s != Status::kOk) return s;
  r->resize(dofs());
  assemble_raw(u.data(), nullptr, r->data(), nullptr);
  return Status::kOk;
}

Status PileModel::jacobian(const double* u, double* values) {
  const int n = dofs();
  const Status status = evaluate_springs(u);  // cached when u is the last residual point
  if (status != Status::kOk) return status;
  std::fill(values, values + jac_.nonZeros(), 0.0);
  for (std::size_t e = 0; e < mesh_.elements.size(); ++e) {
    const Mat4& k = k_el_[e];
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) values[el_idx_[e][4 * c + r]] += k(r, c);
  }
  for (std::size_t s = 0; s < springs_.size(); ++s) {
    const SpringStation& st = mesh_.stations[s];
    const BeamElement& el = mesh_.elements[st.element];
    const Vec4 N = hermite_shape(st.xi, el.length_m);
    const Mat4 k = N * N.transpose() * (st_k_[s] * st.weight_m);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) values[el_idx_[st.element][4 * c + r]] += k(r, c);
  }
  if (std::isfinite(toe_shear_k_)) values[diag_idx_[n - 2]] += toe_shear_k_;
  if (std::isfinite(toe_moment_k_)) values[diag_idx_[n - 1]] += toe_moment_k_;
  if (head_.kind == HeadKind::kRotationalSpring)
    values[diag_idx_[kHeadTheta]] += head_.rotational_stiffness_Nm_rad;
  for (int i = 0; i < n; ++i) {
    if (!prescribed_[i]) continue;
    for (sunindextype k : row_idx_[i]) values[k] = 0.0;
    values[diag_idx_[i]] = row_scale_[i];
  }
  return Status::kOk;
}

SparseJacobian PileModel::initial_tangent_free_head() const {
  SparseJacobian k = jac_;
  double* values = k.valuePtr();
  const int n = dofs();
  std::fill(values, values + k.nonZeros(), 0.0);
  for (std::size_t e = 0; e < mesh_.elements.size(); ++e)
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) values[el_idx_[e][4 * c + r]] += k_el_[e](r, c);
  for (std::size_t s = 0; s < springs_.size(); ++s) {
    const SpringStation& st = mesh_.stations[s];
    const BeamElement& el = mesh_.elements[st.element];
    const Vec4 N = hermite_shape(st.xi, el.length_m);
    const Mat4 ks = N * N.transpose() * (springs_[s]->initial_stiffness() * st.weight_m);
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) values[el_idx_[st.element][4 * c + r]] += ks(r, c);
  }
  for (int i : {n - 2, n - 1}) {
    const double kt = i == n - 2 ? toe_shear_k_ : toe_moment_k_;
    if (std::isfinite(kt)) {
      values[diag_idx_[i]] += kt;
    } else {
      for (sunindextype idx : row_idx_[i]) values[idx] = 0.0;
      values[diag_idx_[i]] = row_scale_[i];
    }
  }
  return k;
}

void PileModel::commit() {
  for (auto& s : springs_) s->commit();
  have_eval_ = false;
}

void PileModel::revert() {
  for (auto& s : springs_) s->revert();
  have_eval_ = false;
}

Status PileModel::head_actions(const Eigen::VectorXd& u, double* shear_N, double* moment_Nm) {
  Eigen::VectorXd r;
  const Status s = raw_residual(u, &r);
  if (s != Status::kOk) return s;
  *shear_N = control_ == ControlKind::kDisplacement ? r[kHeadW] : load_.head_shear_N;
  if (head_.kind == HeadKind::kFixed) *moment_Nm = -r[kHeadTheta];
  else *moment_Nm = control_ == ControlKind::kForce ? load_.head_moment_Nm : 0.0;
  return Status::kOk;
}

Status PileModel::profile(const Eigen::VectorXd& u, NodeProfile* out) {
  const Status s = evaluate_springs(u.data());
  if (s != Status::kOk) return s;
  const int nn = mesh_.nodes();
  const int ne = static_cast<int>(mesh_.elements.size());
  out->z_m = mesh_.z_m;
  out->y_m.assign(nn, 0.0), out->theta_rad.assign(nn, 0.0);
  out->M_Nm.assign(nn, 0.0), out->V_N.assign(nn, 0.0), out->p_N_m.assign(nn, 0.0);
  std::vector<int> mv_count(nn, 0), p_count(nn, 0);
  for (int i = 0; i < nn; ++i) out->y_m[i] = u[2 * i], out->theta_rad[i] = u[2 * i + 1];
  // Element end forces f = (K_b - K_g) u_e + ∫N p - ∫N q = [V_a, -M_a, -V_b, M_b].
  const int ng = mesh_.stations_per_element;
  std::vector<double> xs(ng);
  std::size_t station = 0;
  for (int e = 0; e < ne; ++e) {
    const BeamElement& el = mesh_.elements[e];
    Vec4 f = element_forces(e, u.data(), nullptr, nullptr) - load_.load_factor * q_el_[e];
    const std::size_t first_station = station;
    while (station < springs_.size() && mesh_.stations[station].element == e) {
      f += hermite_shape(mesh_.stations[station].xi, el.length_m) *
           (st_p_[station] * mesh_.stations[station].weight_m);
      ++station;
    }
    const int a = el.first_node, b = a + 1;
    out->V_N[a] += f[0], out->M_Nm[a] += -f[1], ++mv_count[a];
    out->V_N[b] += -f[2], out->M_Nm[b] += f[3], ++mv_count[b];
    if (el.embedded && station > first_station) {
      // p at the element ends: Lagrange extrapolation through the element's stations.
      const int m = static_cast<int>(station - first_station);
      xs.resize(m);
      for (int k = 0; k < m; ++k) xs[k] = mesh_.stations[first_station + k].xi;
      double pa = 0.0, pb = 0.0;
      for (int k = 0; k < m; ++k) {
        pa += st_p_[first_station + k] * lagrange(xs, k, 0.0);
        pb += st_p_[first_station + k] * lagrange(xs, k, 1.0);
      }
      out->p_N_m[a] += pa, ++p_count[a];
      out->p_N_m[b] += pb, ++p_count[b];
    }
  }
  for (int i = 0; i < nn; ++i) {
    if (mv_count[i] > 0) out->V_N[i] /= mv_count[i], out->M_Nm[i] /= mv_count[i];
    if (p_count[i] > 0) out->p_N_m[i] /= p_count[i];
  }
  return Status::kOk;
}

}  // namespace dembeam::beam
