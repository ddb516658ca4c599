// Cubic Hermite Euler–Bernoulli beam element (deflection w and slope θ = dw/dz per node) and
// Gauss–Legendre quadrature. Element of length L on local ξ = (z - z_a)/L ∈ [0, 1], DOF order
// (w_a, θ_a, w_b, θ_b). Standard forms, e.g. Przemieniecki, "Theory of Matrix Structural
// Analysis" (1968), §5 (bending) and §15 (geometric stiffness).
#pragma once

#include <Eigen/Core>
#include <array>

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

/// Gauss–Legendre rule with n points (1..6) on [0, 1]: abscissae and weights (sum 1).
struct GaussRule {
  int n = 0;
  std::array<double, 6> xi{};
  std::array<double, 6> w{};
};

/// The n-point Gauss–Legendre rule on [0, 1] (exact for polynomials of degree 2n - 1).
GaussRule gauss_rule(int n);

}  // namespace dembeam::beam
