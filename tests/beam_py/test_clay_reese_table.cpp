// Matlock (1970) clay, Reese et al. (1974) sand and the PCHIP table.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "beam/py/api_sand.hpp"
#include "beam/py/matlock_clay.hpp"
#include "beam/py/reese_sand.hpp"
#include "beam/py/table_py.hpp"

using namespace dembeam::beam::py;

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();

MatlockClayPy soft_clay(bool cyclic) {
  MatlockClayPy s;
  s.undrained_strength_Pa = 20e3;
  s.unit_weight_N_m3 = 8e3;
  s.eps50 = 0.02;
  s.J = 0.5;
  s.cyclic = cyclic;
  return s;
}
}  // namespace

TEST_CASE("Matlock: p_u, y50, p/p_u = 0.5 at y50, cap at 8 y50", "[py][matlock]") {
  const double D = 0.6, z = 2.0;
  const MatlockClayCurve c = matlock_clay_curve(soft_clay(false), z, D, 8e3 * z, z);
  // N_p = 3 + γ'z/s_u + J z/D = 3 + 0.8 + 1.6667
  CHECK(c.N_p == Approx(3.0 + 0.8 + 0.5 * 2.0 / 0.6).epsilon(1e-14));
  CHECK(c.p_u_N_m == Approx(c.N_p * 20e3 * D).epsilon(1e-14));
  CHECK(c.y50_m == Approx(2.5 * 0.02 * D).epsilon(1e-15));
  CHECK(backbone(c, c.y50_m).p / c.p_u_N_m == Approx(0.5).epsilon(4 * kEps));
  CHECK(backbone(c, 8.0 * c.y50_m).p / c.p_u_N_m == Approx(1.0).epsilon(4 * kEps));
  CHECK(backbone(c, 20.0 * c.y50_m).p == c.p_u_N_m);
  CHECK(backbone(c, 20.0 * c.y50_m).dp_dy == 0.0);
  // deep: 9 s_u D
  const MatlockClayCurve d = matlock_clay_curve(soft_clay(false), 20.0, D, 8e3 * 20.0, 20.0);
  CHECK(d.p_u_N_m == Approx(9.0 * 20e3 * D).epsilon(1e-14));
  // small-y segment: finite tangent at 0, continuous at y_lin, secant slope
  const PyPoint at0 = backbone(c, 0.0);
  CHECK(std::isfinite(at0.dp_dy));
  const double yl = c.y_lin_m;
  CHECK(at0.dp_dy == Approx(backbone(c, yl).p / yl).epsilon(1e-14));
  CHECK(backbone(c, yl * (1 - 1e-9)).p == Approx(backbone(c, yl).p).epsilon(1e-8));
  // odd symmetry
  CHECK(backbone(c, -3e-3).p == -backbone(c, 3e-3).p);
}

TEST_CASE("Matlock cyclic: 0.72 p_u beyond 3 y50 (deep), z/z_r decay to 15 y50 (shallow)",
          "[py][matlock]") {
  const double D = 0.6;
  const double zr = 6.0 * 20e3 * D / (8e3 * D + 0.5 * 20e3);  // uniform s_u and γ'
  const double z = 2.0;
  const MatlockClayCurve c = matlock_clay_curve(soft_clay(true), z, D, 8e3 * z, z);
  CHECK(c.z_over_zr == Approx(z / zr).epsilon(1e-13));
  const double y50 = c.y50_m, pu = c.p_u_N_m;
  CHECK(backbone(c, y50).p == Approx(0.5 * pu).epsilon(4 * kEps));
  CHECK(backbone(c, 3.0 * y50).p == Approx(0.72 * pu).epsilon(1e-14));
  CHECK(backbone(c, 15.0 * y50).p == Approx(0.72 * pu * z / zr).epsilon(1e-13));
  CHECK(backbone(c, 40.0 * y50).p == Approx(0.72 * pu * z / zr).epsilon(1e-13));
  CHECK(backbone(c, 9.0 * y50).p == Approx(0.72 * pu * (1 - (1 - z / zr) * 0.5)).epsilon(1e-13));
  const double zd = 1.5 * zr;
  const MatlockClayCurve d = matlock_clay_curve(soft_clay(true), zd, D, 8e3 * zd, zd);
  CHECK(d.z_over_zr == 1.0);
  CHECK(backbone(d, 10.0 * d.y50_m).p == Approx(0.72 * d.p_u_N_m).epsilon(1e-14));
  // continuity around 3 y50 and 15 y50 (bounded by the largest tangent × step)
  for (double yk : {2.986 * y50, 3.0 * y50, 15.0 * y50}) {
    const double dy = 1e-9 * y50;
    const double jump = std::abs(backbone(c, yk + dy).p - backbone(c, yk - dy).p);
    const double tmax = std::max(std::abs(backbone(c, yk - dy).dp_dy), std::abs(backbone(c, yk + dy).dp_dy));
    CHECK(jump <= 2.0 * dy * tmax + 64 * kEps * pu);
  }
}

