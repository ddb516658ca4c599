// Mesh generation and Gauss–Legendre rules (beam/pile_mesh.hpp, beam/hermite_element.hpp).
#include "beam/pile_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "beam/hermite_element.hpp"
#include "core/check.hpp"

namespace dembeam::beam {

GaussRule gauss_rule(int n) {
  DB_CHECK(n >= 1 && n <= 6, "gauss points = " << n << " (1..6 supported)");
  GaussRule r;
  r.n = n;
  // Newton iteration on the Legendre polynomial P_n (Chebyshev initial guesses), then map
  // [-1, 1] -> [0, 1].
  for (int i = 0; i < n; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    double p0 = 1.0, p1 = x;
    for (int k = 2; k <= n; ++k) {
      const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    dp = n * (x * p1 - p0) / (x * x - 1.0);
    r.xi[n - 1 - i] = 0.5 * (x + 1.0);
    r.w[n - 1 - i] = 1.0 / ((1.0 - x * x) * dp * dp);  // 2/((1-x^2)P'^2) scaled by 1/2
  }
  return r;
}

double PileMesh::mean_element_length() const {
  if (elements.empty()) return 0.0;
  return (z_m.back() - z_m.front()) / static_cast<double>(elements.size());
}

PileMesh build_pile_mesh(const PileSpec& pile) {
  DB_CHECK(!pile.sections.empty(), "pile has no sections");
  DB_CHECK(pile.stick_up_m >= 0.0, "stick_up_m = " << pile.stick_up_m);
  const double total = pile.total_length();
  DB_CHECK(total > pile.stick_up_m, "embedded length " << total - pile.stick_up_m << " <= 0");

  // Breakpoints (depth z): head, section ends, ground.
  struct Segment {
    double z0, z1;
    int section;
  };
  std::vector<Segment> segments;
  double z = -pile.stick_up_m;
  for (int s = 0; s < static_cast<int>(pile.sections.size()); ++s) {
    const SectionSpec& sec = pile.sections[s];
    DB_CHECK(sec.length_m > 0.0 && sec.diameter_m > 0.0,
             "section " << s << ": length " << sec.length_m << ", diameter " << sec.diameter_m);
    DB_CHECK(sec.bending_stiffness() > 0.0, "section " << s << ": EI = " << sec.bending_stiffness());
    const double z_end = z + sec.length_m;
    if (z < 0.0 && z_end > 0.0) {
      segments.push_back({z, 0.0, s});
      segments.push_back({0.0, z_end, s});
    } else {
      segments.push_back({z, z_end, s});
    }
    z = z_end;
  }
  const int n_seg = static_cast<int>(segments.size());
  const int n_el = std::max(pile.elements, n_seg);
  // Elements per segment in proportion to length (largest-remainder rounding, >= 1 each).
  std::vector<int> count(n_seg, 1);
  int left = n_el - n_seg;
  std::vector<double> want(n_seg);
  for (int i = 0; i < n_seg; ++i)
    want[i] = n_el * (segments[i].z1 - segments[i].z0) / total - 1.0;
  for (; left > 0; --left) {
    int best = 0;
    double best_gap = -1e300;
    for (int i = 0; i < n_seg; ++i) {
      const double gap = want[i] - (count[i] - 1);
      if (gap > best_gap) best_gap = gap, best = i;
    }
    ++count[best];
  }

  const GaussRule g = gauss_rule(pile.gauss_points);
  PileMesh m;
  m.stations_per_element = g.n;
  m.z_m.push_back(segments.front().z0);
  for (int i = 0; i < n_seg; ++i) {
    const Segment& sg = segments[i];
    const SectionSpec& sec = pile.sections[sg.section];
    const double h = (sg.z1 - sg.z0) / count[i];
    for (int e = 0; e < count[i]; ++e) {
      BeamElement el;
      el.first_node = m.nodes() - 1;
      el.length_m = h;
      el.bending_stiffness_Nm2 = sec.bending_stiffness();
      el.diameter_m = sec.diameter_m;
      el.embedded = sg.z0 >= 0.0;
      const double za = m.z_m.back();
      m.z_m.push_back(e + 1 == count[i] ? sg.z1 : sg.z0 + (e + 1) * h);
      if (el.embedded) {
        for (int q = 0; q < g.n; ++q) {
          SpringStation st;
          st.element = static_cast<int>(m.elements.size());
          st.xi = g.xi[q];
          st.z_m = za + g.xi[q] * h;
          st.weight_m = g.w[q] * h;
          st.diameter_m = sec.diameter_m;
          m.stations.push_back(st);
        }
      }
      m.elements.push_back(el);
    }
  }
  m.ground_node = 0;
  for (int i = 0; i < m.nodes(); ++i)
    if (std::abs(m.z_m[i]) <= 1e-12 * total) {
      m.z_m[i] = 0.0;
      m.ground_node = i;
    }
  return m;
}

}  // namespace dembeam::beam
