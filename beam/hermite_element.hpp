// Cubic Hermite Euler–Bernoulli beam element (deflection w and slope θ = dw/dz per node) and
// Gauss–Legendre quadrature. Element of length L on local ξ = (z - z_a)/L ∈ [0, 1], DOF order
// (w_a, θ_a, w_b, θ_b). Standard forms, e.g. Przemieniecki, "Theory of Matrix Structural
// Analysis" (1968), §5 (bending) and §15 (geometric stiffness).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace dembeam::beam {

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;

/// Hermite shape functions N(ξ) for an element of length L [m] (θ entries carry a length).
inline Vec4 hermite_shape(double xi, double L) {
  const double x2 = xi * xi, x3 = x2 * xi;
  return Vec4(1.0 - 3.0 * x2 + 2.0 * x3, L * (xi - 2.0 * x2 + x3), 3.0 * x2 - 2.0 * x3,
              L * (x3 - x2));
}

/// First derivative dN/dz [1/m] (w entries) and [-] (θ entries).
inline Vec4 hermite_shape_dz(double xi, double L) {
  return Vec4((-6.0 * xi + 6.0 * xi * xi) / L, 1.0 - 4.0 * xi + 3.0 * xi * xi,
              (6.0 * xi - 6.0 * xi * xi) / L, -2.0 * xi + 3.0 * xi * xi);
}

/// Bending stiffness matrix ∫ EI N'' N''^T dz of a prismatic element [N/m, N, N m].
inline Mat4 bending_stiffness_matrix(double ei, double L) {
  const double c = ei / (L * L * L), L2 = L * L;
  Mat4 k;
  k << 12, 6 * L, -12, 6 * L,  //
      6 * L, 4 * L2, -6 * L, 2 * L2,  //
      -12, -6 * L, 12, -6 * L,  //
      6 * L, 2 * L2, -6 * L, 4 * L2;
  return c * k;
}

/// Consistent geometric stiffness ∫ N' N'^T dz / ... scaled by the axial force: the matrix
/// P/(30 L) [36 3L -36 3L; ...]. With a compressive axial load P > 0 it is SUBTRACTED from the
/// bending stiffness (P-Δ softening).
inline Mat4 geometric_stiffness_matrix(double axial_N, double L) {
  const double c = axial_N / (30.0 * L), L2 = L * L;
  Mat4 k;
  k << 36, 3 * L, -36, 3 * L,  //
      3 * L, 4 * L2, -3 * L, -L2,  //
      -36, -3 * L, 36, -3 * L,  //
      3 * L, -L2, -3 * L, 4 * L2;
  return c * k;
}

/// The element's internal end forces (K_b(EI, L) - K_g(P, L)) u formed from its deformations:
/// the chord offset d = w_b - w_a and the end rotations relative to the chord times the length,
/// a_a L = θ_a L - d and a_b L = θ_b L - d. d is kept exactly as a rounded value and its
/// rounding error (Knuth's two-sum), and θ L - d is formed with one rounding (fused
/// multiply-add), so each a L is accurate to two ulps of itself. No terms of the size
/// EI |w| / L^3 cancel, as they do in the product of the matrix with the absolute DOFs.
/// `magnitude`, if given, receives for each entry the sum of the magnitudes of the terms it is
/// formed from: its rounding error is a small multiple of eps times it.
inline Vec4 element_end_forces(double ei, double axial_N, double L, const Vec4& u, Vec4* magnitude = nullptr) {
  const double d = u[2] - u[0];
  const double t = d - u[2];
  const double d_err = (u[2] - (d - t)) - (u[0] + t);  // d + d_err = w_b - w_a exactly
  const double aa = std::fma(u[1], L, -d) - d_err, ab = std::fma(u[3], L, -d) - d_err;
  const double c = ei / (L * L), g = axial_N / 30.0;
  // Bending: M_a = EI/L^2 (4 a_a + 2 a_b), M_b = EI/L^2 (2 a_a + 4 a_b), V = (M_a + M_b)/L.
  // Geometric (subtracted): shear -P d/L + P (a_a + a_b)/(10 L), moments P/30 (4 a_a - a_b)
  // and P/30 (4 a_b - a_a).
  const double ma = c * (4.0 * aa + 2.0 * ab) - g * (4.0 * aa - ab);
  const double mb = c * (2.0 * aa + 4.0 * ab) - g * (4.0 * ab - aa);
  const double v = (6.0 * c * (aa + ab) + axial_N * (d + d_err - 0.1 * (aa + ab))) / L;
  if (magnitude) {
    const double sa = std::abs(aa), sb = std::abs(ab), sg = std::abs(g);
    const double m_v = (6.0 * c * (sa + sb) + std::abs(axial_N) * (std::abs(d) + 0.1 * (sa + sb))) / L;
    *magnitude = Vec4(m_v, c * (4.0 * sa + 2.0 * sb) + sg * (4.0 * sa + sb), m_v,
                      c * (2.0 * sa + 4.0 * sb) + sg * (4.0 * sb + sa));
  }
  return Vec4(v, ma, -v, mb);
}

/// Gauss–Legendre rule with n points (1..6) on [0, 1]: abscissae and weights (sum 1).
struct GaussRule {
  int n = 0;
  std::array<double, 6> xi{};
  std::array<double, 6> w{};
};

/// The n-point Gauss–Legendre rule on [0, 1] (exact for polynomials of degree 2n - 1).
GaussRule gauss_rule(int n);

}  // namespace dembeam::beam
