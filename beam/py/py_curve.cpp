// Uniform queries on the p–y curve variant (see py_curve.hpp).
#include "beam/py/py_curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/overloaded.hpp"

namespace dembeam::beam::py {
namespace {

double table_max_p(const TableCurve& c) {
  double m = 0.0;
  for (double p : c.p_N_m) m = std::max(m, std::abs(p));
  return m;
}

// Largest tangent of a PCHIP table, sampled at 64 points per interval plus the nodes.
double table_max_tangent(const TableCurve& c) {
  double m = 0.0;
  for (std::size_t i = 0; i + 1 < c.y_m.size(); ++i) {
    for (int j = 0; j <= 64; ++j) {
      const double y = c.y_m[i] + (c.y_m[i + 1] - c.y_m[i]) * j / 64.0;
      m = std::max(m, std::abs(backbone(c, y).dp_dy));
    }
  }
  return m;
}

}  // namespace

PyPoint backbone(const PyCurve& c, double y) {
  return std::visit([y](const auto& curve) { return backbone(curve, y); }, c);
}

std::string_view curve_name(const PyCurve& c) {
  return std::visit(Overloaded{[](const LinearCurve&) { return std::string_view("linear"); },
                               [](const ApiSandCurve&) { return std::string_view("api_sand"); },
                               [](const ReeseSandCurve&) { return std::string_view("reese_sand"); },
                               [](const MatlockClayCurve&) { return std::string_view("matlock_clay"); },
                               [](const TableCurve&) { return std::string_view("table"); },
                               [](const GravelCurve&) { return std::string_view("gravel_fitted"); }},
                    c);
}

double curve_ultimate(const PyCurve& c) {
  return std::visit(
      Overloaded{[](const LinearCurve& l) {
                   return l.E_s_N_m2 != 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
                 },
                 [](const ApiSandCurve& a) { return a.A * a.p_u_N_m; },
                 [](const ReeseSandCurve& r) { return r.p_u_N_m; },
                 [](const MatlockClayCurve& m) { return m.cyclic ? 0.72 * m.p_u_N_m : m.p_u_N_m; },
                 [](const TableCurve& t) { return table_max_p(t); },
                 [](const GravelCurve& g) { return g.p_u_N_m; }},
      c);
}

double curve_reference_displacement(const PyCurve& c) {
  return std::visit(
      Overloaded{[](const LinearCurve&) { return 0.0; },
                 [](const ApiSandCurve& a) {
                   return a.E0_N_m2 > 0.0 ? a.A * a.p_u_N_m / a.E0_N_m2 : 0.0;
                 },
                 [](const ReeseSandCurve& r) { return r.p_u_N_m > 0.0 ? r.y_m_m : 0.0; },
                 [](const MatlockClayCurve& m) { return m.p_u_N_m > 0.0 ? m.y50_m : 0.0; },
                 [](const TableCurve& t) {
                   const double half = 0.5 * table_max_p(t);
                   if (!(half > 0.0)) return 0.0;
                   for (std::size_t i = 1; i < t.y_m.size(); ++i) {
                     if (std::abs(t.p_N_m[i]) >= half) {
                       double lo = t.y_m[i - 1], hi = t.y_m[i];  // bisection on the PCHIP
                       for (int it = 0; it < 60; ++it) {
                         const double mid = 0.5 * (lo + hi);
                         (std::abs(backbone(t, mid).p) < half ? lo : hi) = mid;
                       }
                       return 0.5 * (lo + hi);
                     }
                   }
                   return 0.0;
                 },
                 [](const GravelCurve& g) { return g.E0_N_m2 > 0.0 ? g.p_u_N_m / g.E0_N_m2 : 0.0; }},
      c);
}

double curve_initial_tangent(const PyCurve& c) { return backbone(c, 0.0).dp_dy; }

double curve_unloading_stiffness(const PyCurve& c) {
  if (const auto* t = std::get_if<TableCurve>(&c)) return table_max_tangent(*t);
  return std::abs(curve_initial_tangent(c));
}

SpringCurve make_spring_curve(PyCurve curve, double p_multiplier) {
  SpringCurve s{std::move(curve), p_multiplier, 0.0};
  s.unloading_stiffness = p_multiplier * curve_unloading_stiffness(s.curve);
  return s;
}

PyPoint backbone(const SpringCurve& c, double y) {
  PyPoint r = backbone(c.curve, y);
  r.p *= c.p_multiplier;
  r.dp_dy *= c.p_multiplier;
  return r;
}

}  // namespace dembeam::beam::py
