#include "dem/cells/vtk_snapshot.hpp"

#include <algorithm>
#include <sstream>

namespace dembeam::dem {

std::string vtk_particles(const Engine& engine) {
  const ParticleStore& p = engine.particles();
  const Eigen::Index n = p.size();
  std::ostringstream os;
  os.precision(9);
  os << "# vtk DataFile Version 3.0\ndembeam particles\nASCII\nDATASET POLYDATA\nPOINTS " << n
     << " double\n";
  for (Eigen::Index i = 0; i < n; ++i) os << p.x(0, i) << ' ' << p.x(1, i) << ' ' << p.x(2, i) << '\n';
  os << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (Eigen::Index i = 0; i < n; ++i) os << "1 " << i << '\n';
  os << "POINT_DATA " << n << "\nSCALARS radius_m double 1\nLOOKUP_TABLE default\n";
  for (Eigen::Index i = 0; i < n; ++i) os << p.r[i] << '\n';
  os << "SCALARS id int 1\nLOOKUP_TABLE default\n";
  for (Eigen::Index i = 0; i < n; ++i) os << p.id[static_cast<std::size_t>(i)] << '\n';
  os << "VECTORS velocity_m_s double\n";
  for (Eigen::Index i = 0; i < n; ++i) os << p.v(0, i) << ' ' << p.v(1, i) << ' ' << p.v(2, i) << '\n';
  return os.str();
}

std::string vtk_force_chains(const Engine& engine, double min_fraction) {
  std::vector<std::int32_t> ci, cj;
  std::vector<double> fn;
  engine.contacts(&ci, &cj, &fn);
  double fmax = 0.0;
  for (double f : fn) fmax = std::max(fmax, std::abs(f));
  std::vector<std::size_t> keep;
  for (std::size_t k = 0; k < fn.size(); ++k)
    if (std::abs(fn[k]) >= min_fraction * fmax) keep.push_back(k);
  const ParticleStore& p = engine.particles();
  std::ostringstream os;
  os.precision(9);
  const std::size_t m = keep.size();
  os << "# vtk DataFile Version 3.0\ndembeam contact forces\nASCII\nDATASET POLYDATA\nPOINTS "
     << 2 * m << " double\n";
  for (std::size_t k : keep) {
    const auto a = p.x.col(ci[k]), b = p.x.col(cj[k]);
    os << a[0] << ' ' << a[1] << ' ' << a[2] << '\n' << b[0] << ' ' << b[1] << ' ' << b[2] << '\n';
  }
  os << "LINES " << m << ' ' << 3 * m << '\n';
  for (std::size_t k = 0; k < m; ++k) os << "2 " << 2 * k << ' ' << 2 * k + 1 << '\n';
  os << "CELL_DATA " << m << "\nSCALARS fn_N double 1\nLOOKUP_TABLE default\n";
  for (std::size_t k : keep) os << std::abs(fn[k]) << '\n';
  return os.str();
}

}  // namespace dembeam::dem
