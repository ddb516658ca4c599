// ParaView VTK XML output of the engine state: particles as an UnstructuredGrid of vertices
// (radius, velocity, angular velocity, force, per-particle stress, id) and the grain–grain
// contacts as line cells joining the two centres with their normal force, so that force chains
// (seed Fig. 6) can be drawn (Tube filter scaled by normal_force). ASCII .vtu + a .pvd series.
#pragma once

#include <string>
#include <vector>

#include "core/output_dir.hpp"
#include "dem/engine.hpp"

namespace dembeam::dem {

/// Particles as a .vtu document (VTK_VERTEX cells; point data radius [m], velocity [m/s],
/// angular_velocity [rad/s], force [N], stress [Pa] (9 components, compressive positive), id).
std::string vtu_particles(const Engine& engine);
/// Grain–grain contacts as a .vtu document (points = all centres, VTK_LINE cells for touching
/// pairs; cell data normal_force [N]).
std::string vtu_contacts(const Engine& engine);

/// Writes <prefix>_particles_<step>.vtu and <prefix>_contacts_<step>.vtu every `every` steps
/// into an OutputDir (atomically) and keeps <prefix>.pvd (time series) up to date.
class VtkSeries {
 public:
  /// `every` > 0 steps between snapshots.
  VtkSeries(const OutputDir& dir, std::string prefix, long every);
  /// Writes a snapshot if engine.counters().steps is a multiple of `every` (or force).
  /// Returns true when written.
  bool maybe_write(const Engine& engine, bool force = false);
  /// Snapshots written so far.
  int count() const { return static_cast<int>(times_.size()); }

 private:
  const OutputDir& dir_;
  std::string prefix_;
  long every_;
  std::vector<std::pair<double, std::string>> times_;
};

}  // namespace dembeam::dem
