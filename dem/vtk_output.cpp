#include "dem/vtk_output.hpp"

#include <cstdio>
#include <sstream>

#include "core/check.hpp"

namespace dembeam::dem {
namespace {

void header(std::ostringstream& os, long npts, long ncells) {
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
        "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\""
     << npts << "\" NumberOfCells=\"" << ncells << "\">\n";
}

void points(std::ostringstream& os, const Eigen::Matrix3Xd& x) {
  os << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (Eigen::Index i = 0; i < x.cols(); ++i) os << x(0, i) << ' ' << x(1, i) << ' ' << x(2, i) << '\n';
  os << "</DataArray>\n</Points>\n";
}

void vec3(std::ostringstream& os, const char* name, const Eigen::Matrix3Xd& v) {
  os << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (Eigen::Index i = 0; i < v.cols(); ++i) os << v(0, i) << ' ' << v(1, i) << ' ' << v(2, i) << '\n';
  os << "</DataArray>\n";
}

}  // namespace

std::string vtu_particles(const Engine& engine) {
  const ParticleStore& p = engine.particles();
  const long n = static_cast<long>(p.size());
  std::ostringstream os;
  os.precision(9);
  header(os, n, n);
  points(os, p.x);
  os << "<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (long i = 0; i < n; ++i) os << i << '\n';
  os << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (long i = 0; i < n; ++i) os << i + 1 << '\n';
  os << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (long i = 0; i < n; ++i) os << "1\n";
  os << "</DataArray>\n</Cells>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  os << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (long i = 0; i < n; ++i) os << p.r[i] << '\n';
  os << "</DataArray>\n";
  vec3(os, "velocity", p.v);
  vec3(os, "angular_velocity", p.w);
  vec3(os, "force", p.f);
  const std::vector<double> s = engine.particle_stress();
  os << "<DataArray type=\"Float64\" Name=\"stress\" NumberOfComponents=\"9\" format=\"ascii\">\n";
  for (long i = 0; i < n; ++i) {
    for (int k = 0; k < 9; ++k) os << s[static_cast<std::size_t>(9 * i + k)] << (k < 8 ? ' ' : '\n');
  }
  os << "</DataArray>\n<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (long i = 0; i < n; ++i) os << p.id[static_cast<std::size_t>(i)] << '\n';
  os << "</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return os.str();
}

std::string vtu_contacts(const Engine& engine) {
  std::vector<std::int32_t> ci, cj;
  std::vector<double> fn;
  engine.contacts(&ci, &cj, &fn);
  const ParticleStore& p = engine.particles();
  const long nc = static_cast<long>(ci.size());
  std::ostringstream os;
  os.precision(9);
  header(os, static_cast<long>(p.size()), nc);
  points(os, p.x);
  os << "<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (long c = 0; c < nc; ++c) os << ci[static_cast<std::size_t>(c)] << ' ' << cj[static_cast<std::size_t>(c)] << '\n';
  os << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (long c = 0; c < nc; ++c) os << 2 * (c + 1) << '\n';
  os << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (long c = 0; c < nc; ++c) os << "3\n";
  os << "</DataArray>\n</Cells>\n<CellData Scalars=\"normal_force\">\n"
        "<DataArray type=\"Float64\" Name=\"normal_force\" format=\"ascii\">\n";
  for (long c = 0; c < nc; ++c) os << fn[static_cast<std::size_t>(c)] << '\n';
  os << "</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return os.str();
}

VtkSeries::VtkSeries(const OutputDir& dir, std::string prefix, long every)
    : dir_(dir), prefix_(std::move(prefix)), every_(every) {
  DB_CHECK(every > 0, "VtkSeries: every must be > 0");
}

bool VtkSeries::maybe_write(const Engine& engine, bool force) {
  const std::int64_t step = engine.counters().steps;
  if (!force && step % every_ != 0) return false;
  char tag[32];
  std::snprintf(tag, sizeof tag, "%08lld", static_cast<long long>(step));
  const std::string fp = prefix_ + "_particles_" + tag + ".vtu";
  const std::string fc = prefix_ + "_contacts_" + tag + ".vtu";
  dir_.write(fp, vtu_particles(engine));
  dir_.write(fc, vtu_contacts(engine));
  times_.emplace_back(engine.time(), tag);
  std::ostringstream pvd;
  pvd.precision(12);
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, g] : times_) {
    pvd << "<DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << prefix_ << "_particles_" << g << ".vtu\"/>\n";
    pvd << "<DataSet timestep=\"" << t << "\" part=\"1\" file=\"" << prefix_ << "_contacts_" << g << ".vtu\"/>\n";
  }
  pvd << "</Collection>\n</VTKFile>\n";
  dir_.write(prefix_ + ".pvd", pvd.str());
  return true;
}

}  // namespace dembeam::dem
