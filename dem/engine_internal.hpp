// Private to the engine's implementation files (dem/engine.cpp, dem/integration.cpp,
// dem/neighbour_list.cpp, dem/pair_sweep.cpp, dem/engine_walls.cpp, dem/guards.cpp,
// dem/monitors.cpp): small helpers more than one of them uses. Not installed, not included
// elsewhere.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace dembeam::dem::engine_internal {

/// A value for a message, 6 significant digits.
inline std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

/// The per-particle record of the vector kernel (PairArrays::S): {x, y, z, r, v, m, ω, c}, c the
/// stiffness factor (ParticleStore::kf).
inline void write_record(double* s, const double* x, double r, const double* v, double m,
                         const double* w, double c) {
  s[0] = x[0]; s[1] = x[1]; s[2] = x[2]; s[3] = r;
  s[4] = v[0]; s[5] = v[1]; s[6] = v[2]; s[7] = m;
  s[8] = w[0]; s[9] = w[1]; s[10] = w[2]; s[11] = c;
}

/// PFC local non-viscous damping (seed §2.2; PFC3D manual): F − α |F| sign(v).
/// Branch-free (the sign of v is data: a branch mispredicts half the time); the same value
/// as the three-way form for every finite f: x * (+1) = x, x * (-1) = -x exactly, f - 0 = f.
inline double local_damp(double f, double v, double alpha) {
  const double s = static_cast<double>((v > 0.0) - (v < 0.0));
  return f - alpha * std::fabs(f) * s;
}

}  // namespace dembeam::dem::engine_internal