TEST_CASE("Reese sand: p_s equals the API wedge, continuity at k, m, u", "[py][reese]") {
  for (bool cyclic : {false, true}) {
    for (double z : {0.5, 1.5, 4.0, 12.0}) {
      ReeseSandPy s;
      s.friction_angle_deg = 36;
      s.unit_weight_N_m3 = 10e3;
      s.cyclic = cyclic;
      const double D = 0.61, sv = 10e3 * z;
      const ReeseSandCurve c = reese_sand_curve(s, z, D, sv, true);
      INFO("cyclic " << cyclic << ", z = " << z);
      const ApiCoefficients a = api_coefficients(36);
      const double p_api = std::min((a.C1 * z + a.C2 * D) * sv, a.C3 * D * sv);
      CHECK(c.p_s_N_m == Approx(p_api).epsilon(1e-12));
      const ReeseCoefficients ab = reese_coefficients(z / D, cyclic);
      CHECK(c.p_u_N_m == Approx(ab.A * c.p_s_N_m).epsilon(1e-14));
      CHECK(backbone(c, c.y_u_m).p == Approx(c.p_u_N_m).epsilon(1e-12));
      if (c.y_k_m < c.y_m_m) CHECK(backbone(c, c.y_m_m).p == Approx(c.p_m_N_m).epsilon(1e-12));
      CHECK(backbone(c, 3.0 * c.y_u_m).p == Approx(c.p_u_N_m).epsilon(1e-14));
      // point k on the initial line
      if (c.y_k_m > 0.0) CHECK(backbone(c, c.y_k_m).p == Approx(c.kz_N_m2 * c.y_k_m).epsilon(1e-9));
      // continuity at k, m, u: jump over ±dy bounded by (max tangent) · 2 dy
      for (double yk : {c.y_k_m, c.y_m_m, c.y_u_m}) {
        const double dy = 1e-9 * c.y_m_m;
        const double jump = std::abs(backbone(c, yk + dy).p - backbone(c, yk - dy).p);
        CHECK(jump <= 2.0 * dy * c.kz_N_m2 + 64 * kEps * c.p_u_N_m);
      }
      // monotone, odd
      double prev = 0.0;
      for (int i = 1; i <= 400; ++i) {
        const double y = 2.0 * c.y_u_m * i / 400.0;
        const double p = backbone(c, y).p;
        CHECK(p >= prev * (1 - 1e-14));
        CHECK(backbone(c, -y).p == -p);
        prev = p;
      }
    }
  }
}

TEST_CASE("PCHIP table: monotone, linear data exact, symmetric, constant beyond", "[py][table]") {
  TablePy lin;
  lin.y_m = {0.0, 0.001, 0.004, 0.01, 0.02};
  for (double y : lin.y_m) lin.p_N_m.push_back(3.0e6 * y);
  const TableCurve cl = table_curve(lin);
  for (int i = 0; i < 200; ++i) {  // (at the last point the tangent is the right-hand 0)
    const double y = 0.02 * i / 200.0;
    CHECK(backbone(cl, y).p == Approx(3.0e6 * y).epsilon(1e-13).margin(1e-9));
    CHECK(backbone(cl, y).dp_dy == Approx(3.0e6).epsilon(1e-12));
  }
  TablePy t;
  t.y_m = {0.0, 0.002, 0.005, 0.01, 0.03, 0.06, 0.1};
  t.p_N_m = {0.0, 8e3, 15e3, 19e3, 20e3, 20e3, 20.5e3};  // flat stretch, then a small rise
  const TableCurve c = table_curve(t);
  double prev = 0.0;
  for (int i = 1; i <= 2000; ++i) {
    const double y = 0.1 * i / 2000.0;
    const PyPoint r = backbone(c, y);
    CHECK(r.p >= prev * (1.0 - 4 * kEps));  // monotone data -> monotone interpolant (to rounding)
    CHECK(r.dp_dy >= 0.0);
    CHECK(backbone(c, -y).p == -r.p);
    CHECK(backbone(c, -y).dp_dy == r.dp_dy);
    prev = r.p;
  }
  for (std::size_t i = 0; i < t.y_m.size(); ++i) CHECK(backbone(c, t.y_m[i]).p == Approx(t.p_N_m[i]).margin(1e-9));
  // the flat stretch stays flat (no overshoot)
  CHECK(backbone(c, 0.045).p == Approx(20e3).epsilon(1e-14));
  CHECK(backbone(c, 0.2).p == 20.5e3);
  CHECK(backbone(c, 0.2).dp_dy == 0.0);
}

TEST_CASE("Reese sand: coefficient curves (COM624P Figs. 3.12-3.13) ordered and asymptotic",
          "[py][reese]") {
  // p_m = B p_s must not exceed p_u = A p_s on either curve at any depth (the figures have
  // A >= B everywhere; a tabulation with B > A would need the m-point cap to hide it)
  for (bool cyclic : {false, true}) {
    for (double zd = 0.0; zd <= 8.0; zd += 0.05) {
      const ReeseCoefficients ab = reese_coefficients(zd, cyclic);
      INFO("cyclic " << cyclic << ", z/D = " << zd);
      CHECK(ab.A >= ab.B);
      CHECK(ab.B > 0.0);
    }
    // printed asymptotes beyond z/D = 5: A = 0.88, B_s = 0.50, B_c = 0.55
    const ReeseCoefficients deep = reese_coefficients(7.0, cyclic);
    CHECK(deep.A == 0.88);
    CHECK(deep.B == (cyclic ? 0.55 : 0.50));
  }
  // static: both fall monotonically to the asymptote; cyclic: a hump below z/D = 3
  double a_prev = 1e9, b_prev = 1e9;
  for (double zd = 0.0; zd <= 5.0; zd += 0.25) {
    const ReeseCoefficients s = reese_coefficients(zd, false);
    CHECK(s.A <= a_prev);
    CHECK(s.B <= b_prev);
    a_prev = s.A;
    b_prev = s.B;
  }
  CHECK(reese_coefficients(1.5, true).A > reese_coefficients(0.0, true).A);
  CHECK(reese_coefficients(1.5, true).A > reese_coefficients(5.0, true).A);
}
