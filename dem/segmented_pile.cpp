#include "dem/segmented_pile.hpp"

#include <cmath>
#include <sstream>

#include "core/check.hpp"
#include "core/exit_codes.hpp"

namespace dembeam::dem {

std::vector<Problem> SegmentedPileSpec::validate(const std::string& prefix) const {
  std::vector<Problem> out;
  const auto num = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  if (!(radius > 0 && std::isfinite(radius)))
    out.push_back(Problem::of(prefix + ".radius", num(radius), "must be finite and > 0 [m]"));
  if (!(std::isfinite(x) && std::isfinite(y)))
    out.push_back(Problem::of(prefix + ".axis", num(x) + ", " + num(y), "must be finite [m]"));
  if (z_edges.size() < 2)
    out.push_back(Problem::of(prefix + ".z_edges", std::to_string(z_edges.size()) + " levels",
                              "needs at least 2 (one segment)"));
  for (std::size_t k = 0; k + 1 < z_edges.size(); ++k)
    if (!(z_edges[k] < z_edges[k + 1]) || !std::isfinite(z_edges[k]) || !std::isfinite(z_edges[k + 1]))
      out.push_back(Problem::of(prefix + ".z_edges[" + std::to_string(k + 1) + "]", num(z_edges[k + 1]),
                                "levels must be finite and strictly increasing"));
  if (!(friction >= 0 && std::isfinite(friction)))
    out.push_back(Problem::of(prefix + ".friction", num(friction), "must be finite and >= 0"));
  return out;
}

std::vector<double> equal_segments(double z_toe, double z_top, int n) {
  DB_CHECK(n >= 1 && z_top > z_toe, "segments " << n << " over [" << z_toe << ", " << z_top << "]");
  std::vector<double> z(static_cast<std::size_t>(n) + 1);
  for (int k = 0; k <= n; ++k) z[static_cast<std::size_t>(k)] = z_toe + (z_top - z_toe) * k / n;
  z.back() = z_top;  // exact ends
  return z;
}

SegmentedPile SegmentedPile::attach(Engine& engine, const SegmentedPileSpec& spec) {
  const std::vector<Problem> pr = spec.validate();
  if (!pr.empty()) throw UserError("invalid segmented pile:\n" + format_problems(pr), exit_code::kBadInput);
  SegmentedPile p;
  p.spec_ = spec;
  for (std::size_t k = 0; k + 1 < spec.z_edges.size(); ++k) {
    CylinderWall w;
    w.name = spec.name + std::to_string(k);
    w.radius = spec.radius;
    w.z_min = spec.z_edges[k];
    w.z_max = spec.z_edges[k + 1];
    w.centre = {spec.x, spec.y, 0.5 * (w.z_min + w.z_max)};
    w.friction = spec.friction;
    w.closed_bottom = spec.closed_toe && k == 0;
    w.active = true;
    p.index_.push_back(engine.add_cylinder(w));
  }
  return p;
}

const CylinderWall& SegmentedPile::segment(const Engine& e, int k) const {
  DB_CHECK(k >= 0 && k < size(), "segment " << k << " of " << size());
  return e.cylinders()[static_cast<std::size_t>(index_[static_cast<std::size_t>(k)])];
}

CylinderWall& SegmentedPile::mut(Engine& e, int k) const {
  DB_CHECK(k >= 0 && k < size(), "segment " << k << " of " << size());
  return e.cylinders()[static_cast<std::size_t>(index_[static_cast<std::size_t>(k)])];
}

Eigen::Vector2d SegmentedPile::offset(const Engine& e, int k) const {
  const CylinderWall& w = segment(e, k);
  return {w.centre[0] - spec_.x, w.centre[1] - spec_.y};
}

void SegmentedPile::set_velocity(Engine& e, int k, const Eigen::Vector2d& v) const {
  CylinderWall& w = mut(e, k);
  w.velocity = {v[0], v[1], 0.0};
}

void SegmentedPile::set_offset(Engine& e, int k, const Eigen::Vector2d& u) const {
  CylinderWall& w = mut(e, k);
  w.centre[0] = spec_.x + u[0];
  w.centre[1] = spec_.y + u[1];
}

Eigen::Vector3d SegmentedPile::force(const Engine& e, int k) const { return segment(e, k).force; }
Eigen::Vector3d SegmentedPile::moment(const Engine& e, int k) const { return segment(e, k).moment; }
int SegmentedPile::contacts(const Engine& e, int k) const { return segment(e, k).n_contacts; }

Eigen::Vector3d SegmentedPile::total_force(const Engine& e) const {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int k = 0; k < size(); ++k) f += force(e, k);
  return f;
}

Eigen::Vector3d SegmentedPile::total_moment(const Engine& e, const Eigen::Vector3d& point) const {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int k = 0; k < size(); ++k) {
    const CylinderWall& w = segment(e, k);
    m += w.moment + (w.centre - point).cross(w.force);
  }
  return m;
}

}  // namespace dembeam::dem
