// Pointwise stencils of the momentum equation (seed §3.3.1), free of loops and MPI.
#pragma once

#include <algorithm>
#include <cmath>

namespace bubbly::flow::stencil {

// Barton's scheme for the value of a convected quantity at a face between cells `a` (upwind
// side for positive velocity) and `b`, given the next cells beyond them: `aa` behind a, `bb`
// behind b. With C the upwind cell, D the downwind one and U the one behind C:
//   phi_f = max(phi_C, min(2 phi_C - phi_U, (phi_C + phi_D) / 2))   if phi_D >= phi_C
//   phi_f = min(phi_C, max(2 phi_C - phi_U, (phi_C + phi_D) / 2))   otherwise
// i.e. central differencing where the profile is smooth, second-order upwind-like near
// extrema, first-order upwind at them: bounded and second order on smooth fields.
inline double barton(double velocity, double aa, double a, double b, double bb) {
  const double U = velocity >= 0 ? aa : bb;
  const double C = velocity >= 0 ? a : b;
  const double D = velocity >= 0 ? b : a;
  const double central = 0.5 * (C + D), sou = 2.0 * C - U;
  if (D >= C) return std::max(C, std::min(sou, central));
  return std::min(C, std::max(sou, central));
}

// The convection schemes [solver] convection picks, as face-value functors of the same
// arguments as barton(). Barton (the seed's, §3.3.1) is bounded: it keeps a gas-fraction jump
// or a bubble's wake free of new extrema, at the cost of first order at every extremum of the
// profile. Central, (C + D) / 2, is the finite-volume "linear" scheme: second order, unbounded.
// QUICK (Leonard 1979), 3/4 C + 3/8 D - 1/8 U with the names above: third order on a uniform
// grid, upwind-biased (a fourth-order dissipation), unbounded.
struct Barton {
  double operator()(double velocity, double aa, double a, double b, double bb) const {
    return barton(velocity, aa, a, b, bb);
  }
};
struct Central {
  double operator()(double, double, double a, double b, double) const { return 0.5 * (a + b); }
};
struct Quick {
  double operator()(double velocity, double aa, double a, double b, double bb) const {
    return velocity >= 0 ? 0.75 * a + 0.375 * b - 0.125 * aa : 0.75 * b + 0.375 * a - 0.125 * bb;
  }
};

}  // namespace bubbly::flow::stencil

namespace bubbly::flow::stencil {

// Vreman's sub-grid eddy viscosity, seed eq. 7:
//   mu_T = rho 2.5 Cs^2 sqrt(B_beta / (alpha_ij alpha_ij)),  alpha_ij = d u_j / d x_i,
//   beta_ij = sum_m Delta_m^2 alpha_mi alpha_mj,
//   B_beta = b11 b22 - b12^2 + b11 b33 - b13^2 + b22 b33 - b23^2.
// It vanishes for pure shear and in laminar corners where B_beta -> 0 (Vreman 2004).
inline double vreman_viscosity(const double alpha[3][3], const double delta[3], double rho,
                               double cs) {
  double aa = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) aa += alpha[i][j] * alpha[i][j];
  if (aa <= 0) return 0.0;
  double b[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      b[i][j] = 0;
      for (int m = 0; m < 3; ++m) b[i][j] += delta[m] * delta[m] * alpha[m][i] * alpha[m][j];
    }
  const double B = b[0][0] * b[1][1] - b[0][1] * b[0][1] + b[0][0] * b[2][2] - b[0][2] * b[0][2] +
                   b[1][1] * b[2][2] - b[1][2] * b[1][2];
  return B > 0 ? rho * 2.5 * cs * cs * std::sqrt(B / aa) : 0.0;
}

}  // namespace bubbly::flow::stencil
